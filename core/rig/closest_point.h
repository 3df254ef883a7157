#pragma once
#include <memory>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt {

/// Closest-point queries on a triangle mesh (an AABB tree over its faces).
class ClosestPointLocator {
public:
    explicit ClosestPointLocator(const TriMesh& mesh);
    ~ClosestPointLocator();
    ClosestPointLocator(const ClosestPointLocator&) = delete;
    ClosestPointLocator& operator=(const ClosestPointLocator&) = delete;

    /// The point of the mesh nearest to `p` (face + barycentrics); `distance` receives |p - closest|.
    SurfacePoint closest(const Eigen::Vector3d& p, double* distance = nullptr) const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Least-squares similarity (scale, rotation, translation; Umeyama) taking the marker positions on the
/// source onto those on the target. \throws InputError with fewer than 3 pairs.
Eigen::Matrix4d markerSimilarity(const TriMesh& source, const TriMesh& target, const MarkerSet& markers);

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

/// Barycentric coordinates of `p` (assumed in or near the triangle's plane) in triangle (a, b, c), clamped
/// to the triangle.
Eigen::Vector3d triangleBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c);

}  // namespace rt
