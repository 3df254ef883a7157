#include "core/rig/closest_point.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "core/error.h"

namespace rt {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point toPoint(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }
}  // namespace

struct ClosestPointLocator::Impl {
    const TriMesh* mesh = nullptr;
    std::vector<Triangle> triangles;
    std::vector<int> faceOf;  // triangle index → face (degenerate faces are left out of the tree)
    Tree tree;
};

ClosestPointLocator::ClosestPointLocator(const TriMesh& mesh) : m_impl(std::make_unique<Impl>()) {
    m_impl->mesh = &mesh;
    m_impl->triangles.reserve(mesh.faceCount());
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        if ((b - a).cross(c - a).squaredNorm() <= 0) continue;  // CGAL's projection needs a proper plane
        m_impl->triangles.emplace_back(toPoint(a), toPoint(b), toPoint(c));
        m_impl->faceOf.push_back(f);
    }
    if (m_impl->triangles.empty()) throw InputError("<input>", "mesh has no non-degenerate triangle");
    m_impl->tree.insert(m_impl->triangles.cbegin(), m_impl->triangles.cend());
    m_impl->tree.accelerate_distance_queries();
}

ClosestPointLocator::~ClosestPointLocator() = default;

SurfacePoint ClosestPointLocator::closest(const Eigen::Vector3d& p, double* distance) const {
    const auto hit = m_impl->tree.closest_point_and_primitive(toPoint(p));
    const int tri = static_cast<int>(hit.second - m_impl->triangles.cbegin());
    SurfacePoint sp;
    sp.face = m_impl->faceOf[tri];
    const TriMesh& m = *m_impl->mesh;
    const Eigen::Vector3d q(hit.first.x(), hit.first.y(), hit.first.z());
    sp.bary = triangleBarycentric(q, m.V.row(m.F(sp.face, 0)), m.V.row(m.F(sp.face, 1)), m.V.row(m.F(sp.face, 2)));
    if (distance) *distance = (q - p).norm();
    return sp;
}

Eigen::Vector3d triangleBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
    const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
    const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
    const double den = d00 * d11 - d01 * d01;
    if (den <= 0) return Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
    double v = (d11 * d20 - d01 * d21) / den;
    double w = (d00 * d21 - d01 * d20) / den;
    Eigen::Vector3d out(1 - v - w, v, w);
    out = out.cwiseMax(0.0);
    const double s = out.sum();
    return s > 0 ? Eigen::Vector3d(out / s) : Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
}

Eigen::Matrix4d markerSimilarity(const TriMesh& source, const TriMesh& target, const MarkerSet& markers) {
    if (markers.size() < 3) throw InputError("<markers>", "at least 3 marker pairs are needed for the alignment");
    Eigen::Matrix3Xd src(3, markers.size()), dst(3, markers.size());
    for (int i = 0; i < markers.size(); ++i) {
        const MarkerPair& p = markers.pairs[i];
        src.col(i) = p.source >= 0 && p.source < source.vertexCount() ? Eigen::Vector3d(source.V.row(p.source))
                                                                        : p.sourcePosition;
        dst.col(i) = p.target >= 0 && p.target < target.vertexCount() ? Eigen::Vector3d(target.V.row(p.target))
                                                                        : p.targetPosition;
    }
    Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
    if (!T.allFinite()) throw InputError("<markers>", "marker pairs are degenerate (no similarity fits them)");
    return T;
}

Eigen::Matrix4d refineAlignment(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment,
                                int rounds, double keepDistance) {
    Eigen::Matrix4d T = alignment;
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    const Eigen::MatrixX3d Nt = vertexNormals(target), Ns = vertexNormals(source);
    for (int round = 0; round < rounds; ++round) {
        TriMesh moved = source;
        const Eigen::Matrix3d A = T.block<3, 3>(0, 0);
        for (int v = 0; v < source.vertexCount(); ++v)
            moved.V.row(v) = (A * source.V.row(v).transpose() + T.block<3, 1>(0, 3)).transpose();
        const ClosestPointLocator onSource(moved);
        std::vector<Eigen::Vector3d> from, to;
        for (int t = 0; t < target.vertexCount(); ++t) {
            double d = 0;
            const SurfacePoint sp = onSource.closest(target.V.row(t).transpose(), &d);
            if (d > keepDistance * diag) continue;
            Eigen::Vector3d n = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k) n += sp.bary[k] * Ns.row(source.F(sp.face, k)).transpose();
            if (n.norm() <= 0 || (A * n).normalized().dot(Nt.row(t).transpose()) < std::cos(M_PI / 4)) continue;
            from.push_back(evaluate(source, sp));
            to.push_back(target.V.row(t).transpose());
        }
        if (from.size() < 10) break;
        Eigen::Matrix3Xd F(3, from.size()), G(3, to.size());
        for (size_t i = 0; i < from.size(); ++i) F.col(i) = from[i], G.col(i) = to[i];
        const Eigen::Matrix4d next = Eigen::umeyama(F, G, true);
        if (!next.allFinite()) break;
        T = next;
    }
    return T;
}

CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers) {
    return closestPointCorrespondence(source, target, markerSimilarity(source, target, markers));
}

CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target,
                                                const Eigen::Matrix4d& alignment) {
    CorrespondenceResult r;
    r.alignment = alignment;
    TriMesh aligned = source;
    const Eigen::Matrix3d A = alignment.block<3, 3>(0, 0);
    const Eigen::Vector3d t = alignment.block<3, 1>(0, 3);
    for (int v = 0; v < aligned.vertexCount(); ++v) aligned.V.row(v) = (A * source.V.row(v).transpose() + t).transpose();
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    {
        const ClosestPointLocator onSource(aligned);
        r.targetToSource.resize(target.vertexCount());
        r.targetResidual.resize(target.vertexCount());
        for (int v = 0; v < target.vertexCount(); ++v) {
            double d = 0;
            r.targetToSource[v] = onSource.closest(target.V.row(v).transpose(), &d);
            r.targetResidual[v] = d / diag;
        }
    }
    const ClosestPointLocator onTarget(target);
    r.sourceOnTarget.resize(source.vertexCount());
    for (int v = 0; v < source.vertexCount(); ++v) {
        const SurfacePoint sp = onTarget.closest(aligned.V.row(v).transpose());
        r.sourceOnTarget[v] = evaluate(target, sp);
    }
    return r;
}

}  // namespace rt
