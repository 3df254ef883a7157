#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace rt {

/// The edges of the faces `F` (#F×3), each once as (smaller, larger) vertex index, sorted; collapsed edges
/// (both ends the same vertex) left out.
std::vector<std::pair<int, int>> uniqueEdges(const Eigen::MatrixX3i& F);

/// Implicit fairing of the surface (V #V×3, F #F×3) with the vertices `markerVertex` pulled to `goal` (one per
/// marker): solves ((D+I) + t·(D − A) + w·Σ e_m e_mᵀ) X = (D+I) V + w·goal, t = (length / mean edge length)²,
/// with the uniform graph Laplacian (D degrees, A adjacency; robust to degenerate triangles, where cotangent
/// weights break). `length` in the units of V; V itself when it is not positive or every edge has zero length.
/// Method step 2 of computeCorrespondence. \throws SolverError when the solve fails.
Eigen::MatrixX3d fairMesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& markerVertex,
                          const std::vector<Eigen::Vector3d>& goal, double length);

}  // namespace rt
