#include "core/rig/mirror_plane.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "core/correspondence/closest_point.h"

namespace rt {

int countMirrored(const TriMesh& mesh, const ClosestPointTree& tree, const Eigen::Vector3d& normal, const Eigen::Vector3d& point,
                  double tolerance, int stride) {
    const double diagonal = std::max(boundingBoxDiagonal(mesh.V), 1e-12);
    int count = 0;
    for (int v = 0; v < mesh.vertexCount(); v += std::max(stride, 1))
        count += tree.closestWithin(reflectInPlane(normal, point, mesh.V.row(v).transpose()), tolerance * diagonal).point.isValid();
    return count;
}

bool mirrorPlaneOnSurface(const TriMesh& mesh, const ClosestPointTree& tree, double tolerance, double gate,
                          Eigen::Vector3d& normal, Eigen::Vector3d& point) {
    if (tree.isEmpty() || mesh.vertexCount() == 0) return false;
    const double diagonal = std::max(boundingBoxDiagonal(mesh.V), 1e-12);
    const int stride = std::max(1, (mesh.vertexCount() + 1999) / 2000);
    const auto mirrored = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& p) {
        return countMirrored(mesh, tree, n, p, tolerance, stride);
    };
    Eigen::Vector3d n = normal, p = point;
    for (int round = 0; round < 16; ++round) {
        const double within = std::max(gate * std::pow(0.5, round), 2 * tolerance) * diagonal;
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        Eigen::Vector3d midpoints = Eigen::Vector3d::Zero();
        int pairs = 0;
        for (int v = 0; v < mesh.vertexCount(); v += stride) {
            const Eigen::Vector3d x = mesh.V.row(v).transpose();
            const Eigen::Vector3d y = reflectInPlane(n, p, x);
            const ClosestPointTree::Hit hit = tree.closestWithin(y, within);
            if (!hit.point.isValid()) continue;
            // The partner: the hit face's corner nearest the reflection (a mirrored tessellation's own mirror
            // vertex, which a surface point would slide past).
            Eigen::Vector3d c = hit.position;
            double best = std::numeric_limits<double>::infinity();
            for (int k = 0; k < 3; ++k) {
                const Eigen::Vector3d u = mesh.V.row(mesh.F(hit.point.face, k)).transpose();
                if ((u - y).norm() < best) best = (u - y).norm(), c = u;
            }
            const Eigen::Vector3d d = x - c;
            scatter += d * d.transpose();
            midpoints += 0.5 * (x + c);
            ++pairs;
        }
        if (pairs < 3) break;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
        if (eigen.eigenvalues()[2] <= 1e-24 * diagonal * diagonal) break;  // every pair on the plane: no direction
        Eigen::Vector3d m = eigen.eigenvectors().col(2);
        if (m.dot(n) < 0) m = -m;
        if (m.dot(normal) < std::cos(15.0 * M_PI / 180.0)) return false;  // not a refinement of the start any more
        m.normalize();
        const Eigen::Vector3d q = midpoints / pairs;
        // Settled: the plane moved less than 10⁻⁵ of the diagonal and 10⁻⁵ rad (every later round the same).
        const bool settled = round > 0 && std::abs((q - p).dot(m)) < 1e-5 * diagonal && (m - n).norm() < 1e-5 &&
                             within <= 2 * tolerance * diagonal;
        n = m;
        p = q;
        if (settled) break;
    }
    if (mirrored(n, p) <= mirrored(normal, point)) return false;
    normal = n;
    point = p;
    return true;
}

bool mirrorPlaneUnder(const Eigen::Matrix4d& A, const Eigen::Vector3d& rigNormal, const Eigen::Vector3d& rigPoint, const TriMesh& mesh,
                      const ClosestPointTree& tree, double tolerance, double minFraction, Eigen::Vector3d& normal,
                      Eigen::Vector3d& point) {
    const Eigen::Matrix3d R = A.block<3, 3>(0, 0);
    normal = (R.inverse().transpose() * rigNormal).normalized();
    point = R * rigPoint + A.block<3, 1>(0, 3);
    mirrorPlaneOnSurface(mesh, tree, tolerance, 4 * tolerance, normal, point);
    const int n = mesh.vertexCount();
    const int stride = std::max(1, (n + 1999) / 2000), tested = (n + stride - 1) / stride;
    return countMirrored(mesh, tree, normal, point, tolerance, stride) >= minFraction * tested;
}

}  // namespace rt
