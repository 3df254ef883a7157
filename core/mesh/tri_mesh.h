#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <utility>
#include <vector>

namespace rt {

/// An indexed triangle mesh for geometry processing: V is #V×3 positions, F is #F×3 vertex indices.
struct TriMesh {
    Eigen::MatrixX3d V;
    Eigen::MatrixX3i F;

    int vertexCount() const { return static_cast<int>(V.rows()); }
    int faceCount() const { return static_cast<int>(F.rows()); }
};

/// A point on a triangle mesh: face index and barycentric coordinates (sum 1).
struct SurfacePoint {
    int face = -1;
    Eigen::Vector3d bary = Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
    bool isValid() const { return face >= 0; }
};

Eigen::AlignedBox3d boundingBox(const Eigen::MatrixX3d& V);
/// Length of the bounding-box diagonal (0 for an empty set).
double boundingBoxDiagonal(const Eigen::MatrixX3d& V);
/// The row of `V` nearest `p` (the first of equals; -1 for an empty set or a non-finite `p`).
int nearestVertex(const Eigen::MatrixX3d& V, const Eigen::Vector3d& p);
/// Area-weighted vertex normals, #V×3, unit length (zero for isolated vertices).
Eigen::MatrixX3d vertexNormals(const TriMesh& mesh);
/// Face areas, #F.
Eigen::VectorXd faceAreas(const TriMesh& mesh);
/// Position of a surface point.
Eigen::Vector3d evaluate(const TriMesh& mesh, const SurfacePoint& p);
/// Per-vertex vectors (#V×3, e.g. vertexNormals) interpolated at a surface point by its barycentrics (not
/// renormalised).
Eigen::Vector3d interpolateAt(const TriMesh& mesh, const Eigen::MatrixX3d& perVertex, const SurfacePoint& p);
/// Vertex → neighbouring vertices (sorted, unique).
std::vector<std::vector<int>> vertexAdjacency(const TriMesh& mesh);
/// Connected component id per vertex (over faces); returns the number of components.
int connectedComponents(const TriMesh& mesh, std::vector<int>& componentOfVertex);
/// Loop-free 1:4 midpoint subdivision (each triangle into four); used for large test meshes. The original
/// vertices keep their indices; new vertex n + i is the midpoint of edge `(*parents)[i]` (if asked for).
TriMesh subdivideMidpoint(const TriMesh& mesh, std::vector<std::pair<int, int>>* parents = nullptr);
/// Where the ray from `origin` along `direction` passes through the solid: with outward-facing triangles,
/// the middle of the first stretch where the ray is nested deepest (a limb's entry and exit; inside a robe
/// around the leg, the leg); otherwise (open or inconsistently wound meshes) the middle between the first hit
/// and the next one. Only one hit (a single sheet, a ray from inside): that hit. None: nullopt. Hits at the
/// same depth (a shared edge) count once. Used to put a joint inside the limb under a click.
std::optional<Eigen::Vector3d> insideMidpoint(const TriMesh& mesh, const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction);

}  // namespace rt
