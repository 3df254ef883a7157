#pragma once
// A mirror plane of a surface: reflection, how many vertices it mirrors, and its refinement on the surface
// (the skin's and the skeleton's mirror rules start from a skeleton's plane and refine it here).
#include "core/mesh/tri_mesh.h"

namespace rt {

class ClosestPointTree;

/// `x` reflected in the plane through `point` with unit normal `normal`.
inline Eigen::Vector3d reflectInPlane(const Eigen::Vector3d& normal, const Eigen::Vector3d& point, const Eigen::Vector3d& x) {
    return x - 2 * (x - point).dot(normal) * normal;
}

/// How many of `mesh`'s vertices (every `stride`-th) have their reflection within `tolerance` × the
/// mesh's bounding-box diagonal of the surface (`tree`: built over `mesh`).
int countMirrored(const TriMesh& mesh, const ClosestPointTree& tree, const Eigen::Vector3d& normal, const Eigen::Vector3d& point,
                  double tolerance, int stride);

/// A mirror plane (unit `normal`, `point` on it) refined on `mesh` by up to 16 rounds of symmetric ICP over
/// up to 2 000 of its vertices: each pairs with the corner nearest its reflection of the face closest to
/// that reflection, when the face lies within `gate` (× diagonal; halved each round, down to 2 × `tolerance`),
/// and the plane becomes the pairs' bisector (normal: the principal direction of vertex − partner, point:
/// the mean midpoint); the rounds stop once the plane has settled. Kept only when it mirrors more of those
/// vertices within `tolerance` × diagonal than the plane it started from, and its normal stays within 15° of
/// the start's; returns whether it moved.
bool mirrorPlaneOnSurface(const TriMesh& mesh, const ClosestPointTree& tree, double tolerance, double gate,
                          Eigen::Vector3d& normal, Eigen::Vector3d& point);

/// A rig's mirror plane (`rigNormal`, `rigPoint`, in the rig's space) taken into `mesh`'s space by the
/// similarity `A` (normals by its inverse transpose), refined on `mesh` (mirrorPlaneOnSurface, gate 4 ×
/// `tolerance`) into `normal`, `point`; returns whether at least `minFraction` of `mesh`'s vertices (up to
/// 2 000, every k-th) then have their reflection within `tolerance` × its diagonal of the surface.
bool mirrorPlaneUnder(const Eigen::Matrix4d& A, const Eigen::Vector3d& rigNormal, const Eigen::Vector3d& rigPoint, const TriMesh& mesh,
                      const ClosestPointTree& tree, double tolerance, double minFraction, Eigen::Vector3d& normal,
                      Eigen::Vector3d& point);

}  // namespace rt
