#pragma once
// Symmetric marker placement (issue 15): a character's mirror plane found from its surface, and the mirror
// image of a marker pair on both characters.
#include <Eigen/Core>
#include <optional>

#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt::ui {

/// A mirror plane: points x with normal·x = offset.
struct MirrorPlane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
    double offset = 0;
    double error = 0;  ///< mean distance of the mirrored surface from itself, share of the bounding-box diagonal
    Eigen::Vector3d reflect(const Eigen::Vector3d& x) const { return x - 2 * (normal.dot(x) - offset) * normal; }
    double distance(const Eigen::Vector3d& x) const { return std::abs(normal.dot(x) - offset); }
};

/// The plane that maps `mesh` best onto itself: through the centroid, across the principal axes and the
/// coordinate axes, the one whose mirrored vertices lie closest to the surface (a sample of them).
MirrorPlane findMirrorPlane(const TriMesh& mesh);

/// The pair mirrored on both characters: each end's reflection snapped to the nearest vertex. Nothing when
/// the pair lies on a plane (within 2 % of the diagonal: it is its own mirror image). Names ending in a side
/// (`_L`/`_R`, `.L`/`.R`, `Left`/`Right`) get the other side's.
std::optional<MarkerPair> mirroredPair(const MarkerPair& pair, const TriMesh& source, const MirrorPlane& sourcePlane,
                                       const TriMesh& target, const MirrorPlane& targetPlane);

}  // namespace rt::ui
