#include "core/markers/suggest_markers.h"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <unordered_map>
#include <numeric>

#include "core/correspondence/closest_point.h"
#include "core/error.h"
#include "core/markers/candidates.h"
#include "core/markers/flip_alignment.h"
#include "core/markers/side_by_side.h"
#include "core/markers/suggestion_pose.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/mirror_plane.h"

namespace rt {
namespace {

using namespace suggestion;

/// A coarse copy of a surface for the pose fit: vertices clustered on a grid whose cell gives about
/// `maxVertices` cells on the surface (cell² = area / maxVertices), faces that collapse dropped; weights
/// averaged per cluster. Meshes up to 1.5 × maxVertices are kept as they are.
struct Proxy {
    TriMesh mesh;
    std::vector<std::vector<Influence>> weights;
};

Proxy proxyOf(const TriMesh& m, const std::vector<std::vector<Influence>>* weights, int maxVertices) {
    Proxy out;
    if (maxVertices <= 0 || m.vertexCount() <= 1.5 * maxVertices) {
        out.mesh = m;
        if (weights) out.weights = *weights;
        return out;
    }
    const double cell = std::sqrt(std::max(faceAreas(m).sum(), 1e-300) / maxVertices);
    std::unordered_map<long long, int> index;
    std::vector<int> of(m.vertexCount());
    std::vector<Eigen::Vector3d> sum;
    std::vector<int> count;
    std::vector<std::map<int, double>> w;
    for (int v = 0; v < m.vertexCount(); ++v) {
        const Eigen::Vector3d p = m.V.row(v).transpose();
        const long long key = (static_cast<long long>(std::floor(p.x() / cell)) & 0x1fffff) << 42 |
                              (static_cast<long long>(std::floor(p.y() / cell)) & 0x1fffff) << 21 |
                              (static_cast<long long>(std::floor(p.z() / cell)) & 0x1fffff);
        const auto [it, fresh] = index.emplace(key, static_cast<int>(sum.size()));
        if (fresh) sum.emplace_back(Eigen::Vector3d::Zero()), count.push_back(0), w.emplace_back();
        of[v] = it->second;
        sum[it->second] += p;
        ++count[it->second];
        if (weights)
            for (const Influence& inf : (*weights)[v]) w[it->second][inf.joint] += inf.weight;
    }
    out.mesh.V.resize(static_cast<Eigen::Index>(sum.size()), 3);
    for (size_t c = 0; c < sum.size(); ++c) out.mesh.V.row(c) = (sum[c] / count[c]).transpose();
    std::vector<Eigen::Vector3i> faces;
    for (int f = 0; f < m.faceCount(); ++f) {
        const int a = of[m.F(f, 0)], b = of[m.F(f, 1)], c = of[m.F(f, 2)];
        if (a != b && b != c && a != c) faces.emplace_back(a, b, c);
    }
    out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(f) = faces[f].transpose();
    if (weights) {
        out.weights.resize(sum.size());
        for (size_t c = 0; c < sum.size(); ++c) {
            double total = 0;
            for (const auto& [j, x] : w[c]) total += x;
            for (const auto& [j, x] : w[c]) out.weights[c].push_back({j, x / total});
        }
    }
    return out;
}

// A pair's confidence under the fitted pose: the two points near each other (× distanceScale of the diagonal),
// their normals alike, and the posed source's vertex nearest the target point on the same or an adjacent joint.
struct Scorer {
    const Skeleton& skeleton;
    const TriMesh& target;
    const Eigen::MatrixX3d& targetN;
    const PosedSource& posed;
    double diag;
    const SuggestMarkersParams& params;

    bool adjacent(int a, int b) const {
        if (a == b) return true;
        if (a < 0 || b < 0) return false;
        return skeleton.joints[a].parent == b || skeleton.joints[b].parent == a;
    }
    double score(int s, int t) const {
        const Eigen::Vector3d ps = posed.mesh.V.row(s).transpose(), pt = target.V.row(t).transpose();
        const double d = (ps - pt).norm() / diag / params.distanceScale;
        const double cn = std::max(0.0, posed.N.row(s).dot(targetN.row(t)));
        const auto back = posed.tree.closest(pt);
        const int s2 = back.point.isValid() ? nearestCorner(posed.mesh, back.point) : -1;
        const double region = s2 >= 0 && adjacent(posed.joint[s], posed.joint[s2]) ? 1.0 : 0.0;
        return std::min(1.0, std::exp(-d * d) * cn * region);
    }
};

// What step 3 needs of the whole meshes does not depend on the fit: the heads of both sides, the target's
// tree and normals, made on a thread of their own beside the fit (the same results as after it). The
// source's heads are the fit's when the fit runs on the source itself. A failure or cancellation of the fit
// waits for the job before the stack unwinds.
class WholeMeshJob {
public:
    CandidateResult srcHeads, dstHeads;
    ClosestPointTree targetTree;
    Eigen::MatrixX3d targetN;

    void start(const TriMesh& source, const TriMesh& target, const Proxy& sourceProxy, const CandidateResult& fitHeads,
               const SuggestMarkersParams& params, int threads, const Progress& progress) {
        const bool sameSource = sourceProxy.mesh.V.rows() == source.V.rows() && sourceProxy.mesh.F.rows() == source.F.rows();
        if (sameSource) srcHeads = fitHeads;
        const Progress quiet = progress.cancelOnly();
        const auto side = [&, sameSource, quiet] {
            try {
                omp_set_num_threads(1);  // this thread's own regions; the fit keeps the others
                CandidateParams c;
                c.count = std::max(3, 2 * params.count);
                if (!sameSource) srcHeads = computeCandidates(source, c, quiet);
                c.count = std::max(3, params.count);
                dstHeads = computeCandidates(target, c, quiet);
                targetTree.build(target);
                targetN = vertexNormals(target);
            } catch (...) {
                m_error = std::current_exception();
            }
        };
        if (threads > 1) m_thread = std::thread(side);
        else side();
    }
    /// Waits for the job; rethrows its failure.
    void finish() {
        if (m_thread.joinable()) m_thread.join();
        if (m_error) std::rethrow_exception(m_error);
    }
    ~WholeMeshJob() {
        if (m_thread.joinable()) m_thread.join();
    }

private:
    std::thread m_thread;
    std::exception_ptr m_error;
};

// Steps 3-5 on the whole meshes under the fitted pose: candidate pairs, scored by the Scorer it extends.
struct PairPicker : Scorer {
    const TriMesh& source;
    const std::vector<std::vector<Influence>>& weights;
    const WholeMeshJob& whole;

    SuggestedPair make(int s, int t) const {
        SuggestedPair p;
        p.pair.source = s;
        p.pair.target = t;
        p.pair.sourcePosition = source.V.row(s).transpose();
        p.pair.targetPosition = target.V.row(t).transpose();
        p.joint = posed.joint[s];
        p.pair.name = p.joint >= 0 ? skeleton.joints[p.joint].name : std::string("surface");
        p.confidence = score(s, t);
        return p;
    }
    // No two kept pairs on one vertex or within 1 % of the diagonal of each other.
    bool clashes(const std::vector<SuggestedPair>& kept, const SuggestedPair& p) const {
        for (const SuggestedPair& q : kept)
            if (q.pair.source == p.pair.source || q.pair.target == p.pair.target ||
                (q.pair.targetPosition - p.pair.targetPosition).norm() < 0.01 * diag)
                return true;
        return false;
    }
    // Step 3: pairs from the heads of both sides (each head with the nearest vertex of the other side),
    // most confident first.
    std::vector<SuggestedPair> headPairs() const {
        std::vector<SuggestedPair> all;
        for (int s : whole.srcHeads.heads) {
            const auto hit = whole.targetTree.closest(posed.mesh.V.row(s).transpose());
            if (hit.point.isValid()) all.push_back(make(s, nearestCorner(target, hit.point)));
        }
        for (int t : whole.dstHeads.heads) {
            const auto hit = posed.tree.closest(target.V.row(t).transpose());
            if (hit.point.isValid()) all.push_back(make(nearestCorner(posed.mesh, hit.point), t));
        }
        std::stable_sort(all.begin(), all.end(),
                         [](const SuggestedPair& a, const SuggestedPair& b) { return a.confidence > b.confidence; });
        return all;
    }
    // Step 4: the confident pairs that clash with none kept before them go to out.pairs, the others to out.dropped.
    void keepConfident(const std::vector<SuggestedPair>& all, MarkerSuggestion& out) const {
        for (const SuggestedPair& p : all) {
            if (p.confidence >= params.minConfidence && !clashes(out.pairs, p)) out.pairs.push_back(p);
            else out.dropped.push_back(p);
        }
    }
    // The chain of each joint (the first joint of its chain): a joint continues its parent's chain when it is
    // the only branch with geometry.
    std::vector<int> chains() const {
        const int J = skeleton.jointCount();
        const std::vector<double> sub = subtreeWeights(skeleton, weights);
        std::vector<int> branches(J, 0);
        for (int j = 0; j < J; ++j)
            if (skeleton.joints[j].parent >= 0 && sub[j] > 0) ++branches[skeleton.joints[j].parent];
        std::vector<int> chainOf(J);
        for (int j = 0; j < J; ++j) {  // parents first
            const int p = skeleton.joints[j].parent;
            chainOf[j] = p >= 0 && branches[p] == 1 && skeleton.joints[p].parent >= 0 ? chainOf[p] : j;
        }
        return chainOf;
    }
    // The best pair of group `g` (groupOf: each joint's group) that clashes with no kept pair: among the dropped
    // ones, or else (below `floor`) among the group's own vertices, every k-th, with their nearest target vertices.
    SuggestedPair bestOfGroup(int g, const std::vector<int>& groupOf, double floor, const MarkerSuggestion& out) const {
        SuggestedPair best;
        best.confidence = -1;
        for (const SuggestedPair& p : out.dropped)
            if (p.joint >= 0 && groupOf[p.joint] == g && p.confidence > best.confidence && !clashes(out.pairs, p)) best = p;
        if (best.confidence >= floor) return best;
        std::vector<int> verts;
        for (int v = 0; v < source.vertexCount(); ++v)
            if (posed.joint[v] >= 0 && groupOf[posed.joint[v]] == g) verts.push_back(v);
        const int step = std::max<int>(1, static_cast<int>(verts.size()) / 300);
        for (size_t i = 0; i < verts.size(); i += step) {
            const auto hit = whole.targetTree.closest(posed.mesh.V.row(verts[i]).transpose());
            if (!hit.point.isValid()) continue;
            const SuggestedPair p = make(verts[i], nearestCorner(target, hit.point));
            if (p.confidence > best.confidence && !clashes(out.pairs, p)) best = p;
        }
        return best;
    }
    // Every group (groupOf[j]: the first joint of j's group) whose own skin weight is at least `minMass` of
    // the whole and that has no kept pair gets its best one if it scores at least `floor` (marked as a cover
    // when `markCover`); returns the groups left without.
    std::vector<int> coverGroups(const std::vector<int>& groupOf, double minMass, double floor, bool markCover,
                                 MarkerSuggestion& out) const {
        const int J = skeleton.jointCount();
        std::vector<double> mass(J, 0.0);
        double total = 0;
        for (const auto& list : weights)
            for (const Influence& inf : list)
                if (inf.joint >= 0 && inf.joint < J) mass[groupOf[inf.joint]] += inf.weight, total += inf.weight;
        std::vector<bool> covered(J, false);
        for (const SuggestedPair& p : out.pairs)
            if (p.joint >= 0) covered[groupOf[p.joint]] = true;
        std::vector<int> left;
        for (int g = 0; g < J; ++g) {
            if (groupOf[g] != g || covered[g] || mass[g] < minMass * total) continue;
            SuggestedPair best = bestOfGroup(g, groupOf, floor, out);
            if (best.confidence >= floor) {
                best.chainCover = markCover;
                out.pairs.push_back(best);
            } else {
                left.push_back(g);
            }
        }
        return left;
    }
    // Step 5: every joint chain with geometry keeps a pair (its best, among the heads' pairs or else its own
    // vertices; the chains left without one are named in a warning); then every joint with enough weight
    // gets one if it scores well enough.
    void coverChains(MarkerSuggestion& out) const {
        for (int c : coverGroups(chains(), params.minChainMass, params.floorConfidence, true, out))
            out.uncoveredChains.push_back(skeleton.joints[c].name);
        if (!out.uncoveredChains.empty()) {
            std::string names;
            for (const auto& n : out.uncoveredChains) names += (names.empty() ? "" : ", ") + n;
            out.warnings.push_back("no confident pair for the joint chain(s) starting at " + names);
        }
        std::vector<int> self(skeleton.jointCount());
        for (int j = 0; j < skeleton.jointCount(); ++j) self[j] = j;
        coverGroups(self, params.minJointMass, params.jointFloorConfidence, false, out);
    }
    // Step 6: with a mirror symmetry on both sides, each kept pair's mirror image (the source vertex nearest
    // its reflection in the rig's plane, the target vertex nearest its reflection in the target's plane),
    // kept by the same rules (minConfidence, no clash): a symmetric character gets symmetric pairs, so neither
    // side's knee is placed by pairs the other lacks. The target counts as symmetric by its surface (a
    // vertex's reflection within the tolerance of the surface, as the skeleton's mirror asks,
    // findSkeletonMirror); where it is posed asymmetrically the image lies off the posed source and scores
    // low.
    void mirrorPairs(const Eigen::Matrix4d& similarity, MarkerSuggestion& out) const {
        const JointSymmetry rig = findJointSymmetry(skeleton);
        if (!rig.found) return;
        // The target's plane: the rig's by the fit's similarity, refined on the target's surface.
        Eigen::Vector3d normal, point;
        if (!mirrorPlaneUnder(similarity, rig.normal, rig.point, target, whole.targetTree, kMirrorTolerance, params.minMirrored, normal,
                              point))
            return;
        ClosestPointTree sourceTree;
        sourceTree.build(source);
        const double sourceDiagonal = std::max(boundingBoxDiagonal(source.V), 1e-12);
        // The vertex of `mesh` nearest the point y (through `tree`), when within the tolerance × `diagonal`.
        const auto nearestVertex = [](const TriMesh& mesh, const ClosestPointTree& tree, const Eigen::Vector3d& y, double diagonal) {
            const auto hit = tree.closest(y);
            if (!hit.point.isValid()) return -1;
            const int u = nearestCorner(mesh, hit.point);
            return (mesh.V.row(u).transpose() - y).norm() <= kMirrorTolerance * diagonal ? u : -1;
        };
        const std::vector<SuggestedPair> kept = out.pairs;
        for (const SuggestedPair& p : kept) {
            const int s = nearestVertex(source, sourceTree, rig.reflect(source.V.row(p.pair.source).transpose()), sourceDiagonal);
            const int t = nearestVertex(target, whole.targetTree, reflectInPlane(normal, point, target.V.row(p.pair.target).transpose()), diag);
            if (s < 0 || t < 0 || s == p.pair.source) continue;  // none, or on the plane
            const SuggestedPair m = make(s, t);
            if (m.confidence < params.minConfidence || clashes(out.pairs, m)) continue;
            out.pairs.push_back(m);
        }
    }
};

/// A placement P among the refined flips by its fine distance alone (so the flip margin decides whether it is posed
/// at all: a target placed elsewhere or in other units is not), unless a refined flip or a placement added before
/// already places the source's samples within `near` (RMS, × diagonal) of where P does: from there the fit reaches
/// P as it would from P itself (the subdivided m_naked → f_dress pair: its best flip 2.1 % off the placement, both
/// fits ending at 1.213 %; m_naked_combo_b's 10 %).
void addPlacement(const FlipSearch& search, double near, const Eigen::Matrix4d& P, std::vector<AlignmentFlip>& flips, int& refined) {
    if (search.sourceFine.empty()) return;
    for (int i = 0; i < refined; ++i) {
        double sum = 0;
        for (int v : search.sourceFine) {
            const Eigen::Vector3d x = search.source.V.row(v).transpose();
            sum += (applyTransform(flips[i].A, x) - applyTransform(P, x)).squaredNorm();
        }
        const double rms = std::sqrt(sum / std::max<size_t>(1, search.sourceFine.size()));
        if (rms < near * search.diag) return;
    }
    AlignmentFlip placed{P, twoWayDistance(search.source, search.sourceTree, search.sourceFine, search.target, search.targetTree,
                                           search.targetFine, P, search.diag, 0.1)};
    placed.placed = true;
    // Among the refined ones by distance; the first (the tie winner) stays first unless clearly farther.
    int at = 1;
    while (at < refined && flips[at].distance <= placed.distance) ++at;
    if (placed.distance < flips[0].distance - kFlipTie) at = 0;
    flips.insert(flips.begin() + at, placed);
    ++refined;
}

/// The alignment "as placed": the target as it stands in the source's frame and units (identity), and the same
/// turned about the vertical (Y, as every character is imported) by a tilted flip's turn about it, beside the
/// flips (SuggestMarkersParams::asPlaced). The flips' ICP fits the whole body rigidly, so a body bent forward or
/// with its legs apart tilts and shrinks the flip (m_naked, T-pose + legs apart 30 + spine forward 30: turned 22
/// deg, scale 0.89, its pose fit ending 1.0 % from the target; turned a quarter about the vertical, 11 % mean
/// error with no poor-fit warning). Characters from one pipeline share their frame and units and stand upright;
/// there the files' placement, or its turn about the vertical, is the right start.
void addAsPlaced(const FlipSearch& search, double near, double tilt, std::vector<AlignmentFlip>& flips, int& refined) {
    std::vector<Eigen::Matrix4d> placements{Eigen::Matrix4d::Identity()};
    // The turn about the vertical of each flip the rigid fit cannot tell from the best (within kAmbiguousReach)
    // that tilts the source more than `tilt` (degrees) but keeps it upright (its up in the upper half): a flip
    // standing upright is its own placement. (From every refined flip: m_naked_combo_a's flips turned 74 and 90
    // deg, 9 deg tilted and 1.3-1.4 times as far as the best, gave a placement that won, 0.026 -> 0.188 %. From the
    // best alone: combo_b turned 45 deg, whose best flip is upside down, stayed at 4.0 %.)
    for (int i = 0; i < refined && flips[i].distance <= kAmbiguousReach * flips[0].distance; ++i) {
        const double scale = std::cbrt(flips[i].A.block<3, 3>(0, 0).determinant());
        if (!(scale > 0)) continue;
        const Eigen::Matrix3d R = flips[i].A.block<3, 3>(0, 0) / scale;
        const Eigen::Vector3d x = R * Eigen::Vector3d::UnitX(), up = R * Eigen::Vector3d::UnitY();
        if (!(up.y() > 0 && up.y() <= std::cos(tilt * M_PI / 180.0))) continue;  // upright (x then leaves the vertical) and tilted
        Eigen::Matrix4d turned = Eigen::Matrix4d::Identity();
        turned.block<3, 3>(0, 0) = Eigen::AngleAxisd(std::atan2(-x.z(), x.x()), Eigen::Vector3d::UnitY()).toRotationMatrix();
        placements.push_back(turned);
    }
    for (const Eigen::Matrix4d& P : placements) addPlacement(search, near, P, flips, refined);
}

}  // namespace

MarkerSet MarkerSuggestion::markers() const {
    MarkerSet set;
    for (const SuggestedPair& p : pairs) {
        set.pairs.push_back(p.pair);
        set.pairs.back().suggested = true;
        set.pairs.back().confidence = p.confidence;
    }
    return set;
}

MarkerSuggestion suggestMarkers(const Skeleton& skeleton, const TriMesh& source,
                                const std::vector<std::vector<Influence>>& weights, const TriMesh& target,
                                const SuggestMarkersParams& params, const Progress& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    // The threads: whole fits side by side, OpenMP's regions inside them on one thread (they are small
    // on the proxies: a second thread mostly waits at their barriers). The caller's setting comes back.
    const int threads = std::max(1, omp_get_max_threads());
    struct RestoreThreads {
        int n;
        ~RestoreThreads() { omp_set_num_threads(n); }
    } restoreThreads{threads};
    omp_set_num_threads(1);
    const int J = skeleton.jointCount();
    if (J == 0) throw InputError("<source>", "the source has no skeleton: nothing to suggest markers for");
    if (static_cast<int>(weights.size()) != source.vertexCount())
        throw InputError("<source>", "skin weights do not match the source surface");
    if (source.faceCount() == 0) throw InputError("<source>", "the source has no triangles");
    if (target.faceCount() == 0) throw InputError("<target>", "the target has no triangles");
    MarkerSuggestion out;
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);

    // The fit runs on proxies of at most about `fitVertices` vertices (vertex clustering): the pose is the
    // skeleton's, and a 25k mesh says no more about it than a 3k one.
    const Proxy sourceProxy = proxyOf(source, &weights, params.fitVertices);
    const Proxy targetProxy = proxyOf(target, nullptr, params.fitVertices);

    // 1. The global alignment.
    progress.update(0.0, "suggest: align");
    FitInputs in{skeleton, sourceProxy.mesh, sourceProxy.weights, targetProxy.mesh, params, diag, J, {}, {}, {}, {}, {}, {}, false};
    in.fsTree.build(in.fs);
    in.ftTree.build(in.ft);
    in.srcFine = stridedIndices(in.fs.vertexCount(), params.alignSamples);
    in.dstFine = stridedIndices(in.ft.vertexCount(), params.alignSamples);
    in.ftN = vertexNormals(in.ft);
    in.symmetry = findJointSymmetry(skeleton);
    Eigen::Vector3d planeNormal, planePoint;
    in.sourceMirrored = params.symmetricSearch && in.symmetry.found &&
                        mirrorPlaneUnder(Eigen::Matrix4d::Identity(), in.symmetry.normal, in.symmetry.point, in.fs, in.fsTree,
                                         kMirrorTolerance, params.minMirrored, planeNormal, planePoint);
    const FlipSearch search{in.fs, in.fsTree, in.ft, in.ftTree, in.srcFine, in.dstFine, diag, params.alignSamples,
                            params.refinedFlips, params.scaleFromArea};
    int refined = 0;
    std::vector<AlignmentFlip> flips = alignmentFlips(search, threads, refined, progress.sub(0.0, 0.3));
    // Within a poor fit's distance of a flip a placement is no other start; within the dead zone a flip is upright.
    if (params.asPlaced) addAsPlaced(search, params.poorFitDistance, params.prefit.deadZone, flips, refined);
    progress.update(0.3, "suggest: pose fit");

    // 2. The pose: the articulated pre-fit, started from the alignment through pseudo-pairs (the fs's
    // P-center heads and their nearest ft vertices), beside the whole meshes' heads and trees for step 3.
    CandidateParams cp;
    cp.count = std::max(3, 2 * params.count);
    const CandidateResult fitHeads = computeCandidates(in.fs, cp, progress.sub(0.3, 0.4));
    WholeMeshJob whole;
    whole.start(source, target, sourceProxy, fitHeads, params, threads, progress);
    fitPose(in, fitHeads.heads, flips, refined, threads, out, progress);
    out.poorFit = out.alignmentDistance > params.poorFitDistance;
    if (out.poorFit) {
        char text[200];
        std::snprintf(text, sizeof text, "the posed source lies %.1f %% of the diagonal from the target (more than %.1f %%): "
                      "a poor fit, the suggested pairs are likely wrong; check them or place pairs by hand",
                      100 * out.alignmentDistance, 100 * params.poorFitDistance);
        out.warnings.push_back(text);
    }
    progress.update(0.85, "suggest: pairs");
    whole.finish();

    // 3.-5. Pairs from the heads of both sides, scored; the confident ones kept; every chain covered.
    const PosedSource posed = posedBySuggestion(skeleton, source, weights, out);
    const PairPicker picker{{skeleton, target, whole.targetN, posed, diag, params}, source, weights, whole};
    picker.keepConfident(picker.headPairs(), out);
    picker.coverChains(out);
    if (params.mirrorPairs) picker.mirrorPairs(out.fit.similarity, out);
    std::stable_sort(out.pairs.begin(), out.pairs.end(),
                     [](const SuggestedPair& a, const SuggestedPair& b) { return a.confidence > b.confidence; });
    if (out.pairs.size() < 3) throw InputError("<target>", "fewer than 3 marker pairs could be suggested (" +
                                                               std::to_string(out.pairs.size()) + " confident)");
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.update(1.0, "suggest: done");
    return out;
}

std::vector<double> clipTurnRange(const Character& character) {
    const Skeleton& sk = character.skeleton;
    std::vector<double> out(sk.jointCount(), 0.0);
    for (const Animation& clip : character.animations)
        for (const JointTrack& track : clip.tracks) {
            if (track.joint < 0 || track.joint >= sk.jointCount()) continue;
            const Eigen::Quaterniond bind(sk.joints[track.joint].localBind.block<3, 3>(0, 0).normalized());
            for (const auto& key : track.rotation)
                out[track.joint] = std::max(out[track.joint], bind.angularDistance(key.value.normalized()) * 180.0 / M_PI);
        }
    return out;
}

namespace {

/// SuggestMarkersParams::turnBeyondClips: the joints the fitted pose turns beyond their clips, poor when
/// they carry enough of the skin (turnBeyondClipsMass).
void flagTurnsBeyondClips(const Character& source, const std::vector<std::vector<Influence>>& weights,
                          const SuggestMarkersParams& params, MarkerSuggestion& s) {
    const Skeleton& sk = source.skeleton;
    if (params.turnBeyondClips <= 0 || s.fit.turnDegrees.size() != static_cast<size_t>(sk.jointCount())) return;
    const std::vector<double> range = clipTurnRange(source);
    const std::vector<double> mass = jointWeights(sk, weights);
    const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
    int worst = -1;
    double worstExcess = 0, worstTurn = 0, beyond = 0;
    for (int j = 0; j < sk.jointCount(); ++j) {
        if (mass[j] <= 0) continue;
        const double turn = (s.searchDegrees.size() > static_cast<size_t>(j) ? s.searchDegrees[j] : 0.0) + s.fit.turnDegrees[j];
        const double excess = turn - (std::max(range[j], params.turnBeyondClips) + params.turnBeyondClips);
        if (excess <= 0) continue;
        beyond += mass[j];
        if (excess > worstExcess) worst = j, worstExcess = excess, worstTurn = turn;
    }
    if (worst < 0 || beyond < params.turnBeyondClipsMass * total) return;
    char text[400];
    std::snprintf(text, sizeof text, "the fitted pose turns joints carrying %.0f %% of the skin beyond anything the source's clips do "
                  "(worst: '%s' by %.0f degrees, where the clips turn it at most %.0f): a poor fit, the suggested pairs are "
                  "likely wrong; check them or place pairs by hand", 100 * beyond / total, sk.joints[worst].name.c_str(),
                  worstTurn, range[worst]);
    s.warnings.push_back(text);
    s.poorFit = true;
}

}  // namespace

MarkerSuggestion suggestMarkers(const Character& source, const Character& target, const SuggestMarkersParams& params,
                                const Progress& progress) {
    if (!source.isRigged()) throw InputError(source.sourcePath, "the source is not rigged (no skeleton or no skin weights)");
    const WeldedSurface src = weldSurface(source), dst = weldSurface(target);
    try {
        const std::vector<std::vector<Influence>> weights = weldedWeights(source, src);
        MarkerSuggestion s = suggestMarkers(source.skeleton, src.mesh, weights, dst.mesh, params, progress);
        flagTurnsBeyondClips(source, weights, params, s);
        return s;
    } catch (const InputError& e) {  // name the files, not "<source>" / "<target>"
        const std::string& file = e.path() == "<source>" ? source.sourcePath : e.path() == "<target>" ? target.sourcePath : e.path();
        throw InputError(file.empty() ? e.path() : file, e.problem());
    }
}

std::vector<double> pairConfidence(const MarkerSuggestion& fit, const Skeleton& skeleton, const TriMesh& source,
                                   const std::vector<std::vector<Influence>>& weights, const TriMesh& target,
                                   const MarkerSet& pairs, const SuggestMarkersParams& params) {
    const PosedSource posed = posedBySuggestion(skeleton, source, weights, fit);
    const Eigen::MatrixX3d targetN = vertexNormals(target);
    const Scorer scorer{skeleton, target, targetN, posed, std::max(boundingBoxDiagonal(target.V), 1e-12), params};
    std::vector<double> out;
    for (const MarkerPair& p : pairs.pairs) {
        const bool ok = p.source >= 0 && p.source < source.vertexCount() && p.target >= 0 && p.target < target.vertexCount();
        out.push_back(ok ? scorer.score(p.source, p.target) : 0.0);
    }
    return out;
}

void saveSuggestedMarkers(const MarkerSuggestion& suggestion, const std::string& path, const MarkerFileInfo& info) {
    std::vector<double> confidence;
    for (const SuggestedPair& p : suggestion.pairs) confidence.push_back(p.confidence);
    saveMarkers(suggestion.markers(), path, info, &confidence);
}

}  // namespace rt
