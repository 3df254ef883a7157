#include "core/mesh/character.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "core/mesh/mesh_parts.h"

namespace rt {

void Skin::normalize() {
    for (auto& list : weights) {
        double sum = 0;
        for (const auto& w : list) sum += w.weight;
        if (sum <= 0) {
            list.clear();
            continue;
        }
        for (auto& w : list) w.weight /= sum;
    }
}

void Skin::limitInfluences(int maxInfluences, double minWeight) {
    for (auto& list : weights) {
        // Files may list one joint twice for a vertex: merge those first.
        std::sort(list.begin(), list.end(), [](const Influence& a, const Influence& b) { return a.joint < b.joint; });
        size_t out = 0;
        for (size_t i = 0; i < list.size(); ++i) {
            if (out > 0 && list[out - 1].joint == list[i].joint) list[out - 1].weight += list[i].weight;
            else list[out++] = list[i];
        }
        list.resize(out);
        std::sort(list.begin(), list.end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
        if (static_cast<int>(list.size()) > maxInfluences) list.resize(maxInfluences);
        list.erase(std::remove_if(list.begin(), list.end(), [&](const Influence& w) { return w.weight <= minWeight; }),
                   list.end());
    }
    normalize();
}

int Skin::maxInfluenceCount() const {
    size_t m = 0;
    for (const auto& list : weights) m = std::max(m, list.size());
    return static_cast<int>(m);
}

double Skin::meanInfluenceCount() const {
    if (weights.empty()) return 0;
    double sum = 0;
    for (const auto& list : weights) sum += list.size();
    return sum / weights.size();
}

int Skeleton::find(const std::string& name) const {
    for (int i = 0; i < jointCount(); ++i)
        if (joints[i].name == name) return i;
    return -1;
}

std::vector<int> Skeleton::children(int joint) const {
    std::vector<int> out;
    for (int i = 0; i < jointCount(); ++i)
        if (joints[i].parent == joint) out.push_back(i);
    return out;
}

void Skeleton::updateGlobalsFromLocals() {
    for (auto& j : joints) {
        const Eigen::Matrix4d& parentGlobal = j.parent >= 0 ? joints[j.parent].globalBind : rootParent;
        j.globalBind = parentGlobal * j.localBind;
        j.inverseBind = j.globalBind.inverse();
    }
}

void Skeleton::updateLocalsFromGlobals() {
    for (auto& j : joints) {
        const Eigen::Matrix4d& parentGlobal = j.parent >= 0 ? joints[j.parent].globalBind : rootParent;
        j.localBind = parentGlobal.inverse() * j.globalBind;
        j.inverseBind = j.globalBind.inverse();
    }
}

int Skeleton::depth(int joint) const {
    int d = 0;
    while (joints[joint].parent >= 0) {
        joint = joints[joint].parent;
        ++d;
    }
    return d;
}

int Animation::keyCount() const {
    int n = 0;
    for (const auto& t : tracks) n += static_cast<int>(t.translation.size() + t.rotation.size() + t.scale.size());
    return n;
}

const JointTrack* Animation::trackOf(int joint) const {
    for (const auto& t : tracks)
        if (t.joint == joint) return &t;
    return nullptr;
}

bool Character::isRigged() const {
    if (skeleton.isEmpty()) return false;
    return std::any_of(meshes.begin(), meshes.end(), [](const Mesh& m) { return !m.skin.isEmpty(); });
}

int Character::vertexCount() const {
    int n = 0;
    for (const auto& m : meshes) n += m.vertexCount();
    return n;
}

int Character::faceCount() const {
    int n = 0;
    for (const auto& m : meshes) n += m.faceCount();
    return n;
}

Eigen::AlignedBox3d Character::bounds() const {
    Eigen::AlignedBox3d box;
    for (const auto& m : meshes) box.extend(boundingBox(m.V));
    return box;
}

int Character::findAnimation(const std::string& name) const {
    for (int i = 0; i < static_cast<int>(animations.size()); ++i)
        if (animations[i].name == name) return i;
    return -1;
}

namespace {

struct CellHash {
    size_t operator()(const std::array<long long, 3>& c) const {
        return static_cast<size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
};

/// Which concatenated vertices a face uses.
std::vector<char> usedVertices(const Character& character) {
    std::vector<char> used;
    for (const auto& m : character.meshes) {
        const size_t offset = used.size();
        used.resize(offset + m.vertexCount(), 0);
        for (Eigen::Index f = 0; f < m.F.rows(); ++f)
            for (int k = 0; k < 3; ++k)
                if (m.F(f, k) >= 0 && m.F(f, k) < m.vertexCount()) used[offset + m.F(f, k)] = 1;
    }
    return used;
}

/// Median length of the faces' non-zero edges (0 when there is none): the weld's scale. Unlike the bounding
/// box it ignores a stray far vertex (issue 16: one unused vertex at 1e5 welded 471 vertices into 183).
double medianEdgeLength(const Character& character) {
    std::vector<double> lengths;
    for (const auto& m : character.meshes)
        for (Eigen::Index f = 0; f < m.F.rows(); ++f)
            for (int k = 0; k < 3; ++k) {
                const double l = (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
                if (l > 0 && std::isfinite(l)) lengths.push_back(l);
            }
    if (lengths.empty()) return 0.0;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    return lengths[lengths.size() / 2];
}

/// Welds the vertices faces use by position alone: `weldedOf` and `originalOf` of `s` (clusters in order of
/// their first vertex); a vertex no face uses keeps weldedOf -1.
void weldByPosition(const Character& character, double relTolerance, WeldedSurface& s) {
    const std::vector<char> used = usedVertices(character);
    const double tol = std::max(relTolerance * medianEdgeLength(character), 1e-12);
    const double cell = 2 * tol;

    // Cell → its clusters as a list in order of creation (first, last; `nextInCell` links them): no vector
    // per cell.
    std::unordered_map<std::array<long long, 3>, std::pair<int, int>, CellHash> grid;
    grid.reserve(used.size());
    std::vector<Eigen::Vector3d> weldedPos;
    std::vector<int> nextInCell;
    int index = 0;
    for (const auto& m : character.meshes) {
        for (int v = 0; v < m.vertexCount(); ++v, ++index) {
            if (!used[index]) continue;
            const Eigen::Vector3d p = m.V.row(v).transpose();
            std::array<long long, 3> c;
            // Per axis, only the neighbour cell on the side p is nearer to can hold a position within tol (the
            // cell is 2 tol wide); both near the middle. Same cells in the same order as all 27, minus empty ones.
            std::array<int, 3> lo{}, hi{};
            for (int k = 0; k < 3; ++k) {
                // Clamped: with an edge-length tolerance a vertex at 1e30 would overflow the cell index.
                const double q = std::clamp(std::floor(p[k] / cell), -4e18, 4e18);
                c[k] = static_cast<long long>(q);
                const double frac = p[k] / cell - q;
                const bool exact = std::abs(q) < 1e9;  // else frac has too few digits: all three cells
                lo[k] = exact && frac > 0.5 + 1e-6 ? 0 : -1;
                hi[k] = exact && frac < 0.5 - 1e-6 ? 0 : 1;
            }
            int found = -1;
            for (int dx = lo[0]; dx <= hi[0] && found < 0; ++dx)
                for (int dy = lo[1]; dy <= hi[1] && found < 0; ++dy)
                    for (int dz = lo[2]; dz <= hi[2] && found < 0; ++dz) {
                        auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
                        if (it == grid.end()) continue;
                        for (int w = it->second.first; w >= 0; w = nextInCell[w])
                            if ((weldedPos[w] - p).norm() <= tol) {
                                found = w;
                                break;
                            }
                    }
            if (found < 0) {
                found = static_cast<int>(weldedPos.size());
                weldedPos.push_back(p);
                nextInCell.push_back(-1);
                s.originalOf.push_back(index);
                const auto [it, fresh] = grid.try_emplace(c, found, found);
                if (!fresh) nextInCell[it->second.second] = found, it->second.second = found;
            }
            s.weldedOf[index] = found;
        }
    }
}

/// Splits the position clusters by part: (cluster, part) pairs in order of their first vertex. Unchanged when
/// no cluster holds two parts.
void splitByPart(const MeshParts& parts, WeldedSurface& s) {
    const int clusters = static_cast<int>(s.originalOf.size());
    s.clusterOf.resize(clusters);
    std::iota(s.clusterOf.begin(), s.clusterOf.end(), 0);
    const std::vector<int> clusterOfOriginal = s.weldedOf;
    std::vector<int> firstPart(clusters, -1);
    bool mixed = false;
    for (size_t v = 0; v < s.weldedOf.size(); ++v) {
        const int part = parts.partOfVertex[v];
        if (part < 0) continue;
        int& fp = firstPart[s.weldedOf[v]];
        if (fp < 0) fp = part;
        else mixed = mixed || fp != part;
    }
    s.partOf = firstPart;
    if (!mixed) return;
    std::vector<std::vector<std::pair<int, int>>> splitOf(clusters);  // cluster → (part, welded vertex)
    std::vector<int> originalOf, partOf;
    for (size_t v = 0; v < s.weldedOf.size(); ++v) {
        const int cluster = s.weldedOf[v];
        if (cluster < 0) continue;
        const int part = parts.partOfVertex[v] >= 0 ? parts.partOfVertex[v] : firstPart[cluster];
        auto& list = splitOf[cluster];
        auto it = std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == part; });
        if (it == list.end()) {
            list.emplace_back(part, static_cast<int>(originalOf.size()));
            originalOf.push_back(static_cast<int>(v));
            partOf.push_back(part);
            it = list.end() - 1;
        }
        s.weldedOf[v] = it->second;
    }
    s.keptApart = static_cast<int>(originalOf.size()) - clusters;
    s.clusterOf.resize(originalOf.size());
    for (size_t w = 0; w < originalOf.size(); ++w) s.clusterOf[w] = clusterOfOriginal[originalOf[w]];
    s.originalOf = std::move(originalOf);
    s.partOf = std::move(partOf);
}

/// The positions the parts are found on: each position cluster (`s.weldedOf`), split where the copies of a
/// rigged mesh carry different weights (by more than kPartWeightDifference, L1), so a seam between them
/// joins no faces: the meshes of a character made of parts meet there, each with its own weights, and stay
/// apart. `positionOf` per original vertex; returns the number of positions.
int weightedPositions(const Character& character, const WeldedSurface& s, std::vector<int>& positionOf) {
    positionOf = s.weldedOf;
    int positions = static_cast<int>(s.originalOf.size());
    // Per cluster, its weight classes: (first original vertex's weights, position id).
    std::vector<std::vector<std::pair<const std::vector<Influence>*, int>>> classes(s.originalOf.size());
    for (size_t mi = 0; mi < character.meshes.size(); ++mi) {
        const Mesh& m = character.meshes[mi];
        if (m.skin.weights.size() != static_cast<size_t>(m.vertexCount())) continue;
        for (int v = 0; v < m.vertexCount(); ++v) {
            const int o = s.meshOffset[mi] + v, cluster = s.weldedOf[o];
            if (cluster < 0) continue;
            auto& list = classes[cluster];
            const auto it = std::find_if(list.begin(), list.end(), [&](const auto& c) {
                return weightDistance(*c.first, m.skin.weights[v]) <= kPartWeightDifference;
            });
            if (it != list.end()) {
                positionOf[o] = it->second;
            } else {
                positionOf[o] = list.empty() ? cluster : positions++;
                list.emplace_back(&m.skin.weights[v], positionOf[o]);
            }
        }
    }
    return positions;
}

}  // namespace

Character staticCharacter(const Character& character) {
    Character out;
    out.sourcePath = character.sourcePath;
    out.meshes = character.meshes;
    for (auto& m : out.meshes) m.skin = Skin{};
    out.materials = character.materials;
    return out;
}

Character riggedCopy(const Character& target, const Skeleton& skeleton, const std::vector<Animation>& clips) {
    Character ch;
    ch.sourcePath = target.sourcePath;
    ch.meshes = target.meshes;
    ch.materials = target.materials;
    ch.upAxis = target.upAxis;
    ch.unitScale = target.unitScale;
    ch.skeleton = skeleton;
    ch.animations = clips;
    return ch;
}

double weightDistance(const std::vector<Influence>& a, const std::vector<Influence>& b) {
    std::map<int, double> d;
    for (const Influence& x : a) d[x.joint] += x.weight;
    for (const Influence& x : b) d[x.joint] -= x.weight;
    double sum = 0;
    for (const auto& [j, w] : d) sum += std::abs(w);
    return sum;
}

WeldedSurface weldSurface(const Character& character, double relTolerance) {
    WeldedSurface s;
    int total = 0, totalFaces = 0;
    for (const auto& m : character.meshes) {
        s.meshOffset.push_back(total);
        total += m.vertexCount();
        totalFaces += m.faceCount();
    }
    s.weldedOf.assign(total, -1);
    weldByPosition(character, relTolerance, s);

    Eigen::MatrixX3i all(totalFaces, 3);
    for (size_t mi = 0, row = 0; mi < character.meshes.size(); ++mi) {
        const auto& m = character.meshes[mi];
        for (int f = 0; f < m.faceCount(); ++f, ++row) all.row(row) = m.F.row(f).array() + s.meshOffset[mi];
    }
    // The first vertex of each welded vertex gives its position (as the position weld always did).
    Eigen::MatrixX3d allV(total, 3);
    for (size_t mi = 0; mi < character.meshes.size(); ++mi)
        allV.middleRows(s.meshOffset[mi], character.meshes[mi].vertexCount()) = character.meshes[mi].V;
    std::vector<int> positionOf;
    Eigen::MatrixX3d positionV(weightedPositions(character, s, positionOf), 3);
    for (size_t o = 0; o < positionOf.size(); ++o)
        if (positionOf[o] >= 0) positionV.row(positionOf[o]) = allV.row(s.originalOf[s.weldedOf[o]]);
    const MeshParts parts = findMeshParts(all, positionOf, positionV);
    s.partCount = parts.count;
    splitByPart(parts, s);

    s.mesh.V.resize(static_cast<Eigen::Index>(s.originalOf.size()), 3);
    for (size_t i = 0; i < s.originalOf.size(); ++i)
        s.mesh.V.row(static_cast<Eigen::Index>(i)) = allV.row(s.originalOf[i]);

    std::vector<Eigen::Vector3i> faces;
    for (size_t mi = 0; mi < character.meshes.size(); ++mi) {
        const auto& m = character.meshes[mi];
        for (int f = 0; f < m.faceCount(); ++f) {
            Eigen::Vector3i t;
            for (int k = 0; k < 3; ++k) t[k] = s.weldedOf[s.meshOffset[mi] + m.F(f, k)];
            if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
                ++s.droppedFaces;
                continue;
            }
            faces.push_back(t);
        }
    }
    s.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i) s.mesh.F.row(i) = faces[i].transpose();
    return s;
}

std::vector<std::vector<Influence>> weldedWeights(const Character& character, const WeldedSurface& surface) {
    std::vector<std::vector<Influence>> out(surface.mesh.vertexCount());
    for (size_t mi = 0; mi < character.meshes.size(); ++mi) {
        const auto& m = character.meshes[mi];
        if (m.skin.isEmpty()) continue;
        for (int v = 0; v < m.vertexCount(); ++v) {
            const int w = surface.weldedOf[surface.meshOffset[mi] + v];
            if (w < 0) continue;  // no face uses it
            auto& dst = out[w];
            if (dst.empty()) dst = m.skin.weights[v];
        }
    }
    return out;
}

}  // namespace rt
