#include "core/rig/closest_point.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/error.h"

namespace rt {

namespace {
/// An AABB tree over `mesh`; a mesh without a proper triangle is an input error.
ClosestPointTree treeOver(const TriMesh& mesh) {
    ClosestPointTree tree;
    tree.build(mesh);
    if (tree.isEmpty()) throw InputError("<input>", "mesh has no non-degenerate triangle");
    return tree;
}
}  // namespace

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
        const ClosestPointTree onSource = treeOver(moved);
        std::vector<Eigen::Vector3d> from, to;
        for (int t = 0; t < target.vertexCount(); ++t) {
            const ClosestPointTree::Hit hit = onSource.closest(target.V.row(t).transpose());
            const SurfacePoint& sp = hit.point;
            if (std::sqrt(hit.squaredDistance) > keepDistance * diag) continue;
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
        const ClosestPointTree onSource = treeOver(aligned);
        r.targetToSource.resize(target.vertexCount());
        r.targetResidual.resize(target.vertexCount());
        for (int v = 0; v < target.vertexCount(); ++v) {
            const ClosestPointTree::Hit hit = onSource.closest(target.V.row(v).transpose());
            r.targetToSource[v] = hit.point;
            r.targetResidual[v] = std::sqrt(hit.squaredDistance) / diag;
        }
    }
    const ClosestPointTree onTarget = treeOver(target);
    r.sourceOnTarget.resize(source.vertexCount());
    for (int v = 0; v < source.vertexCount(); ++v) {
        r.sourceOnTarget[v] = evaluate(target, onTarget.closest(aligned.V.row(v).transpose()).point);
    }
    return r;
}

}  // namespace rt
