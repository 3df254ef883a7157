#include "core/markers/suggest_markers.h"

#include <Eigen/Eigenvalues>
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
#include "core/markers/side_by_side.h"
#include "core/rig/articulated_pose.h"
#include "core/correspondence/rigid_fit.h"

namespace rt {
namespace {

Eigen::Vector3d apply(const Eigen::Matrix4d& A, const Eigen::Vector3d& p) {
    return A.block<3, 3>(0, 0) * p + A.block<3, 1>(0, 3);
}

std::vector<int> strided(int n, int maxCount) {
    std::vector<int> out;
    const int step = std::max(1, n / std::max(1, maxCount));
    for (int i = 0; i < n; i += step) out.push_back(i);
    return out;
}

/// Area-weighted centroid and principal axes (columns, by falling variance) of a surface.
void principalAxes(const TriMesh& m, Eigen::Vector3d& centre, Eigen::Matrix3d& axes, double& spread) {
    const Eigen::VectorXd area = faceAreas(m);
    double total = 0;
    centre.setZero();
    for (int f = 0; f < m.faceCount(); ++f) {
        const Eigen::Vector3d c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
        centre += area[f] * c;
        total += area[f];
    }
    if (total <= 0) throw InputError("<surface>", "the surface has no area");
    centre /= total;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int f = 0; f < m.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d d = m.V.row(m.F(f, k)).transpose() - centre;
            C += area[f] / 3.0 * d * d.transpose();
        }
    C /= total;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    axes = eig.eigenvectors().rowwise().reverse();  // largest first
    spread = std::sqrt(std::max(C.trace(), 1e-300));
}

/// Mean surface distance both ways under `A` (source → target), each sample's distance capped at `cap`
/// (× target diagonal; a part that one side lacks counts once, not without bound).
double twoWayDistance(const TriMesh& source, const ClosestPointTree& sourceTree, const std::vector<int>& sourceSamples,
                      const TriMesh& target, const ClosestPointTree& targetTree, const std::vector<int>& targetSamples,
                      const Eigen::Matrix4d& A, double diag, double cap) {
    const double scale = std::cbrt(std::abs(A.block<3, 3>(0, 0).determinant()));
    const Eigen::Matrix4d Ainv = A.inverse();
    double sum = 0;
    for (int v : sourceSamples) {
        const auto hit = targetTree.closestWithin(apply(A, source.V.row(v).transpose()), cap * diag);
        sum += std::isfinite(hit.squaredDistance) ? std::min(cap, std::sqrt(hit.squaredDistance) / diag) : cap;
    }
    double back = 0;
    for (int v : targetSamples) {
        const auto hit = sourceTree.closestWithin(apply(Ainv, target.V.row(v).transpose()), cap * diag / scale);
        back += std::isfinite(hit.squaredDistance) ? std::min(cap, scale * std::sqrt(hit.squaredDistance) / diag) : cap;
    }
    return 0.5 * (sum / std::max<size_t>(1, sourceSamples.size()) + back / std::max<size_t>(1, targetSamples.size()));
}

int nearestCorner(const TriMesh& m, const SurfacePoint& p) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
        if (p.bary[i] > p.bary[k]) k = i;
    return m.F(p.face, k);
}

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

/// The source posed by the fit, in target space: positions, normals, each vertex's dominant joint, a tree.
struct PosedSource {
    TriMesh mesh;
    Eigen::MatrixX3d N;
    std::vector<int> joint;
    ClosestPointTree tree;
};

PosedSource posedSource(const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                        const ArticulatedPrefitResult& fit, int J) {
    PosedSource out;
    out.mesh = source;
    const Eigen::MatrixX3d N0 = vertexNormals(source);
    out.N = N0;
    out.joint.assign(source.vertexCount(), -1);
    const Eigen::Matrix3d S = fit.similarity.block<3, 3>(0, 0);
    for (int v = 0; v < source.vertexCount(); ++v) {
        const Eigen::Vector4d h(source.V(v, 0), source.V(v, 1), source.V(v, 2), 1.0);
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
        double sum = 0, best = 0;
        for (const Influence& inf : weights[v]) {
            if (inf.joint < 0 || inf.joint >= J || inf.weight <= 0) continue;
            const Eigen::Matrix4d& M = static_cast<int>(fit.skinning.size()) == J ? fit.skinning[inf.joint]
                                                                                  : Eigen::Matrix4d::Identity().eval();
            x += inf.weight * (M * h).head<3>();
            L += inf.weight * M.block<3, 3>(0, 0);
            sum += inf.weight;
            if (inf.weight > best) best = inf.weight, out.joint[v] = inf.joint;
        }
        if (sum <= 0) x = h.head<3>(), L.setIdentity(), sum = 1;
        out.mesh.V.row(v) = apply(fit.similarity, x / sum).transpose();
        const Eigen::Vector3d n = S * L * N0.row(v).transpose();
        if (n.norm() > 0) out.N.row(v) = n.normalized().transpose();
    }
    out.tree.build(out.mesh);
    return out;
}

struct Scorer {
    const Skeleton& sk;
    const TriMesh& target;
    const Eigen::MatrixX3d& targetN;
    const PosedSource& posed;
    double diag;
    const SuggestMarkersParams& params;

    bool adjacent(int a, int b) const {
        if (a == b) return true;
        if (a < 0 || b < 0) return false;
        return sk.joints[a].parent == b || sk.joints[b].parent == a;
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
    const TriMesh& fs = sourceProxy.mesh;
    const std::vector<std::vector<Influence>>& fw = sourceProxy.weights;
    const TriMesh& ft = targetProxy.mesh;

    // 1. The global alignment: principal axes, scale from the spreads, the 24 turns that map the fs's
    // axes onto the ft's (any order and sign, det +1), scored by the surface distance both ways.
    progress.update(0.0, "suggest: align");
    Eigen::Vector3d cs, ct;
    Eigen::Matrix3d Bs, Bt;
    double ss, st;
    principalAxes(fs, cs, Bs, ss);
    principalAxes(ft, ct, Bt, st);
    const double scale = st / ss;
    ClosestPointTree fsTree, ftTree;
    fsTree.build(fs);
    ftTree.build(ft);
    const std::vector<int> srcSamples = strided(fs.vertexCount(), params.alignSamples / 3);
    const std::vector<int> dstSamples = strided(ft.vertexCount(), params.alignSamples / 3);
    struct Flip {
        Eigen::Matrix4d A;
        double distance;
    };
    std::vector<Flip> flips;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& perm : perms)
        for (int signs = 0; signs < 8; ++signs) {
            Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
            for (int k = 0; k < 3; ++k) P(perm[k], k) = (signs >> k & 1) ? -1.0 : 1.0;
            const Eigen::Matrix3d R = Bt * P * Bs.transpose();
            if (R.determinant() < 0) continue;
            Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
            A.block<3, 3>(0, 0) = scale * R;
            A.block<3, 1>(0, 3) = ct - scale * R * cs;
            flips.push_back({A, twoWayDistance(fs, fsTree, srcSamples, ft, ftTree, dstSamples, A, diag, 0.1)});
        }
    std::sort(flips.begin(), flips.end(), [](const Flip& a, const Flip& b) { return a.distance < b.distance; });
    progress.checkCancelled();
    const std::vector<int> srcFine = strided(fs.vertexCount(), params.alignSamples);
    const std::vector<int> dstFine = strided(ft.vertexCount(), params.alignSamples);
    AlignmentRefinement icp;
    icp.rounds = 8;
    icp.keepDistance = 0.1;
    icp.minKeepDistance = 0.02;
    icp.shrink = 0.7;
    icp.maxNormalAngle = 60.0;
    icp.bothDirections = true;
    icp.maxTargetSamples = params.alignSamples;
    const int refined = std::min<int>(params.refinedFlips, static_cast<int>(flips.size()));
    runSideBySide(threads, refined, [&](int i, const Progress&) {  // each flip's refinement on its own
        flips[i].A = refineAlignment(fs, ft, flips[i].A, icp, &ftTree);
        flips[i].distance = twoWayDistance(fs, fsTree, srcFine, ft, ftTree, dstFine, flips[i].A, diag, 0.1);
    }, progress.sub(0.0, 0.3));
    std::sort(flips.begin(), flips.begin() + refined, [](const Flip& a, const Flip& b) { return a.distance < b.distance; });
    progress.update(0.3, "suggest: pose fit");

    // 2. The pose: the articulated pre-fit, started from the alignment through pseudo-pairs (the fs's
    // P-center heads and their nearest ft vertices) that hardly weigh against the surface terms.
    CandidateParams cp;
    cp.count = std::max(3, 2 * params.count);
    const CandidateResult fitHeads = computeCandidates(fs, cp, progress.sub(0.3, 0.4));

    // What step 3 needs of the whole meshes does not depend on the fit: the heads of both sides, the target's
    // tree and normals, made beside the fit (the same results as after it). The source's heads are the fit's
    // when the fit runs on the source itself.
    CandidateResult srcHeads, dstHeads;
    ClosestPointTree targetTree;
    Eigen::MatrixX3d targetN;
    std::exception_ptr sideError;
    std::vector<std::thread> sideJobs;
    {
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
                sideError = std::current_exception();
            }
        };
        if (threads > 1) sideJobs.emplace_back(side);
        else side();
    }
    // A failure or cancellation of the fit waits for the side job before the stack unwinds.
    struct JoinOnExit {
        std::vector<std::thread>& jobs;
        ~JoinOnExit() {
            for (auto& t : jobs)
                if (t.joinable()) t.join();
        }
    } joinOnExit{sideJobs};
    // Each stage pairs the heads with their nearest ft vertices under the last stage's pose; the first
    // fit sees far residuals (a limb turned by 45 degrees lies beyond the default robust scale), the last
    // the default ones.
    const auto pseudoPairs = [&](const PosedSource* posedNow, const Eigen::Matrix4d& alignment) {
        MarkerSet pseudo;
        for (int s : fitHeads.heads) {
            const Eigen::Vector3d x = posedNow ? Eigen::Vector3d(posedNow->mesh.V.row(s).transpose())
                                               : apply(alignment, fs.V.row(s).transpose());
            const auto hit = ftTree.closest(x);
            if (!hit.point.isValid()) continue;
            MarkerPair p;
            p.source = s;
            p.target = nearestCorner(ft, hit.point);
            p.sourcePosition = fs.V.row(s).transpose();
            p.targetPosition = ft.V.row(p.target).transpose();
            pseudo.pairs.push_back(p);
        }
        return pseudo;
    };
    const auto identityFit = [&](const Eigen::Matrix4d& alignment) {
        ArticulatedPrefitResult r;
        r.motion.assign(J, Eigen::Matrix4d::Identity());
        r.skinning = r.motion;
        r.similarity = alignment;
        return r;
    };
    const int stages = std::max(1, static_cast<int>(params.robustScales.size()));
    // One stage of the pose fit from `alignment` (the first stage) or from the pose `now`; a skipped fit's
    // reason goes to `warnings`.
    const auto fitStage = [&](int stage, const PosedSource* now, const Eigen::Matrix4d& alignment, const Progress& pr,
                              std::vector<std::string>& warnings) {
        ArticulatedPrefitParams pp = params.prefit;
        pp.markerWeight = stage == 0 ? params.pseudoMarkerWeight : params.laterMarkerWeight;
        if (!params.robustScales.empty()) pp.robustScale = params.robustScales[stage];
        if (stage == 0 && params.firstPrior > 0) pp.bindPriorStart = pp.selectionPrior = params.firstPrior;
        try {
            ArticulatedPrefitResult r = fitArticulatedPose(skeleton, fs, fw, ft, pseudoPairs(now, alignment), pp, pr);
            if (r.skinning.size() == static_cast<size_t>(J)) return r;
        } catch (const InputError& e) {
            warnings.push_back(std::string("pose fit skipped: ") + e.what());
        }
        return identityFit(alignment);
    };
    // The flips the alignment left close are told apart after the first stage of the pose fit (a body bent
    // forward or with its arms raised fits a wrong flip rigidly about as well as the right one). Those fits
    // are independent of each other: they run side by side (each on one thread; the same results as one
    // after the other), the first flip's reporting progress.
    int tried = 0;
    while (tried < refined && (tried == 0 || flips[tried].distance <= params.flipMargin * flips[0].distance)) ++tried;
    std::vector<ArticulatedPrefitResult> firstFits(tried);
    std::vector<std::vector<std::string>> firstWarnings(tried);
    const auto firstStage = [&](int i, const Progress& pr) {
        firstFits[i] = fitStage(0, nullptr, flips[i].A, pr, firstWarnings[i]);
    };
    runSideBySide(threads, tried, firstStage, progress.sub(0.5, 0.6));
    double bestDistance = 1e300;
    int bestFlip = 0;
    std::vector<double> afterFit;
    for (int i = 0; i < tried; ++i) {
        for (const std::string& w : firstWarnings[i]) out.warnings.push_back(w);
        const PosedSource p = posedSource(fs, fw, firstFits[i], J);
        const double d = twoWayDistance(p.mesh, p.tree, srcFine, ft, ftTree, dstFine, Eigen::Matrix4d::Identity(), diag, 0.1);
        afterFit.push_back(d);
        if (d < bestDistance) bestDistance = d, out.fit = firstFits[i], out.alignmentDistance = d, bestFlip = i;
    }
    out.alignment = flips[bestFlip].A;
    std::sort(afterFit.begin(), afterFit.end());
    out.secondDistance = afterFit.size() > 1 ? afterFit[1] : 1e300;
    if (out.secondDistance < 1.2 * out.alignmentDistance)
        out.warnings.push_back("the global alignment is ambiguous: the two best flips lie within 20 % in surface distance after the pose fit");
    for (int stage = 1; stage < stages; ++stage) {
        const PosedSource now = posedSource(fs, fw, out.fit, J);
        out.fit = fitStage(stage, &now, out.alignment, progress.sub(0.6 + 0.25 * (stage - 1) / stages, 0.6 + 0.25 * stage / stages),
                           out.warnings);
    }
    progress.update(0.85, "suggest: pairs");
    for (auto& t : sideJobs) t.join();
    if (sideError) std::rethrow_exception(sideError);

    // 3. Pairs from the heads of both sides, scored.
    const PosedSource posed = posedSource(source, weights, out.fit, J);
    const Scorer scorer{skeleton, target, targetN, posed, diag, params};
    std::vector<SuggestedPair> all;
    const auto add = [&](int s, int t) {
        SuggestedPair p;
        p.pair.source = s;
        p.pair.target = t;
        p.pair.sourcePosition = source.V.row(s).transpose();
        p.pair.targetPosition = target.V.row(t).transpose();
        p.joint = posed.joint[s];
        p.pair.name = p.joint >= 0 ? skeleton.joints[p.joint].name : std::string("surface");
        p.confidence = scorer.score(s, t);
        all.push_back(p);
    };
    for (int s : srcHeads.heads) {
        const auto hit = targetTree.closest(posed.mesh.V.row(s).transpose());
        if (hit.point.isValid()) add(s, nearestCorner(target, hit.point));
    }
    for (int t : dstHeads.heads) {
        const auto hit = posed.tree.closest(target.V.row(t).transpose());
        if (hit.point.isValid()) add(nearestCorner(posed.mesh, hit.point), t);
    }
    std::stable_sort(all.begin(), all.end(), [](const SuggestedPair& a, const SuggestedPair& b) { return a.confidence > b.confidence; });

    // 4. Keep the confident ones (no two on one vertex or within 1 % of the diagonal of each other).
    const auto clash = [&](const SuggestedPair& p) {
        for (const SuggestedPair& q : out.pairs)
            if (q.pair.source == p.pair.source || q.pair.target == p.pair.target ||
                (q.pair.targetPosition - p.pair.targetPosition).norm() < 0.01 * diag)
                return true;
        return false;
    };
    for (const SuggestedPair& p : all) {
        if (p.confidence >= params.minConfidence && !clash(p)) out.pairs.push_back(p);
        else out.dropped.push_back(p);
    }

    // 5. Every joint chain with geometry keeps a pair: its best, among the heads' pairs or else its own vertices.
    std::vector<double> own(J, 0.0);
    double totalMass = 0;
    for (const auto& list : weights)
        for (const Influence& inf : list)
            if (inf.joint >= 0 && inf.joint < J) own[inf.joint] += inf.weight, totalMass += inf.weight;
    const std::vector<double> sub = subtreeWeights(skeleton, weights);
    std::vector<int> branches(J, 0);
    for (int j = 0; j < J; ++j)
        if (skeleton.joints[j].parent >= 0 && sub[j] > 0) ++branches[skeleton.joints[j].parent];
    std::vector<int> chainOf(J);
    for (int j = 0; j < J; ++j) {  // parents first: a joint continues its parent's chain when it is the only branch
        const int p = skeleton.joints[j].parent;
        chainOf[j] = p >= 0 && branches[p] == 1 && skeleton.joints[p].parent >= 0 ? chainOf[p] : j;
    }
    std::vector<double> chainMass(J, 0.0);
    for (int j = 0; j < J; ++j) chainMass[chainOf[j]] += own[j];
    std::vector<bool> covered(J, false);
    for (const SuggestedPair& p : out.pairs)
        if (p.joint >= 0) covered[chainOf[p.joint]] = true;
    for (int c = 0; c < J; ++c) {
        if (chainOf[c] != c || covered[c] || chainMass[c] < params.minChainMass * totalMass) continue;
        SuggestedPair best;
        best.confidence = -1;
        for (const SuggestedPair& p : out.dropped)
            if (p.joint >= 0 && chainOf[p.joint] == c && p.confidence > best.confidence && !clash(p)) best = p;
        if (best.confidence < params.floorConfidence) {  // the chain's own vertices, every k-th
            std::vector<int> verts;
            for (int v = 0; v < source.vertexCount(); ++v)
                if (posed.joint[v] >= 0 && chainOf[posed.joint[v]] == c) verts.push_back(v);
            const int step = std::max<int>(1, static_cast<int>(verts.size()) / 300);
            for (size_t i = 0; i < verts.size(); i += step) {
                const auto hit = targetTree.closest(posed.mesh.V.row(verts[i]).transpose());
                if (!hit.point.isValid()) continue;
                const size_t before = all.size();
                add(verts[i], nearestCorner(target, hit.point));
                if (all.back().confidence > best.confidence && !clash(all.back())) best = all.back();
                all.resize(before);
            }
        }
        if (best.confidence >= params.floorConfidence) {
            best.chainCover = true;
            out.pairs.push_back(best);
        } else {
            out.uncoveredChains.push_back(skeleton.joints[c].name);
        }
    }
    if (!out.uncoveredChains.empty()) {
        std::string names;
        for (const auto& n : out.uncoveredChains) names += (names.empty() ? "" : ", ") + n;
        out.warnings.push_back("no confident pair for the joint chain(s) starting at " + names);
    }
    std::stable_sort(out.pairs.begin(), out.pairs.end(),
                     [](const SuggestedPair& a, const SuggestedPair& b) { return a.confidence > b.confidence; });
    if (out.pairs.size() < 3) throw InputError("<target>", "fewer than 3 marker pairs could be suggested (" +
                                                               std::to_string(out.pairs.size()) + " confident)");
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.update(1.0, "suggest: done");
    return out;
}

MarkerSuggestion suggestMarkers(const Character& source, const Character& target, const SuggestMarkersParams& params,
                                const Progress& progress) {
    if (!source.isRigged()) throw InputError(source.sourcePath, "the source is not rigged (no skeleton or no skin weights)");
    const WeldedSurface src = weldSurface(source), dst = weldSurface(target);
    try {
        return suggestMarkers(source.skeleton, src.mesh, weldedWeights(source, src), dst.mesh, params, progress);
    } catch (const InputError& e) {  // name the files, not "<source>" / "<target>"
        const std::string& file = e.path() == "<source>" ? source.sourcePath : e.path() == "<target>" ? target.sourcePath : e.path();
        throw InputError(file.empty() ? e.path() : file, e.problem());
    }
}

std::vector<double> pairConfidence(const MarkerSuggestion& fit, const Skeleton& skeleton, const TriMesh& source,
                                   const std::vector<std::vector<Influence>>& weights, const TriMesh& target,
                                   const MarkerSet& pairs, const SuggestMarkersParams& params) {
    const PosedSource posed = posedSource(source, weights, fit.fit, skeleton.jointCount());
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
