#include "core/markers/suggestion_pose.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "core/markers/limb_search.h"
#include "core/markers/side_by_side.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/mirror_plane.h"

namespace rt::suggestion {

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
        out.mesh.V.row(v) = applyTransform(fit.similarity, x / sum).transpose();
        const Eigen::Vector3d n = S * L * N0.row(v).transpose();
        if (n.norm() > 0) out.N.row(v) = n.normalized().transpose();
    }
    out.tree.build(out.mesh);
    return out;
}

PosedSource posedBySuggestion(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                              const MarkerSuggestion& s) {
    TriMesh posed = source;
    for (const Matrix4dList& skinning : s.startPoses) posed = poseBySkinning(posed, weights, skinning);
    return posedSource(posed, weights, s.fit, sk.jointCount());
}

namespace {

// The bind pose under `similarity`: every joint at its bind rotation.
ArticulatedPrefitResult bindPoseUnder(int J, const Eigen::Matrix4d& similarity) {
    ArticulatedPrefitResult r;
    r.motion.assign(J, Eigen::Matrix4d::Identity());
    r.skinning = r.motion;
    r.similarity = similarity;
    return r;
}

// Where a flip's fit starts: the proxy source and its skeleton, as they are or posed (`poses`: the skinning
// matrices that took them there, in order).
struct FitStart {
    Skeleton skeleton;
    TriMesh fs;
    std::vector<Matrix4dList> poses;
    std::vector<double> searchDegrees;  // per joint, the limb search's turn (empty: not searched)
    std::vector<Eigen::Vector3d> undoSearch;  // per joint, the turn (rotation vector) of the searched skeleton that undoes it
    Eigen::Matrix4d similarity = Eigen::Matrix4d::Identity();  // a searched start's: the alignment it was searched under
};

// After the first stage: the limb search from its pose (a limb that stage left far off, as a T-posed
// target's arms, is turned to where it lies on the target); nullopt when no limb turned.
std::optional<FitStart> searchedStart(const FitInputs& in, const FitStart& from, const ArticulatedPrefitResult& first) {
    if (first.skinning.size() != static_cast<size_t>(in.J)) return std::nullopt;
    FitStart posed;
    posed.skeleton = poseSkeleton(from.skeleton, first.motion);
    posed.fs = poseBySkinning(from.fs, in.fw, first.skinning);
    // The mirror pairs and plane of the unposed rig (the first stage moved the joints a little).
    const JointSymmetry& symmetry = in.symmetry;
    // Both sides symmetric: mirror poses (SuggestMarkersParams::symmetricSearch; the source tested once, in.sourceMirrored).
    Eigen::Vector3d normal, point;
    const bool mirrorPose = in.sourceMirrored && mirrorPlaneUnder(first.similarity, symmetry.normal, symmetry.point, in.ft, in.ftTree,
                                                                  kMirrorTolerance, in.params.minMirrored, normal, point);
    const LimbSearchResult search = searchLimbTurns(posed.skeleton, posed.fs, in.fw, first.similarity, in.ft, in.ftTree, in.ftN,
                                                    in.params.limbSearch, &symmetry, nullptr, mirrorPose);
    if (search.turned.empty()) return std::nullopt;
    FitStart s;
    s.skeleton = poseSkeleton(posed.skeleton, search.motion);
    s.fs = poseBySkinning(posed.fs, in.fw, search.skinning);
    s.poses = from.poses;
    s.poses.push_back(first.skinning);
    s.poses.push_back(search.skinning);
    s.similarity = first.similarity;
    s.searchDegrees.assign(in.J, 0.0);
    for (int j : search.turned) s.searchDegrees[j] = Eigen::AngleAxisd(search.turns[j]).angle() * 180.0 / M_PI;
    // On the searched skeleton a turn D_j composes as R_p D_j (ArticulatedPose); undoing the search's S_j under
    // its parent's motion R_p takes D_j = R_p S_jᵀ R_pᵀ.
    s.undoSearch.assign(in.J, Eigen::Vector3d::Zero());
    for (int j : search.turned) {
        const int p = posed.skeleton.joints[j].parent;
        const Eigen::Matrix3d Rp = p >= 0 ? Eigen::Matrix3d(search.motion[p].block<3, 3>(0, 0)) : Eigen::Matrix3d::Identity();
        const Eigen::AngleAxisd undo(Rp * search.turns[j].transpose() * Rp.transpose());
        s.undoSearch[j] = undo.angle() * undo.axis();
    }
    return s;
}

// The fs's P-center heads paired with their nearest ft vertices under the pose `posedNow` (or, before the
// first stage, the `alignment`): pseudo-pairs that hardly weigh against the surface terms.
MarkerSet pseudoPairs(const FitInputs& in, const FitStart& start, const std::vector<int>& heads, const PosedSource* posedNow,
                      const Eigen::Matrix4d& alignment) {
    MarkerSet pseudo;
    for (int s : heads) {
        const Eigen::Vector3d x = posedNow ? Eigen::Vector3d(posedNow->mesh.V.row(s).transpose())
                                           : applyTransform(alignment, start.fs.V.row(s).transpose());
        const auto hit = in.ftTree.closest(x);
        if (!hit.point.isValid()) continue;
        MarkerPair p;
        p.source = s;
        p.target = nearestCorner(in.ft, hit.point);
        p.sourcePosition = start.fs.V.row(s).transpose();
        p.targetPosition = in.ft.V.row(p.target).transpose();
        pseudo.pairs.push_back(p);
    }
    return pseudo;
}

// One stage of the pose fit from `alignment` (the first stage) or from the pose `now`. Each stage pairs the
// heads with their nearest ft vertices under the last stage's pose; the first fit sees far residuals (a limb
// turned by 45 degrees lies beyond the default robust scale), the last the default ones. A skipped fit's
// reason goes to `warnings`, and the pose stays the alignment's.
ArticulatedPrefitResult fitStage(const FitInputs& in, const FitStart& start, const std::vector<int>& heads, int stage, const PosedSource* now,
                                 const Eigen::Matrix4d& alignment, const Progress& pr, std::vector<std::string>& warnings) {
    const SuggestMarkersParams& params = in.params;
    ArticulatedPrefitParams pp = params.prefit;
    pp.markerWeight = stage == 0 ? params.pseudoMarkerWeight : params.laterMarkerWeight;
    if (!params.robustScales.empty()) pp.robustScale = params.robustScales[stage];
    if (stage == 0 && params.firstPrior > 0) pp.bindPriorStart = pp.selectionPrior = params.firstPrior;
    if (stage > 0 && params.laterDeadZone >= 0) pp.deadZone = pp.selectionZone = params.laterDeadZone;
    if (stage > 0 && !start.undoSearch.empty() && params.searchedPrior != 1.0) {
        // The joints the limb search turned: their prior weakened and pulled towards undoing the search's turn
        // (SuggestMarkersParams::searchedPrior).
        pp.jointPriorScale.assign(in.J, 1.0);
        for (int j = 0; j < in.J; ++j)
            if (start.searchDegrees[j] > 0) pp.jointPriorScale[j] = params.searchedPrior;
        pp.jointPriorCentre = start.undoSearch;
    }
    try {
        ArticulatedPrefitResult r =
            fitArticulatedPose(start.skeleton, start.fs, in.fw, in.ft, pseudoPairs(in, start, heads, now, alignment), pp, pr);
        if (r.skinning.size() == static_cast<size_t>(in.J)) return r;
    } catch (const InputError& e) {
        warnings.push_back(std::string("pose fit skipped: ") + e.what());
    }
    return bindPoseUnder(in.J, alignment);
}

// A fit after the first stage: from which start, its result and warnings.
struct Run {
    int finalist = 0;
    const FitStart* start = nullptr;
    ArticulatedPrefitResult fit;
    std::vector<std::string> warnings;
};

// The pose fit of one suggestion: the first stage from each close flip, then the later stages of the
// finalists, each from the first stage's pose and from the limb search's.
class PoseFit {
public:
    PoseFit(const FitInputs& in, const std::vector<int>& heads, const std::vector<AlignmentFlip>& flips, int threads)
        : m_in(in), m_heads(heads), m_flips(flips), m_threads(threads), m_plain{in.skeleton, in.fs, {}, {}, {}},
          m_stages(std::max(1, static_cast<int>(in.params.robustScales.size()))) {}

    double distanceOf(const ArticulatedPrefitResult& fit, const FitStart& start) const {
        const PosedSource p = posedSource(start.fs, m_in.fw, fit, m_in.J);
        return twoWayDistance(p.mesh, p.tree, m_in.srcFine, m_in.ft, m_in.ftTree, m_in.dstFine, Eigen::Matrix4d::Identity(),
                              m_in.diag, 0.1);
    }

    // The first stage from each of the first `tried` flips, side by side; the flips sorted by the distance
    // after it (afterFit: distance, flip).
    void firstStages(int tried, MarkerSuggestion& out, const Progress& progress) {
        m_firstFits.assign(tried, {});
        std::vector<std::vector<std::string>> warnings(tried);
        runSideBySide(m_threads, tried, [&](int i, const Progress& pr) {
            m_firstFits[i] = fitStage(m_in, m_plain, m_heads, 0, nullptr, m_flips[i].A, pr, warnings[i]);
        }, progress);
        for (int i = 0; i < tried; ++i) {
            for (const std::string& w : warnings[i]) out.warnings.push_back(w);
            m_afterFit.emplace_back(distanceOf(m_firstFits[i], m_plain), i);
        }
        std::sort(m_afterFit.begin(), m_afterFit.end());
        if (tried == 0) return;
        const int first = tieWinner(tried, [&](int i) { return m_afterFit[i].first; },
                                    [&](int i) { return turnAngle(m_flips[m_afterFit[i].second].A); });
        std::rotate(m_afterFit.begin(), m_afterFit.begin() + first, m_afterFit.begin() + first + 1);
    }

    // Each candidate (the first `candidates` flips after the first stage) is searched, from the first stage's
    // pose and from the bind pose under the flip's alignment: the first stage's compromise can leave a limb
    // where no turn of it lies on the target (a T-posed source onto arms hanging 70 deg lower: the first stage
    // tilts the body and turns nothing; searched from there, the upper arm only twists). A candidate's reach
    // is the nearest of its first stage's pose and its searched poses.
    void searchStarts(int candidates, const Progress& progress) {
        m_searched.assign(2 * candidates, std::nullopt);
        std::vector<double> searchedDistance(2 * candidates, 1e300);
        runSideBySide(m_threads, 2 * candidates, [&](int k, const Progress&) {
            const int flip = m_afterFit[k / 2].second;
            m_searched[k] = searchedStart(m_in, m_plain, k % 2 == 0 ? m_firstFits[flip] : bindPoseUnder(m_in.J, m_flips[flip].A));
            if (m_searched[k])  // the searched pose as it is
                searchedDistance[k] = distanceOf(bindPoseUnder(m_in.J, m_searched[k]->similarity), *m_searched[k]);
        }, progress);
        m_reach.assign(candidates, 0.0);
        for (int c = 0; c < candidates; ++c)
            m_reach[c] = std::min({m_afterFit[c].first, searchedDistance[2 * c], searchedDistance[2 * c + 1]});
    }

    // The finalists: the candidates whose reach is within `margin` of the nearest one's, nearest first; and when
    // the nearest two are the alignment as placed and a flip within kAmbiguousReach of each other, both: the
    // placement's limb search can reach a little nearer and still end farther (m_naked_combo_a: 0.0028 against
    // a flip's 0.0031, ending at 0.18 % against 0.07 %).
    void chooseFinalists(double margin) {
        std::vector<int> order(m_reach.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return m_reach[a] < m_reach[b]; });
        m_finalists.clear();
        for (int c : order)
            if (m_finalists.empty() || m_reach[c] < margin * m_reach[order[0]]) m_finalists.push_back(c);
        m_runnerUpReach = order.size() > 1 ? m_reach[order[1]] : 1e300;
        const auto placed = [&](int c) { return m_flips[m_afterFit[c].second].placed; };
        if (m_finalists.size() == 1 && order.size() > 1 && placed(order[0]) != placed(order[1]) &&
            m_reach[order[1]] < kAmbiguousReach * m_reach[order[0]])
            m_finalists.push_back(order[1]);
    }

    // Each finalist goes on from the first stage's pose and from its searched poses.
    void laterStages(const Progress& progress) {
        m_runs.clear();
        for (int f = 0; f < finalistCount(); ++f) {
            m_runs.push_back({f, &m_plain, {}, {}});
            for (int k = 2 * m_finalists[f]; k < 2 * m_finalists[f] + 2; ++k)
                if (m_searched[k]) m_runs.push_back({f, &*m_searched[k], {}, {}});
        }
        runSideBySide(m_threads, static_cast<int>(m_runs.size()), [&](int r, const Progress& pr) { runLater(m_runs[r], pr); },
                      progress);
    }

    // Per finalist: its plain run's distance and the run kept (the flips are told apart by it). The searched fit is kept only when it ends clearly nearer the target (searchMargin): a body
    // built differently fits a turned limb a little better, while its artist's bones stand as the source's
    // (f_dress: arms turned 29 deg).
    void keep(int finalists, std::vector<double>& plainDistance, std::vector<double>& keptDistance, std::vector<int>& kept) const {
        plainDistance.assign(finalists, 0.0);
        keptDistance.assign(finalists, 0.0);
        kept.assign(finalists, 0);
        for (int f = 0, r = 0; f < finalists; ++f) {
            plainDistance[f] = keptDistance[f] = distanceOf(m_runs[r].fit, m_plain);
            kept[f] = r;
            double searched = 1e300;  // the nearer of the searched runs, kept when clearly nearer than the plain one
            for (int s = r + 1; s < static_cast<int>(m_runs.size()) && m_runs[s].finalist == f; ++s) {
                const double d = distanceOf(m_runs[s].fit, *m_runs[s].start);
                if (d < searched && d < (1.0 - m_in.params.searchMargin) * plainDistance[f]) kept[f] = s, keptDistance[f] = searched = d;
            }
            while (r < static_cast<int>(m_runs.size()) && m_runs[r].finalist == f) ++r;
        }
    }

    const std::vector<std::pair<double, int>>& afterFit() const { return m_afterFit; }
    const Run& run(int r) const { return m_runs[r]; }
    int finalistCount() const { return static_cast<int>(m_finalists.size()); }
    int flipOf(int finalist) const { return m_afterFit[m_finalists[finalist]].second; }
    int candidateOf(int finalist) const { return m_finalists[finalist]; }
    /// Whether another candidate's reach lies within `factor` of the nearest one's.
    bool runnerUpWithin(double factor) const { return m_runnerUpReach < factor * m_reach[m_finalists[0]]; }

private:
    void runLater(Run& run, const Progress& pr) const {
        const int i = flipOf(run.finalist);
        run.fit = m_firstFits[i];
        if (run.start != &m_plain) {  // the search's pose carries the first stage's: the fit goes on from identity
            run.fit = bindPoseUnder(m_in.J, run.start->similarity);
        }
        for (int stage = 1; stage < m_stages; ++stage) {
            const PosedSource now = posedSource(run.start->fs, m_in.fw, run.fit, m_in.J);
            run.fit = fitStage(m_in, *run.start, m_heads, stage, &now, m_flips[i].A,
                               pr.sub(static_cast<double>(stage - 1) / m_stages, static_cast<double>(stage) / m_stages), run.warnings);
        }
    }

    const FitInputs& m_in;
    const std::vector<int>& m_heads;
    const std::vector<AlignmentFlip>& m_flips;
    int m_threads;
    const FitStart m_plain;
    int m_stages;
    std::vector<ArticulatedPrefitResult> m_firstFits;
    std::vector<std::pair<double, int>> m_afterFit;
    std::vector<std::optional<FitStart>> m_searched;  // per candidate, two
    std::vector<double> m_reach;                       // per candidate
    std::vector<int> m_finalists;                      // candidates, nearest reach first
    double m_runnerUpReach = 1e300;                    // the second nearest candidate's reach
    std::vector<Run> m_runs;
};

}  // namespace

// The flips the alignment left close are told apart after the first stage (a body bent forward or with its
// arms raised fits a wrong flip rigidly about as well as the right one). Those fits are independent of each
// other: they run side by side (each on one thread; the same results as one after the other).
void fitPose(const FitInputs& in, const std::vector<int>& heads, const std::vector<AlignmentFlip>& flips, int refined, int threads,
             MarkerSuggestion& out, const Progress& progress) {
    const SuggestMarkersParams& params = in.params;
    int tried = 0;
    while (tried < refined && (tried == 0 || flips[tried].distance <= params.flipMargin * flips[0].distance)) ++tried;
    PoseFit fit(in, heads, flips, threads);
    fit.firstStages(tried, out, progress.sub(0.5, 0.6));
    const auto& afterFit = fit.afterFit();
    // Flips the first stage leaves within `candidateMargin` of the nearest are searched, and those whose reach
    // then lies within `finalistMargin` of the nearest are fitted to the end; the one whose final pose lies
    // nearest wins. A T-posed body bent forward fits a left/right-swapped flip about as well until the arms and
    // legs have turned; with the arms raised, a knee bent and the head turned (the set's m_naked_combo_a) a flip
    // turned 74 deg ends the first stage nearest, but searched the right one reaches 0.07 % and the other 0.33 %.
    int candidates = 1;
    while (candidates < static_cast<int>(afterFit.size()) && afterFit[candidates].first < params.candidateMargin * afterFit[0].first)
        ++candidates;
    fit.searchStarts(candidates, progress.sub(0.6, 0.65));
    fit.chooseFinalists(params.finalistMargin);
    const int finalists = fit.finalistCount();
    fit.laterStages(progress.sub(0.65, 0.85));
    std::vector<double> plainDistance, keptDistance;
    std::vector<int> kept;
    fit.keep(finalists, plainDistance, keptDistance, kept);
    int best = 0;
    double bestDistance = keptDistance[0];
    const auto ambiguous = [&](const char* after) {
        out.warnings.push_back(std::string("the global alignment is ambiguous: the two best flips lie within 20 % in surface "
                                           "distance after the ") + after);
    };
    out.secondDistance = 1e300;  // the runner-up: the other finalists' kept fits, or the other flips after the first stage
    if (finalists > 1) {
        // Told apart by the fits kept: a T-posed dress fits a flip turned a quarter as well as the right one
        // until the arms are searched (2.15 % both, plain; the right one searched 0.79 %). A tie: the smaller turn.
        std::vector<int> order(finalists);
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keptDistance[a] < keptDistance[b]; });
        best = order[tieWinner(finalists, [&](int i) { return keptDistance[order[i]]; },
                               [&](int i) { return turnAngle(flips[fit.flipOf(order[i])].A); })];
        bestDistance = keptDistance[best];
        for (int f = 0; f < finalists; ++f)
            if (f != best) out.secondDistance = std::min(out.secondDistance, keptDistance[f]);
        if (out.secondDistance < kAmbiguousReach * bestDistance) ambiguous("pose fit");
    } else {
        for (int c = 0; c < static_cast<int>(afterFit.size()); ++c)
            if (c != fit.candidateOf(0)) out.secondDistance = std::min(out.secondDistance, afterFit[c].first);
        if (fit.runnerUpWithin(kAmbiguousReach)) ambiguous("limb search");
    }
    const Run& run = fit.run(kept[best]);
    for (const std::string& w : run.warnings) out.warnings.push_back(w);
    out.fit = run.fit;
    out.startPoses = run.start->poses;
    out.searchDegrees = run.start->searchDegrees;
    out.alignment = flips[fit.flipOf(best)].A;
    out.alignmentDistance = bestDistance;
}

}  // namespace rt::suggestion
