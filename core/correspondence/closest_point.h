#pragma once
#include <memory>
#include <vector>

#include "core/mesh/tri_mesh.h"

namespace rt {

/// Closest-point queries on a triangle mesh through an AABB tree (CGAL, hidden behind a pimpl).
/// Degenerate faces (zero area) are left out of the tree; everything else is queried exactly.
class ClosestPointTree {
public:
    struct Hit {
        SurfacePoint point;          ///< face index into the mesh given to build(), barycentrics
        Eigen::Vector3d position = Eigen::Vector3d::Zero();
        double squaredDistance = 0;  ///< infinity when the tree is empty
    };

    ClosestPointTree();
    ~ClosestPointTree();
    ClosestPointTree(ClosestPointTree&&) noexcept;
    ClosestPointTree& operator=(ClosestPointTree&&) noexcept;

    /// (Re)builds the tree over `mesh` (copied; later changes to `mesh` are not seen).
    void build(const TriMesh& mesh);
    /// Closest point of the surface to `p`. \pre build() was called.
    Hit closest(const Eigen::Vector3d& p) const;
    /// Same, with a face expected to be near the answer (e.g. last round's); speeds up the search.
    Hit closest(const Eigen::Vector3d& p, int hintFace) const;
    /// closest() of every row of `points`, in parallel (OpenMP; the same answers whatever the thread count).
    std::vector<Hit> closestAll(const Eigen::MatrixX3d& points) const;
    /// Closest point within `maxDistance` of `p` (squaredDistance = infinity when there is none);
    /// much faster than closest() for points far from the surface.
    Hit closestWithin(const Eigen::Vector3d& p, double maxDistance, int hintFace = -1) const;
    /// Faces (indices into the mesh given to build()) whose bounding box meets the cube of half-size `radius`
    /// around `p`: a superset of the faces within `radius` of `p` (degenerate faces left out).
    std::vector<int> facesNear(const Eigen::Vector3d& p, double radius) const;
    bool isEmpty() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Barycentric coordinates of the point of triangle (a, b, c) closest to `p` (clamped to the triangle).
Eigen::Vector3d closestBarycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                   const Eigen::Vector3d& p);

}  // namespace rt
