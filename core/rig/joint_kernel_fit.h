#pragma once
// The local fits of transferSkeleton (skeleton_transfer.h): the correspondence samples the joints are fitted
// on, and per joint a rigid fit of the samples around it (its position) and of the samples it drives (its
// frame's rotation).
#include <vector>

#include "core/rig/skeleton_transfer.h"

namespace rt {

/// Correspondence pairs with the source skin weights there: sample i takes source point `s[i]` to target
/// point `x[i]`, trusted `r[i]` (reliability × stretch trust), with weight W(i, j) on joint j.
struct JointSamples {
    std::vector<Eigen::Vector3d> s, x;
    std::vector<Eigen::Vector3d> n;  ///< the source's unit normal at s[i] (empty: the fits take the full translation)
    std::vector<double> r;
    Eigen::MatrixXd W;  ///< #samples × J, dense
    int count() const { return static_cast<int>(s.size()); }
};

/// Per source vertex: exp(-(d/tolerance)^2), d = RMS log edge-length ratio of the source moved onto the target
/// (corr.sourceOnTarget) against the source at the alignment's scale. All 1 without sourceOnTarget or when
/// `tolerance` <= 0. #source.V values.
std::vector<double> computeStretchTrust(const TriMesh& source, const CorrespondenceResult& corr, double tolerance);

/// The samples: every target vertex with reliability > 0 and a valid match (its source point, the weights
/// interpolated there, trust reliability × interpolated stretch trust), then (params.bothDirections, with
/// sourceOnTarget) every source vertex at its position on the target within params.maxDistance and
/// params.maxNormalAngle of the aligned source (trust: its stretch trust).
JointSamples gatherJointSamples(const TriMesh& source, const std::vector<std::vector<Influence>>& sourceWeights,
                                const TriMesh& target, const CorrespondenceResult& corr,
                                const std::vector<double>& reliability, const SkeletonTransferParams& params,
                                int jointCount);

/// A joint's position fit (see fitJointPosition).
struct JointPositionFit {
    bool placed = false;      ///< fitted (else: too few related samples, or degenerate)
    double confidence = 0.0;  ///< trusted fraction of the kernel's weight (0 when the kernel is too small)
    double scale = 1.0;       ///< the similarity's scale (valid when placed)
    Eigen::Matrix3d rotation; ///< the similarity's rotation (valid when placed)
    Eigen::Vector3d position; ///< where it takes the joint (valid when placed)
};

/// The translation of the similarity (scale, rotation) taking `from` onto `to` measured along the source
/// surface only (offsets along each sample's turned `normal` left out), held towards `full` with `fullWeight`
/// × the total weight (SkeletonTransferParams::tangentialTranslation).
Eigen::Vector3d tangentialTranslation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                                      const std::vector<Eigen::Vector3d>& normal, const std::vector<double>& weight,
                                      double scale, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& full,
                                      double fullWeight);

/// Joint j's position: a similarity (at `fixedScale` when > 0) fitted on the samples related to it (weight on
/// j and its `children` above params.minInfluence), Gaussian in the distance to the joint `p` (sigma: the
/// distance to the params.kernelNeighbours-th related sample, cut at 3 sigma); at least
/// params.minEffectiveSamples effective samples.
JointPositionFit fitJointPosition(const JointSamples& samples, int j, const std::vector<int>& children,
                                  const Eigen::Vector3d& p, const SkeletonTransferParams& params, double fixedScale);

/// Joint j's frame: the rotation of a similarity fitted on the samples it drives (weight on j above
/// params.minInfluence, weighted by it and their trust). False when they are too few or degenerate.
bool fitJointFrame(const JointSamples& samples, int j, const SkeletonTransferParams& params, double fixedScale,
                   Eigen::Matrix3d& rotation);

}  // namespace rt
