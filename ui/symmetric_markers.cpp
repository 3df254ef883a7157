#include "ui/symmetric_markers.h"

#include <Eigen/Eigenvalues>
#include <limits>
#include <string>
#include <vector>

#include "core/correspondence/closest_point.h"

namespace rt::ui {

namespace {

std::string otherSide(const std::string& name) {
    static const std::pair<const char*, const char*> sides[] = {{"_L", "_R"}, {".L", ".R"}, {"_l", "_r"},
                                                                {"Left", "Right"}, {"left", "right"}};
    for (const auto& [a, b] : sides) {
        for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
            const std::string f(from);
            if (name.size() > f.size() && name.compare(name.size() - f.size(), f.size(), f) == 0)
                return name.substr(0, name.size() - f.size()) + to;
        }
    }
    return name.empty() ? name : name + " (mirrored)";
}

}  // namespace

MirrorPlane findMirrorPlane(const TriMesh& mesh) {
    MirrorPlane best;
    if (mesh.vertexCount() == 0) return best;
    const Eigen::Vector3d centroid = mesh.V.colwise().mean().transpose();
    const Eigen::MatrixX3d centred = mesh.V.rowwise() - centroid.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(centred.transpose() * centred);
    std::vector<Eigen::Vector3d> normals = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    for (int k = 0; k < 3; ++k) normals.push_back(pca.eigenvectors().col(k).normalized());
    ClosestPointTree tree;
    tree.build(mesh);
    const double diag = std::max(1e-12, boundingBoxDiagonal(mesh.V));
    const int step = std::max(1, mesh.vertexCount() / 400);  // a sample is enough to tell the planes apart
    best.error = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& n : normals) {
        MirrorPlane p;
        p.normal = n;
        p.offset = n.dot(centroid);
        double sum = 0;
        int count = 0;
        for (int v = 0; v < mesh.vertexCount(); v += step, ++count)
            sum += std::sqrt(tree.closest(p.reflect(mesh.V.row(v).transpose())).squaredDistance);
        p.error = sum / std::max(1, count) / diag;
        if (p.error < best.error) best = p;
    }
    return best;
}

std::optional<MarkerPair> mirroredPair(const MarkerPair& pair, const TriMesh& source, const MirrorPlane& sourcePlane,
                                       const TriMesh& target, const MirrorPlane& targetPlane) {
    if (pair.source < 0 || pair.source >= source.vertexCount() || pair.target < 0 || pair.target >= target.vertexCount())
        return std::nullopt;
    const Eigen::Vector3d s = source.V.row(pair.source).transpose(), t = target.V.row(pair.target).transpose();
    if (sourcePlane.distance(s) < 0.02 * boundingBoxDiagonal(source.V) || targetPlane.distance(t) < 0.02 * boundingBoxDiagonal(target.V))
        return std::nullopt;
    MarkerPair m;
    m.source = nearestVertex(source.V, sourcePlane.reflect(s));
    m.target = nearestVertex(target.V, targetPlane.reflect(t));
    if (m.source < 0 || m.target < 0 || (m.source == pair.source && m.target == pair.target)) return std::nullopt;
    m.sourcePosition = source.V.row(m.source).transpose();
    m.targetPosition = target.V.row(m.target).transpose();
    m.name = otherSide(pair.name);
    return m;
}

}  // namespace rt::ui
