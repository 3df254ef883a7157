#pragma once
// Internal to core/rig: the articulated pre-fit's solver (fitArticulatedPose, articulated_prefit.h). Its
// schedule, residuals and steps are in pose_fitter.cpp; the trust test, the length evidence, the hidden
// chains and the result in pose_fitter_trust.cpp.
#include <Eigen/Dense>
#include <cmath>
#include <utility>
#include <vector>

#include "core/correspondence/closest_point.h"
#include "core/mesh/point_grid.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/articulated_prefit.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/normal_equations.h"

namespace rt::detail {

/// One residual of a round, its closest point fixed: dir · (x(sample) − y), x the posed aligned sample.
struct Residual {
    int vertex;            ///< source (welded) vertex
    Eigen::Vector3d dir;   ///< unit direction (plane normal, or an axis for markers)
    Eigen::Vector3d y;     ///< target point
    double weight;
};

/// The pose state: similarity x = s R v' + t, the joints' turns and log bone lengths.
struct PoseState {
    double s = 1;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    std::vector<Eigen::Matrix3d> turns;
    std::vector<double> logLengths;
};

/// Shrinks a value a ≥ 0 below about `zone`: a·r/(1 + r), r = (a/zone)^k.
inline double shrinkValue(double a, double zone, double sharpness) {
    if (zone <= 0 || a <= 0) return a;
    const double r = std::pow(a / zone, sharpness);
    return a * r / (1 + r);
}

/// The fit (see fitArticulatedPose): state, schedule and the steps of one round.
class PoseFitter {
public:
    PoseFitter(const Skeleton& skeleton, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
               const TriMesh& target, const std::vector<const MarkerPair*>& marks, const ArticulatedPrefitParams& params,
               const ClosestPointTree* targetTree);
    PoseFitter(const PoseFitter&) = delete;  // m_tree may point at its own m_ownTree
    PoseFitter& operator=(const PoseFitter&) = delete;
    bool usable() const { return m_diag > 0 && !m_tree->isEmpty(); }

    ArticulatedPrefitResult run(const Eigen::Matrix4d& start, const Progress& progress);

private:
    double priorOf(int round) const;
    Eigen::Vector3d place(const PoseState& st, int v) const { return st.s * st.R * m_model.pose(v, nullptr) + st.t; }

    /// This round's closest points at the current pose (both directions) and the markers; returns the RMS
    /// distance (× diagonal).
    double findResiduals();

    /// The prior on the log lengths: the turns' prior, or while the lengths are probed at least
    /// lengthProbePrior.
    double lengthPrior(double lambda, bool refining) const;
    double priorScale(int j) const;
    Eigen::Vector3d priorCentre(int j) const;
    double priorEnergy(const PoseState& st, double lambda, double twist, bool refining) const;
    double energyOf(const PoseState& st, double lambda, double twist, bool refining);

    int lengthIndex(int j) const { return 7 + 3 * m_model.freeCount() + m_model.lengthVarOf(j); }
    double twistOf(bool refining) const;

    /// The normal equations of this round's residuals and the priors at the current state; `parentRot`
    /// receives each free joint's parent rotation (the frame of its turn).
    NormalEquations normalEquations(double lambda, bool refining, std::vector<Eigen::Matrix3d>& parentRot);

    /// The unknowns a step moves: the similarity, and the selected joints' turns and lengths (when free).
    std::vector<bool> activeUnknowns(bool jointsFree) const;

    /// One Levenberg–Marquardt step on this round's residuals, taken only when it lowers the energy.
    void step(bool jointsFree, double lambda, bool refining);

    /// This state's energy with its own closest points (the weak prior's), and its RMS residual.
    std::pair<double, double> freshEnergy();

    /// `rounds` steps of the kept unknowns at the final prior; the last round's RMS (`rms` after none).
    double refine(int rounds, ArticulatedPrefitResult& out, double rms);

    /// The turns within the dead zone (deadZone) and the length changes within theirs (lengthZone) are
    /// dropped before the last refinement (ArticulatedPrefitParams::refitAfterZones); returns whether any was.
    /// (Tried: a joint whose mirror joint also turned going by the pair's mean, so the pair is dropped or kept
    /// together. Worse on the sets: docs/quality.md, issue 12, session 15.)
    bool dropInZones();

    /// Occam's test on each kept turn, smallest first: the turn goes back to the bind rotation and the other
    /// kept unknowns are refined for `pruneRounds`; the simpler pose stays when its energy is no higher. A
    /// turn the fit made up for another (a forearm bent while its upper arm swung short) does not survive
    /// once the other is free to finish its turn; a real turn raises the energy. Returns the final RMS.
    double prune(ArticulatedPrefitResult& out);

    /// Selection: a turn (a length change) within its dead zone under the strong prior is the bodies'
    /// difference in shape; it goes back to the bind pose. The others are refined at the weak prior.
    bool select();

    /// Per joint: the weighted fraction of its own samples that lie on the target (distance and normals).
    /// Per joint, the weight of its own samples (`all`), of those on the target (`trusted`: within trustDistance,
    /// normals within trustAngle) and of the others under the target's surface (`under`: a leg inside a skirt, by
    /// the nearest face's normal), at the current pose.
    struct TrustSums {
        std::vector<double> all, trusted, under;
        double fraction(int j) const { return all[j] > 0 ? trusted[j] / all[j] : -1.0; }  // -1: no geometry of its own
    };
    TrustSums trustSums();
    std::vector<double> trustedFraction(const TrustSums& t) const;

    /// Per probed bone length: the energy its change alone explains (the rise of the round's energy when it
    /// goes back to the bind length and every other unknown follows: ℓ² / (H⁻¹)ℓℓ in the quadratic model),
    /// as a fraction of the data energy.
    std::vector<double> lengthEvidence();

    /// ArticulatedPrefitParams::hiddenChainTop, after the trust test and the refinement: the tops of hidden chains
    /// (a joint whose own geometry failed the test and lies mostly under the target's surface, whose parent's did
    /// not) where the hand-placed marker pairs on the trusted geometry below are left off by more than
    /// trustDistance (RMS): they turn again; per top, its own pairs below. Fills m_hiddenVertex with the vertices
    /// whose dominant joint lies in such a chain (from its top down while hidden).
    struct HiddenTops {
        std::vector<bool> top;
        std::vector<std::vector<const MarkerPair*>> pairs;
    };
    HiddenTops hiddenChains();

    /// RMS distance of `pairs` (source vertex posed, target vertex) at the current state.
    double pairResidual(const std::vector<const MarkerPair*>& pairs);

    /// The tops of hidden chains (hiddenChains) turn again and the kept unknowns are refined; kept only when that
    /// brings the pairs below every top within trustDistance (RMS), else the state before stands. Whether kept.
    bool reviveHiddenTops(ArticulatedPrefitResult& out, double& rms);

    /// Whether bone j's mirror bone (another joint) was probed at the same factor, within lengthZone.
    bool mirrored(int j, const std::vector<double>& probed) const;

    /// Trust: a joint keeps its turn only where its own geometry now lies on the target (a knee under a robe
    /// does not: the robe is not the leg); a bone its length only where both ends' geometry does. Trusted
    /// joints' frames are settled (turned or not). Returns whether any unknown is kept.
    bool decide(ArticulatedPrefitResult& out);

    /// The dead zones, then the result.
    void finish(ArticulatedPrefitResult& out);

    const Skeleton& m_sk;
    const TriMesh& m_source;
    const std::vector<std::vector<Influence>>& m_weights;
    const TriMesh& m_target;
    const std::vector<const MarkerPair*>& m_marks;
    const ArticulatedPrefitParams& m_params;
    ArticulatedPose m_model;
    int m_J;
    double m_diag = 0, m_mu = 1e-4;
    bool m_probing = m_params.lengthsProbed;
    int m_unknowns = 0;
    ClosestPointTree m_ownTree;
    TrustSums m_decided;  ///< decide(): the trust test's sums
    std::vector<char> m_hiddenVertex;  ///< hiddenChains: source vertices whose closest-point residuals are left out
    const ClosestPointTree* m_tree = &m_ownTree;
    Eigen::MatrixX3d m_targetFaceN, m_sourceN, m_targetN;
    std::vector<int> m_srcSamples, m_dstSamples;
    std::vector<int> m_sampleFace;  ///< per source sample, the target face of its last closest-point query (the next one's hint)
    std::vector<Eigen::Vector3d> m_boneAxis, m_posed, m_posedN;
    Eigen::Vector3d m_centre = Eigen::Vector3d::Zero();
    std::vector<Residual> m_residuals;
    std::vector<bool> m_selected, m_lengthSelected;
    PointGrid m_grid;
    JointSymmetry m_symmetry;
    PoseState m_state;
    PoseState m_selected0;
    double m_setEvidence = 0;  ///< the state at the selection (before the refinement)
};

}  // namespace rt::detail
