#pragma once
// The chain prior of transferSkeleton (skeleton_transfer.h).
#include <vector>

#include "core/rig/skeleton_transfer.h"

namespace rt {

/// A joint less trusted than both its parent and its single child with geometry (`hasGeometry`; trusted
/// fractions `conf`, 0 for a joint placed from its parent: a knee under a robe, between a hip and a foot that
/// show) moves (1 − conf^power) of the way to the source's offset across the line between them, turned like
/// the whole body (`alignRot`, `alignScale`) onto the line: the fit of its few trusted samples drifts sideways
/// with the clothing; its place along the line is kept (markers, fit). Joints below it that were not
/// `placedFromGeometry` (props, helpers) move along. Nothing when power <= 0.
/// \param p  per joint: source positions; \param q  per joint: target positions (in/out)
void applyChainPrior(const Skeleton& sourceSkeleton, const std::vector<std::vector<int>>& children,
                     const std::vector<bool>& hasGeometry, const std::vector<double>& conf,
                     const std::vector<bool>& placedFromGeometry, const std::vector<Eigen::Vector3d>& p,
                     const Eigen::Matrix3d& alignRot, double alignScale, double power, std::vector<Eigen::Vector3d>& q);

}  // namespace rt
