#pragma once

#include "core/correspondence/correspondence.h"
#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt {

/// The closest-point baseline correspondence: the source is aligned to the target by markerSimilarity,
/// then every target vertex takes the closest point of the aligned source and every source vertex the
/// closest point of the target. targetResidual is the closest-point distance / target bbox diagonal.
CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers);

/// Same with an explicit source→target similarity `alignment`.
CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target,
                                                const Eigen::Matrix4d& alignment);

/// Iterative closest point refinement of a source→target similarity: each round pairs every target vertex
/// with its closest point on the moved source, keeps pairs closer than `keepDistance` × target diagonal with
/// agreeing normals (< 45°), and refits the similarity (Umeyama) to them. Returns the refined alignment.
Eigen::Matrix4d refineAlignment(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment,
                                int rounds = 5, double keepDistance = 0.02);

}  // namespace rt
