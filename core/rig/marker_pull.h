#pragma once
// The marker pull of transferSkeleton (skeleton_transfer.h): where a joint's geometry is untrusted (a knee
// under a robe), the surface cannot say where along its bone the joint lies; the user's markers near it can.
#include <vector>

#include "core/rig/skeleton_transfer.h"

namespace rt {

/// The user's marker pairs as the pull sees them: source point `s`, target point `x` and unit target normal
/// `n`, and the source vertex (for its weights).
struct MarkerAnchor {
    Eigen::Vector3d s, x, n;
    int vertex;
};

struct MarkerPull {
    std::vector<MarkerAnchor> anchors;  ///< empty: no pull (no markers, or params.markerPull <= 0)
    double sigma = 0.0;                 ///< Gaussian radius: params.markerRadius × target bbox diagonal
};

/// The anchors of the pairs of `markers` (null: none) with both vertices inside the welded surfaces.
MarkerPull collectMarkerPull(const TriMesh& source, const TriMesh& target, const MarkerSet* markers,
                             const SkeletonTransferParams& params);

/// Slides joint j (source position `p`, target position `q`, its parent's target position `parentQ`) along
/// its bone by `pull` × the weighted mean residual of the anchors j or one of its children drives (weight >
/// params.minInfluence) within 2 sigma of it (Gaussian weight × that weight). An anchor's residual is its
/// target point less where the joint's motion (`scale`, `turn`, q) takes its source point, without its part
/// along the target normal (the clothing's depth); the slide is clamped to params.markerMaxSlide × the bone's
/// length (one wrong pair must not fold the bone back over its parent). `alignScale` scales source distances.
/// Returns the slide (target units, 0 when nothing pulls; then q is unchanged).
double slideAlongBone(const MarkerPull& markers, const Skeleton& sourceSkeleton,
                      const std::vector<std::vector<Influence>>& sourceWeights, int j, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& parentQ, double scale, const Eigen::Matrix3d& turn, double alignScale,
                      double pull, const SkeletonTransferParams& params, Eigen::Vector3d& q);

}  // namespace rt
