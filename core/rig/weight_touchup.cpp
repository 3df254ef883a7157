#include "core/rig/weight_touchup.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <queue>
#include <set>

namespace rt {

namespace {

/// replaceStrayWeights: a patch is stray when smaller than this share of the patches it meets together. 0.05 /
/// 0.1 / 0.25 / 0.5 / 1 all free the fingers of BCN_Epileptic.X with the forearms twisted 40° (max 52 -> 3.1 %);
/// from 0.25 on a patch of five vertices on m_hero_tunic with suggested pairs is replaced too, its mean 0.179 ->
/// 0.185 % (docs/quality.md, session 21).
constexpr double kStrayPatchShare = 0.1;

void normalizeOne(std::vector<Influence>& list) {
    list.erase(std::remove_if(list.begin(), list.end(), [](const Influence& i) { return !(i.weight > 0); }), list.end());
    double sum = 0;
    for (const auto& i : list) sum += i.weight;
    if (sum > 0)
        for (auto& i : list) i.weight /= sum;
    std::sort(list.begin(), list.end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
}

std::map<int, double> asMap(const std::vector<Influence>& list) {
    std::map<int, double> m;
    for (const auto& i : list) m[i.joint] += i.weight;
    return m;
}

std::vector<Influence> asList(const std::map<int, double>& m) {
    std::vector<Influence> list;
    for (const auto& [j, w] : m)
        if (w > 0) list.push_back({j, w});
    return list;
}

/// Sets `joint`'s weight to `w` (0..1); the others share 1 − w in their old proportions.
void setJointWeight(std::vector<Influence>& list, int joint, double w) {
    std::map<int, double> m = asMap(list);
    m.erase(joint);
    double others = 0;
    for (const auto& [j, x] : m) others += x;
    if (others > 0)
        for (auto& [j, x] : m) x *= (1.0 - w) / others;
    else
        w = 1.0;  // nothing else to take the rest
    m[joint] = w;
    list = asList(m);
    normalizeOne(list);
}

double weightOf(const std::vector<Influence>& list, int joint) {
    double w = 0;
    for (const auto& i : list)
        if (i.joint == joint) w += i.weight;
    return w;
}

}  // namespace

void normalizeWeights(VertexWeights& W, const std::vector<int>& vertices) {
    if (vertices.empty())
        for (auto& list : W) normalizeOne(list);
    else
        for (int v : vertices)
            if (v >= 0 && v < static_cast<int>(W.size())) normalizeOne(W[v]);
}

void smoothWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const std::vector<double>& amount,
                   int joint) {
    const VertexWeights old = W;  // one Jacobi pass: every vertex reads the weights from before it
    for (size_t v = 0; v < W.size(); ++v) {
        const double a = std::clamp(amount[v], 0.0, 1.0);
        if (a <= 0 || neighbours[v].empty()) continue;
        if (joint >= 0) {
            double mean = 0;
            for (int u : neighbours[v]) mean += weightOf(old[u], joint);
            mean /= neighbours[v].size();
            const double w = weightOf(old[v], joint);
            setJointWeight(W[v], joint, std::clamp((1 - a) * w + a * mean, 0.0, 1.0));
            continue;
        }
        std::map<int, double> m;
        for (const auto& [j, x] : asMap(old[v])) m[j] += (1 - a) * x;
        for (int u : neighbours[v])
            for (const auto& i : old[u]) m[i.joint] += a * i.weight / neighbours[v].size();
        W[v] = asList(m);
        normalizeOne(W[v]);
    }
}

void paintWeight(VertexWeights& W, const std::vector<double>& amount, int joint, double delta) {
    for (size_t v = 0; v < W.size(); ++v) {
        if (amount[v] <= 0) continue;
        const double w = weightOf(W[v], joint);
        setJointWeight(W[v], joint, std::clamp(w + amount[v] * delta, 0.0, 1.0));
    }
}

void mirrorWeights(VertexWeights& W, const std::vector<int>& mirrorOf, const std::vector<int>& jointMirror,
                   const std::vector<char>& receive) {
    const VertexWeights old = W;
    for (size_t v = 0; v < W.size(); ++v) {
        const int m = mirrorOf[v];
        if (!receive[v] || m < 0 || m >= static_cast<int>(old.size())) continue;
        std::map<int, double> out;
        for (const auto& i : old[m]) {
            const int j = i.joint >= 0 && i.joint < static_cast<int>(jointMirror.size()) ? jointMirror[i.joint] : i.joint;
            out[j] += i.weight;
        }
        W[v] = asList(out);
        normalizeOne(W[v]);
    }
}

namespace {

/// Bones between every two joints (breadth first over the tree from each).
std::vector<std::vector<int>> boneHops(const Skeleton& skeleton) {
    const int J = skeleton.jointCount();
    std::vector<std::vector<int>> adjacent(J);
    for (int j = 0; j < J; ++j)
        if (skeleton.joints[j].parent >= 0) adjacent[j].push_back(skeleton.joints[j].parent), adjacent[skeleton.joints[j].parent].push_back(j);
    std::vector<std::vector<int>> hops(J, std::vector<int>(J, J + 1));
    for (int s = 0; s < J; ++s) {
        std::queue<int> open;
        open.push(s);
        hops[s][s] = 0;
        while (!open.empty()) {
            const int a = open.front();
            open.pop();
            for (int b : adjacent[a])
                if (hops[s][b] > hops[s][a] + 1) hops[s][b] = hops[s][a] + 1, open.push(b);
        }
    }
    return hops;
}

/// The bones between every two joints and each joint's depth: whether two lie far apart on two branches.
struct BoneDistances {
    std::vector<std::vector<int>> hops;
    std::vector<int> depth;

    explicit BoneDistances(const Skeleton& skeleton) : hops(boneHops(skeleton)) {
        for (int j = 0; j < skeleton.jointCount(); ++j) depth.push_back(skeleton.depth(j));
    }
    /// At least `minHops` bones apart and neither above the other (then the bones between them would be the
    /// difference of their depths).
    bool isFar(int minHops, int a, int b) const { return hops[a][b] >= minHops && hops[a][b] != std::abs(depth[a] - depth[b]); }
};

/// replaceStrayWeights' patches: vertices joined across each edge whose two largest-weight joints (`dom`) lie
/// fewer than `minHops` bones apart or one above the other (a tail's tip folded onto its root is a line an
/// artist's weights can jump along; two branches are not). A patch is stray when it meets the rest of the
/// surface only across larger jumps and is smaller than kStrayPatchShare of the patches it meets together.
struct StrayPatches {
    std::vector<int> patch;  ///< per vertex, its patch (-1: no weights)
    std::vector<char> stray; ///< per patch
};

StrayPatches strayPatches(const std::vector<int>& dom, const std::vector<std::vector<int>>& neighbours, const BoneDistances& bones,
                          int minHops) {
    const size_t n = std::min(dom.size(), neighbours.size());
    const auto inMesh = [&](int u) { return u >= 0 && static_cast<size_t>(u) < n && dom[u] >= 0; };
    StrayPatches out;
    out.patch.assign(n, -1);
    std::vector<int> size;
    for (size_t s = 0; s < n; ++s) {
        if (dom[s] < 0 || out.patch[s] >= 0) continue;
        const int id = static_cast<int>(size.size());
        size.push_back(0);
        std::queue<size_t> open;
        open.push(s);
        out.patch[s] = id;
        while (!open.empty()) {
            const size_t v = open.front();
            open.pop();
            ++size[id];
            for (int u : neighbours[v])
                if (inMesh(u) && out.patch[u] < 0 && !bones.isFar(minHops, dom[v], dom[u])) out.patch[u] = id, open.push(u);
        }
    }
    std::vector<std::set<int>> meets(size.size());
    for (size_t v = 0; v < n; ++v)
        for (int u : neighbours[v])
            if (out.patch[v] >= 0 && inMesh(u) && out.patch[u] != out.patch[v]) meets[out.patch[v]].insert(out.patch[u]);
    out.stray.assign(size.size(), 0);
    for (size_t p = 0; p < size.size(); ++p) {
        double around = 0;
        for (int q : meets[p]) around += size[q];
        out.stray[p] = around > 0 && size[p] < kStrayPatchShare * around;
    }
    return out;
}

/// Within two edges of a stray patch of two or more vertices that took its neighbours' weights, a share on one
/// of its former joints that lies far from the vertex's own joint and from every neighbour's (the thigh's in a
/// finger blended with the patch) is dropped.
void trimAroundPatches(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const BoneDistances& bones, int minHops,
                       const StrayPatches& patches, const std::vector<int>& formerDom) {
    const int J = static_cast<int>(bones.depth.size());
    const size_t n = std::min(W.size(), neighbours.size());
    const auto inMesh = [&](int u) { return u >= 0 && static_cast<size_t>(u) < n; };
    std::map<int, std::vector<size_t>> members;
    for (size_t v = 0; v < n; ++v)
        if (patches.patch[v] >= 0 && patches.stray[patches.patch[v]]) members[patches.patch[v]].push_back(v);
    std::vector<int> dom(n);
    for (size_t v = 0; v < n; ++v) dom[v] = dominantJoint(W[v], J);
    const VertexWeights settled = W;
    for (const auto& [id, list] : members) {
        if (list.size() < 2) continue;  // a single vertex: its neighbours' blends stay as they are
        std::set<int> former;
        std::set<size_t> ring(list.begin(), list.end());
        for (size_t v : list) former.insert(formerDom[v]);
        for (int step = 0; step < 2; ++step)
            for (size_t v : std::vector<size_t>(ring.begin(), ring.end()))
                for (int u : neighbours[v])
                    if (inMesh(u)) ring.insert(static_cast<size_t>(u));
        for (size_t v : ring) {
            if (dom[v] < 0) continue;
            const auto far = [&](const Influence& i) {
                if (!former.count(i.joint) || !bones.isFar(minHops, i.joint, dom[v])) return false;
                for (int u : neighbours[v])
                    if (inMesh(u) && dom[u] >= 0 && !bones.isFar(minHops, i.joint, dom[u])) return false;
                return true;
            };
            std::vector<Influence> kept = settled[v];
            kept.erase(std::remove_if(kept.begin(), kept.end(), far), kept.end());
            if (kept.size() == settled[v].size() || kept.empty()) continue;
            W[v] = kept;
            normalizeOne(W[v]);
        }
    }
}

}  // namespace

int fillFromOutside(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const std::vector<char>& unsettled) {
    const size_t n = std::min(W.size(), neighbours.size());
    const auto inMesh = [&](int u) { return u >= 0 && static_cast<size_t>(u) < n; };
    std::vector<int> layer(n, -1);
    std::vector<std::vector<size_t>> layers(1);
    for (size_t v = 0; v < n; ++v)
        if (unsettled[v])
            for (int u : neighbours[v])
                if (inMesh(u) && !unsettled[u] && layer[v] < 0) layer[v] = 0, layers[0].push_back(v);
    for (size_t l = 0; l < layers.size(); ++l) {
        std::vector<size_t> next;
        for (size_t v : layers[l])
            for (int u : neighbours[v])
                if (inMesh(u) && unsettled[u] && layer[u] < 0) layer[u] = static_cast<int>(l) + 1, next.push_back(u);
        if (!next.empty()) layers.push_back(std::move(next));
    }
    int filled = 0;
    for (size_t l = 0; l < layers.size(); ++l) {
        std::vector<std::vector<Influence>> rows;
        for (size_t v : layers[l]) {
            std::map<int, double> mean;
            for (int u : neighbours[v])
                if (inMesh(u) && (!unsettled[u] || (layer[u] >= 0 && layer[u] < static_cast<int>(l))))
                    for (const Influence& i : W[u]) mean[i.joint] += i.weight;
            rows.push_back(asList(mean));
            normalizeOne(rows.back());
        }
        for (size_t k = 0; k < rows.size(); ++k) W[layers[l][k]] = rows[k];
        filled += static_cast<int>(rows.size());
    }
    return filled;
}

int replaceStrayWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const Skeleton& skeleton,
                        int minHops) {
    const int J = skeleton.jointCount();
    if (minHops <= 0 || J == 0) return 0;
    const BoneDistances bones(skeleton);
    const std::vector<std::vector<int>>& hops = bones.hops;
    const size_t n = std::min(W.size(), neighbours.size());
    std::vector<int> dom(W.size());
    for (size_t v = 0; v < W.size(); ++v) dom[v] = dominantJoint(W[v], J);
    // A vertex far from every neighbour, or a patch of them.
    const StrayPatches patches = strayPatches(dom, neighbours, bones, minHops);
    std::vector<char> stray(n, 0);
    for (size_t v = 0; v < n; ++v) {
        if (dom[v] < 0) continue;
        stray[v] = patches.stray[patches.patch[v]];
        int nearest = J + 1, counted = 0;
        for (int u : neighbours[v])
            if (u >= 0 && static_cast<size_t>(u) < n && dom[u] >= 0) nearest = std::min(nearest, hops[dom[v]][dom[u]]), ++counted;
        if (counted > 0 && nearest >= minHops) stray[v] = 1;
    }
    const int replaced = fillFromOutside(W, neighbours, stray);
    trimAroundPatches(W, neighbours, bones, minHops, patches, dom);
    return replaced;
}

std::vector<double> brushFalloff(const TriMesh& mesh, const Eigen::Vector3d& center, double radius) {
    std::vector<double> a(mesh.vertexCount(), 0.0);
    if (radius <= 0) return a;
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const double d2 = (mesh.V.row(v).transpose() - center).squaredNorm() / (radius * radius);
        if (d2 < 1) a[v] = (1 - d2) * (1 - d2);
    }
    return a;
}

}  // namespace rt
