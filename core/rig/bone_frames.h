#pragma once
// The bone frames of transferSkeleton (skeleton_transfer.h): each joint's frame turn after the joints are
// placed, and the rotation helpers it shares with the chain prior.
#include <vector>

#include "core/rig/skeleton_transfer.h"

namespace rt {

/// Rotation taking unit vector a onto unit vector b along the shortest arc.
Eigen::Matrix3d shortestArcRotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// The rotation R maximising trace(R^T H) (a proper rotation, by SVD).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& H);

/// `turn` with its angle a shrunk to a·r/(1 + r), r = (a/zone)^sharpness (zone in degrees; 0: unchanged).
/// Turns of a few degrees are mostly joint-placement noise, and a turned frame turns the whole limb under
/// every clip; large turns stay.
Eigen::Matrix3d shrinkTurn(const Eigen::Matrix3d& turn, double zone, double sharpness);

/// Of the 24 turns that map the coordinate axes onto the axes (signed permutations, determinant 1), the one
/// nearest `turn` (largest trace of its product with turn^T). Files are written in axis conventions
/// (Y- or Z-up, facing ±X or ±Z): a whole character turned between two files is one of these plus noise.
Eigen::Matrix3d nearestAxisTurn(const Eigen::Matrix3d& turn);

/// `turn` shrunk as shrinkTurn about its nearest axis turn: the small turn that remains is noise whether
/// the target was written in the source's axes or in others (identity: exactly shrinkTurn).
Eigen::Matrix3d shrinkTurnToAxes(const Eigen::Matrix3d& turn, double zone, double sharpness);

/// The same with the remainder from the axis turn split into a swing of `up` and a twist about it, each
/// shrunk by itself: a turn about `up` by any angle keeps that angle and loses a small tilt.
Eigen::Matrix3d shrinkTurnToAxes(const Eigen::Matrix3d& turn, double zone, double sharpness, const Eigen::Vector3d& up);

/// Turns each frame so its children stay along their bone axes, joints in order (parents first). Without
/// params.twistFromGeometry a frame starts from its parent's turn (the root's from `alignRot`, shrunk about its nearest axis turn) and
/// only swings (a fitted twist about the bone is noisy, and any error there turns the whole limb once clips
/// play); with it, from its own `dR[j]`. One child: the shortest arc onto its new direction; several: the
/// nearest rotation of their length-weighted directions (and a little of the starting frame). The turn is
/// shrunk (shrinkTurn, params.swingDeadZone); no swing without params.swingFrames or for
/// params.settledFrames. params.snapChildren moves a single child onto the turned axis.
/// \param p, q  per joint: source and target positions; \param dR  per joint: frame turns (in/out)
void swingBoneFrames(const Skeleton& sourceSkeleton, const std::vector<std::vector<int>>& children,
                     const std::vector<Eigen::Vector3d>& p, const Eigen::Matrix3d& alignRot,
                     const SkeletonTransferParams& params, std::vector<Eigen::Vector3d>& q,
                     std::vector<Eigen::Matrix3d>& dR);

}  // namespace rt
