#include "core/rig/skeleton_mirror.h"

#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/mirror_plane.h"

namespace rt {
namespace {

/// The joint with the most weight at a surface point (its corners' weights, interpolated); -1 when none.
int dominantJoint(const TriMesh& mesh, const std::vector<std::vector<Influence>>& weights, const SurfacePoint& sp, int J) {
    if (!sp.isValid() || sp.face >= mesh.faceCount()) return -1;
    // At most 3 × (influences per vertex) joints: a short list, not a vector of every joint.
    std::vector<std::pair<int, double>> w;
    for (int k = 0; k < 3; ++k)
        for (const Influence& inf : weights[mesh.F(sp.face, k)]) {
            if (inf.joint < 0 || inf.joint >= J) continue;
            auto it = std::find_if(w.begin(), w.end(), [&](const auto& e) { return e.first == inf.joint; });
            if (it == w.end()) w.emplace_back(inf.joint, sp.bary[k] * inf.weight);
            else it->second += sp.bary[k] * inf.weight;
        }
    int best = -1;
    double bw = 0;
    for (const auto& [j, x] : w)
        if (x > bw || (x == bw && x > 0 && j < best)) bw = x, best = j;
    return best;
}

/// Per joint, over up to 20 000 of the trusted target vertices off the plane (every k-th) whose match it
/// dominates: how many there are (`count`) and how many have a mirror point on the surface whose nearest
/// vertex's match is dominated by its mirror joint or one next to that (`agree`).
void countAgreement(const Skeleton& rest, const std::vector<int>& mirror, const std::vector<std::vector<Influence>>& weights,
                    const TriMesh& source, const TriMesh& target, const ClosestPointTree& tree, const CorrespondenceResult& corr,
                    const std::vector<double>& reliability, const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double tol,
                    std::vector<int>& count, std::vector<int>& agree) {
    const int J = rest.jointCount(), n = target.vertexCount();
    const auto reflect = [&](const Eigen::Vector3d& x) { return reflectInPlane(normal, point, x); };
    std::vector<int> own(n, -2);  // -2: not looked up yet
    const auto jointOf = [&](int t) {
        if (own[t] == -2)
            own[t] = reliability.empty() || reliability[t] > 0 ? dominantJoint(source, weights, corr.targetToSource[t], J) : -1;
        return own[t];
    };
    const int every = std::max(1, (n + 19999) / 20000);
    for (int t = 0; t < n; t += every) {
        // A vertex on the plane is its own mirror: it says nothing of the two sides.
        const int j = jointOf(t);
        if (j < 0 || std::abs((target.V.row(t).transpose() - point).dot(normal)) <= tol) continue;
        ++count[j];
        const ClosestPointTree::Hit hit = tree.closestWithin(reflect(target.V.row(t).transpose()), tol);
        if (!hit.point.isValid()) continue;
        int k = 0;
        hit.point.bary.maxCoeff(&k);
        const int corner = target.F(hit.point.face, k);
        const int other = jointOf(corner) >= 0 ? own[corner] : dominantJoint(source, weights, corr.targetToSource[corner], J);
        const int m = mirror[j];
        agree[j] += other >= 0 && (other == m || rest.joints[other].parent == m || rest.joints[m].parent == other);
    }
}

}  // namespace

SkeletonMirror findSkeletonMirror(const Skeleton& rest, const std::vector<std::vector<Influence>>& weights, const TriMesh& source,
                                  const TriMesh& target, const ClosestPointTree& tree, const CorrespondenceResult& corr,
                                  const std::vector<double>& reliability, const SkeletonMirrorParams& params) {
    SkeletonMirror out;
    const int J = rest.jointCount();
    const int n = target.vertexCount();
    if (J == 0 || n == 0 || tree.isEmpty() || static_cast<int>(corr.targetToSource.size()) != n ||
        static_cast<int>(weights.size()) != source.vertexCount() ||
        (!reliability.empty() && static_cast<int>(reliability.size()) != n))
        return out;
    const JointSymmetry joints = findJointSymmetry(rest);
    if (!joints.found) return out;

    // The plane in the target's space: the rest rig's, by the alignment (normals by its inverse transpose),
    // then refined on the surface; it must mirror the target as findWeightSymmetry asks.
    Eigen::Vector3d normal, point;
    if (!mirrorPlaneUnder(corr.alignment, joints.normal, joints.point, target, tree, params.tolerance, 0.9, normal, point)) return out;
    const Eigen::Matrix3d A = corr.alignment.block<3, 3>(0, 0);
    const double diagonal = std::max(boundingBoxDiagonal(target.V), 1e-12), tol = params.tolerance * diagonal;

    std::vector<int> count(J, 0), agree(J, 0);
    countAgreement(rest, joints.mirror, weights, source, target, tree, corr, reliability, point, normal, tol, count, agree);
    out.jointMirror = joints.mirror;
    out.symmetric.assign(J, 0);
    const auto fine = [&](int j) { return agree[j] >= params.minAgreement * count[j]; };
    for (int j = 0; j < J; ++j) {  // parents first: a joint with too few vertices takes its parent's verdict
        const int m = joints.mirror[j];
        if (count[j] >= params.minVertices && count[m] >= params.minVertices) out.symmetric[j] = fine(j) && fine(m);
        else out.symmetric[j] = rest.joints[j].parent >= 0 && out.symmetric[rest.joints[j].parent];
    }
    // A joint that is its own mirror is on the plane, or unpaired (a shield on one arm): only the first kind
    // is kept on the plane (within 1 % of the rig's size of it).
    Eigen::AlignedBox3d box;
    for (const Joint& joint : rest.joints) box.extend(joint.globalBind.block<3, 1>(0, 3));
    const double size = std::max(box.diagonal().norm(), 1e-12);
    for (int j = 0; j < J; ++j) {
        const bool unpaired = joints.mirror[j] == j &&
                              std::abs((rest.joints[j].globalBind.block<3, 1>(0, 3) - joints.point).dot(joints.normal)) > 0.01 * size;
        if (unpaired) out.symmetric[j] = 0;
    }
    for (int j = 0; j < J; ++j) out.symmetric[j] = out.symmetric[j] && out.symmetric[joints.mirror[j]];
    out.normal = normal;
    out.point = point;
    out.diagonal = diagonal;
    // The rig's own asymmetry, about its own plane, carried into the target's space by the alignment.
    out.ownAsymmetry.resize(J);
    for (int j = 0; j < J; ++j) {
        const Eigen::Vector3d pj = rest.joints[j].globalBind.block<3, 1>(0, 3),
                              pm = rest.joints[joints.mirror[j]].globalBind.block<3, 1>(0, 3);
        out.ownAsymmetry[j] = A * (0.5 * (pj - joints.reflect(pm)));
    }
    return out;
}

void symmetriseJoints(const SkeletonMirror& mirror, std::vector<Eigen::Vector3d>& q, double deadZone) {
    if (mirror.isEmpty() || mirror.jointMirror.size() != q.size() || mirror.symmetric.size() != q.size() ||
        mirror.ownAsymmetry.size() != q.size())
        return;
    const auto reflect = [&](const Eigen::Vector3d& x) { return reflectInPlane(mirror.normal, mirror.point, x); };
    const std::vector<Eigen::Vector3d> placed = q;
    const double zone = std::max(deadZone, 0.0) * mirror.diagonal;
    for (size_t j = 0; j < q.size(); ++j) {
        if (!mirror.symmetric[j]) continue;
        const size_t m = static_cast<size_t>(mirror.jointMirror[j]);
        // Halfway to the mirror joint's reflection (plus the rig's own asymmetry), less the dead zone.
        const Eigen::Vector3d c = 0.5 * (reflect(placed[m]) + 2 * mirror.ownAsymmetry[j] - placed[j]);
        const double length = c.norm();
        if (length > zone && length > 0) q[j] = placed[j] + (1 - zone / length) * c;
    }
}

}  // namespace rt
