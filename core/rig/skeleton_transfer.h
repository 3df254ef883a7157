#pragma once
#include <string>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/markers/marker_set.h"
#include "core/mesh/character.h"

namespace rt {

struct SkeletonTransferParams {
    int kernelNeighbours = 16;      ///< a joint's kernel radius is the distance to its k-th nearest related sample
    double minEffectiveSamples = 6; ///< fewer (weighted) samples: the joint is placed from its parent
    double minInfluence = 0.02;     ///< a sample counts for a joint when its weight on it exceeds this
    bool bothDirections = true;     ///< also sample source vertices at their positions on the target (sourceOnTarget)
    double maxDistance = 0.02;      ///< ... trusted within this distance from the aligned source (× target bbox diagonal)
    double maxNormalAngle = 45.0;   ///< ... and this normal difference (degrees)
    /// Samples where the correspondence stretches the source (loose clothing over a limb) count less:
    /// weight exp(-(d/stretchTolerance)^2), d = RMS log edge-length ratio around the source vertex.
    double stretchTolerance = 0.3;
    /// A joint with trusted fraction c of its kernel moves c^power of the way from the position predicted
    /// by its parent to its own fit.
    double confidencePower = 2.0;
    /// Take each bone's twist from a rigid fit of the geometry it drives (else: inherited from the parent,
    /// frames only swing to follow their children).
    bool twistFromGeometry = false;
    /// Frame turns of about this angle (degrees) and below are shrunk (see shrinkTurn, bone_frames.h).
    double swingDeadZone = 6.0;
    /// How sharp the shrinkage is: a turn of angle a becomes a·r/(1 + r), r = (a/swingDeadZone)^k. Large k
    /// keeps the source's frames below the zone and turns fully above it (k = 2 was the earlier soft form).
    double swingDeadZoneSharpness = 16.0;
    /// Turn each frame so its children's bones point where they went (else the frames keep the source's
    /// orientation, turned only like the whole body; with the articulated pre-fit the source already
    /// stands like the target, and the bones' remaining differences of direction are shape, not pose).
    bool swingFrames = true;
    /// Per joint (empty: none): frames already settled by the articulated pre-fit
    /// (ArticulatedPrefitResult::frameTrusted); they keep the source's orientation and do not swing.
    std::vector<bool> settledFrames;
    /// Move a single child onto its parent's bone axis after the shrunk turn (so it stays exactly along it).
    bool snapChildren = false;
    bool localScale = false;        ///< fit a scale per joint (else rigid local fits at the alignment's scale)
    /// > 0: a joint's position takes the translation of its local fit from the samples' offsets along the
    /// source surface only (the part along the surface normal, cloth standing off the body, does not move a
    /// joint); the translation along directions no sample's tangent plane spans stays the full fit's,
    /// with this weight (× the samples' total) against it. 0: the full fit's translation.
    double tangentialTranslation = 0.01;
    /// Where a joint's geometry is untrusted (a knee under a robe), the user's marker pairs near it say how
    /// far along its bone it went: the joint slides along the bone from its parent by (1 − c^confidencePower)
    /// × markerPull of the markers' mean residual (less its part along the target normal, the clothing's
    /// depth), c as above (0 for a joint placed from its parent: the full pull); the root is not moved.
    double markerPull = 1.0;
    /// Gaussian radius (× target bbox diagonal) of a marker's pull on a joint; markers beyond twice this, or
    /// driven by neither the joint nor its children (weight ≤ minInfluence), do not count.
    double markerRadius = 0.05;
    double markerMaxSlide = 0.5;    ///< the slide is at most this × the bone's length
    /// A joint less trusted than both its parent and its single child with geometry (trusted fractions c as
    /// above, 0 for a joint placed from its parent) moves (1 − c^this) of the way to the source's offset
    /// across the line between them (turned and scaled like the whole body by the alignment), keeping
    /// its place along it; joints without geometry below it move along. 0: off. (Sweep in docs/quality.md,
    /// session 4.)
    double chainConfidencePower = 4.0;
};

struct SkeletonTransferResult {
    Skeleton skeleton;                    ///< same joints, names, order and hierarchy as the source
    std::vector<double> localScale;       ///< per joint: scale of the local source→target similarity
    std::vector<bool> placedFromGeometry; ///< per joint: true if fitted on its own samples, false if from its parent
    std::vector<double> markerSlide;      ///< per joint: how far the markers slid it along its bone (target units, ± away from / towards the parent)
    double legLengthRatio = 1.0;          ///< target / source length of the chain root → lowest joint
    std::vector<std::string> warnings;
};

/// Re-targets the source skeleton onto the target through a correspondence (method step 3).
/// Each joint is expressed in the source geometry around it: the correspondence pairs near the joint (target
/// vertices with their source points, and source vertices with their positions on the target), weighted by
/// the source skin weights of the joint and its children, a Gaussian kernel, `reliability` and a stretch
/// trust, define a least-squares rigid motion (at the alignment's scale); the joint moves by it, which keeps
/// it inside the limb. Where few samples around a joint are trusted, the joint leans on the position its
/// parent predicts, follows the user's markers along its bone (markerPull) and keeps the source's offset
/// from its parent–child line (chainConfidencePower); joints without samples move with their parent. Bone frames start from the parent's
/// turn and swing so a single child stays exactly along the bone axis (small turns shrunk as noise).
/// globalBind / localBind / inverseBind are consistent (the bind pose reproduces the target rest shape).
/// The steps are callable on their own: joint_kernel_fit.h (samples, position and frame fits), marker_pull.h,
/// chain_prior.h, bone_frames.h.
/// \param source, sourceWeights  the source's welded surface and its per-vertex weights
/// \param target  the target's welded surface; \param corr  targetToSource (#target.V) and alignment
/// \param reliability  #target.V values in [0,1] (how far each match can be trusted); empty = all 1
/// \param markers  the marker pairs (welded-surface indices), or null: see `SkeletonTransferParams::markerPull`
/// \param mirror  when given, the placed joints are made symmetric where it says (symmetriseJoints,
/// skeleton_mirror.h, with `mirrorDeadZone`) after the marker pull and the chain prior, before the frames
/// are turned: a wrong marker pair on one side moves its joint half as far (SkeletonTransferResult::
/// markerSlide still says how far the markers themselves slid it)
SkeletonTransferResult transferSkeleton(const Skeleton& sourceSkeleton, const TriMesh& source,
                                        const std::vector<std::vector<Influence>>& sourceWeights,
                                        const TriMesh& target, const CorrespondenceResult& corr,
                                        const std::vector<double>& reliability = {},
                                        const SkeletonTransferParams& params = {},
                                        const MarkerSet* markers = nullptr, const struct SkeletonMirror* mirror = nullptr,
                                        double mirrorDeadZone = 0.0025);

/// Target / source length of the chain from the root to the lowest source joint with `drives[j]` (it
/// dominates some geometry): the root translation scale of transferAnimations. 1 if there is none.
double chainLengthRatio(const Skeleton& source, const Skeleton& target, const std::vector<bool>& drives);

/// Weighted least-squares similarity (Umeyama) taking points `from` onto `to`; returns false when the
/// weighted points are degenerate (fewer than 3 effective, or collinear).
bool fitSimilarity(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                   const std::vector<double>& weight, double& scale, Eigen::Matrix3d& rotation,
                   Eigen::Vector3d& translation, double fixedScale = 0);
/// (`fixedScale` > 0: the scale is not fitted but set to it.)

}  // namespace rt
