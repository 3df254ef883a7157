#include "core/correspondence/rigid_fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_matches.h"
#include "core/correspondence/closest_point.h"
#include "core/correspondence/contact_weld.h"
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

// One step of the similarity fit taking the paired points `from` onto `to` (`normal`: the target's normal at
// each pair): linearised point-to-plane (plus `params.pointWeight` × point-to-point) or Umeyama. False when
// the fit is not finite (the refinement stops there).
bool similarityStep(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                    const std::vector<Eigen::Vector3d>& normal, const AlignmentRefinement& params, Eigen::Matrix4d& step) {
    step = Eigen::Matrix4d::Identity();
    if (params.pointToPlane) {
        // Linearised point-to-plane similarity about the centroid c: m' = c + (1 + σ)(m - c) + ω × (m - c) + δ,
        // with a small point-to-point share that keeps the tangential directions determined.
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& m : from) c += m;
        c /= static_cast<double>(from.size());
        Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
        Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
        const double mu = params.pointWeight;
        for (size_t i = 0; i < from.size(); ++i) {
            const Eigen::Vector3d d = from[i] - c, e = from[i] - to[i], n = normal[i];
            Eigen::Matrix<double, 7, 1> a;
            a << d.cross(n), n.dot(d), n;
            H += a * a.transpose();
            g += a * n.dot(e);
            if (mu > 0) {
                // Point-to-point rows: J = [-[d]x, d, I] (3×7).
                Eigen::Matrix<double, 3, 7> J;
                J << 0, d.z(), -d.y(), d.x(), 1, 0, 0,
                    -d.z(), 0, d.x(), d.y(), 0, 1, 0,
                    d.y(), -d.x(), 0, d.z(), 0, 0, 1;
                H += mu * J.transpose() * J;
                g += mu * J.transpose() * e;
            }
        }
        const Eigen::Matrix<double, 7, 1> x = H.ldlt().solve(-g);
        if (!x.allFinite()) return false;
        const Eigen::Vector3d w = x.head<3>();
        const Eigen::Matrix3d R = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                                               : Eigen::Matrix3d::Identity();
        step.block<3, 3>(0, 0) = (1 + x[3]) * R;
        step.block<3, 1>(0, 3) = c + x.tail<3>() - step.block<3, 3>(0, 0) * c;
        return true;
    }
    Eigen::Matrix3Xd F(3, from.size()), G(3, to.size());
    for (size_t i = 0; i < from.size(); ++i) F.col(i) = from[i], G.col(i) = to[i];
    step = Eigen::umeyama(F, G, true);
    return step.allFinite();
}

// The source samples' closest points on the target under the similarity (A, shift), as pairs added to
// from/to/normal: those within `maxDistance` whose normals agree (cosine >= cosMax). `hits` holds last round's
// hits (their faces are hints only) and gets this round's.
void addSourcePairs(const TriMesh& source, const Eigen::MatrixX3d& Ns, const TriMesh& target, const Eigen::MatrixX3d& Nt,
                    const ClosestPointTree& onTarget, const std::vector<int>& sourceSamples, const Eigen::Matrix3d& A,
                    const Eigen::Vector3d& shift, double maxDistance, double cosMax, std::vector<ClosestPointTree::Hit>& hits,
                    std::vector<Eigen::Vector3d>& from, std::vector<Eigen::Vector3d>& to, std::vector<Eigen::Vector3d>& normal) {
    const auto move = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return A * p + shift; };
    const int ns = static_cast<int>(sourceSamples.size());
#pragma omp parallel for schedule(static)
    for (int i = 0; i < ns; ++i)
        hits[i] = onTarget.closestWithin(move(source.V.row(sourceSamples[i]).transpose()), maxDistance, hits[i].point.face);
    for (int i = 0; i < ns; ++i) {
        const int v = sourceSamples[i];
        const ClosestPointTree::Hit& hit = hits[i];
        if (!hit.point.isValid() || !(std::sqrt(hit.squaredDistance) <= maxDistance)) continue;
        const Eigen::Vector3d n = interpolateAt(target, Nt, hit.point);
        if (n.norm() <= 0 || (A * Ns.row(v).transpose()).normalized().dot(n.normalized()) < cosMax) continue;
        from.push_back(move(source.V.row(v).transpose()));
        to.push_back(hit.position);
        normal.push_back(n.normalized());
    }
}
}  // namespace

Eigen::Matrix4d refineAlignment(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment,
                                const AlignmentRefinement& params, const ClosestPointTree* targetTree) {
    Eigen::Matrix4d T = alignment;
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    const Eigen::MatrixX3d Nt = vertexNormals(target), Ns = vertexNormals(source);
    // Coincident vertices of touching parts pair once, with the normal of the surface joined across the contact
    // (as the fit sees it): a contact kept apart for the weights does not weigh twice in the alignment.
    const ContactWeld joined = weldContacts(target);
    const Eigen::MatrixX3d Nj = joined.changed ? vertexNormals(joined.mesh) : Eigen::MatrixX3d();
    std::vector<char> pairs(target.vertexCount(), 1);
    if (joined.changed) {
        std::vector<char> seen(joined.mesh.vertexCount(), 0);
        for (int t = 0; t < target.vertexCount(); ++t) pairs[t] = !seen[joined.joined[t]]++;
    }
    const auto targetNormal = [&](int t) -> Eigen::Vector3d {
        return joined.changed ? Nj.row(joined.joined[t]).transpose() : Nt.row(t).transpose();
    };
    ClosestPointTree ownTree;
    if (params.bothDirections && !targetTree) ownTree = treeOver(target);
    const ClosestPointTree& onTarget = targetTree ? *targetTree : ownTree;
    const double cosMax = std::cos(params.maxNormalAngle * M_PI / 180.0);
    // The kept distance shrinks each round (trimmed ICP): loose clothing near the body pulls the fit
    // outwards at first, then drops out once the shapes agree where they really coincide.
    double keep = params.keepDistance;
    // Large surfaces: every stride-th vertex of each (the fit has 7 unknowns).
    const auto strideOf = [&](int n) {
        return params.maxTargetSamples > 0 ? std::max(1, (n + params.maxTargetSamples - 1) / params.maxTargetSamples) : 1;
    };
    const int stride = strideOf(target.vertexCount()), sourceStride = strideOf(source.vertexCount());
    // One tree over the unmoved source: the closest point of T(source) to q is T of the closest point of the
    // source to T⁻¹(q) (T a similarity), so no tree is rebuilt per round.
    const ClosestPointTree onSource = treeOver(source);
    std::vector<int> targetSamples, sourceSamples;
    for (int t = 0; t < target.vertexCount(); t += stride)
        if (pairs[t]) targetSamples.push_back(t);
    for (int v = 0; v < source.vertexCount(); v += sourceStride) sourceSamples.push_back(v);
    std::vector<ClosestPointTree::Hit> targetHits(targetSamples.size()), sourceHits(sourceSamples.size());
    for (int round = 0; round < params.rounds; ++round) {
        const Eigen::Matrix3d A = T.block<3, 3>(0, 0);
        const Eigen::Vector3d shift = T.block<3, 1>(0, 3);
        const double scale = std::cbrt(A.determinant());
        const Eigen::Matrix3d Ainv = A.inverse();
        const auto move = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return A * p + shift; };
        std::vector<Eigen::Vector3d> from, to, normal;  // from: on the moved source; normal: of the target
        // Target vertices on the moved source ...
        const int nt = static_cast<int>(targetSamples.size());
#pragma omp parallel for schedule(static)
        for (int i = 0; i < nt; ++i)
            targetHits[i] = onSource.closestWithin(Ainv * (target.V.row(targetSamples[i]).transpose() - shift), keep * diag / scale,
                                                   targetHits[i].point.face);  // last round's face: a hint only
        for (int i = 0; i < nt; ++i) {
            const int t = targetSamples[i];
            const SurfacePoint& sp = targetHits[i].point;
            if (!sp.isValid() || !(scale * std::sqrt(targetHits[i].squaredDistance) <= keep * diag)) continue;
            const Eigen::Vector3d n = interpolateAt(source, Ns, sp);
            if (n.norm() <= 0 || (A * n).normalized().dot(targetNormal(t)) < cosMax) continue;
            from.push_back(move(targetHits[i].position));
            to.push_back(target.V.row(t).transpose());
            normal.push_back(targetNormal(t));
        }
        // ... and source vertices on the target (both shapes sampled evenly).
        if (params.bothDirections)
            addSourcePairs(source, Ns, target, Nt, onTarget, sourceSamples, A, shift, keep * diag, cosMax, sourceHits, from, to,
                           normal);
        if (from.size() < 10) break;
        Eigen::Matrix4d step;
        if (!similarityStep(from, to, normal, params, step)) break;
        T = step * T;
        if (params.minKeepDistance > 0) keep = std::max(params.shrink * keep, params.minKeepDistance);
    }
    return T;
}

double surfaceOverlap(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment, double tolerance,
                      int maxSamples, const ClosestPointTree* targetTree) {
    TriMesh moved = source;
    const Eigen::Matrix3d A = alignment.block<3, 3>(0, 0);
    for (int v = 0; v < source.vertexCount(); ++v)
        moved.V.row(v) = (A * source.V.row(v).transpose() + alignment.block<3, 1>(0, 3)).transpose();
    const double tol = tolerance * std::max(boundingBoxDiagonal(target.V), 1e-12);
    const ClosestPointTree onSource = treeOver(moved);
    ClosestPointTree ownTree;
    if (!targetTree) ownTree = treeOver(target);
    const ClosestPointTree& onTarget = targetTree ? *targetTree : ownTree;
    const auto strideOf = [&](int n) { return maxSamples > 0 ? std::max(1, (n + maxSamples - 1) / maxSamples) : 1; };
    const int st = strideOf(target.vertexCount()), ss = strideOf(moved.vertexCount());
    const int na = (target.vertexCount() + st - 1) / st, nb = (moved.vertexCount() + ss - 1) / ss;
    int a = 0, b = 0;  // integer counts: the same sums whatever the thread count
#pragma omp parallel for schedule(static) reduction(+ : a)
    for (int i = 0; i < na; ++i) a += onSource.closestWithin(target.V.row(i * st).transpose(), tol).squaredDistance <= tol * tol;
#pragma omp parallel for schedule(static) reduction(+ : b)
    for (int i = 0; i < nb; ++i) b += onTarget.closestWithin(moved.V.row(i * ss).transpose(), tol).squaredDistance <= tol * tol;
    return 0.5 * (a / std::max(1.0, double(na)) + b / std::max(1.0, double(nb)));
}

CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers) {
    return closestPointCorrespondence(source, target, markerSimilarity(source, target, markers));
}

CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target,
                                                const Eigen::Matrix4d& alignment, const ClosestPointTree* targetTree) {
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
        // Near-ties at contacts of source parts: broken by normal, then part (closestMatches).
        const std::vector<ClosestPointTree::Hit> hits = closestMatches(onSource, aligned, target);
        for (int v = 0; v < target.vertexCount(); ++v) {
            r.targetToSource[v] = hits[v].point;
            r.targetResidual[v] = std::sqrt(hits[v].squaredDistance) / diag;
        }
    }
    ClosestPointTree ownTree;
    if (!targetTree) ownTree = treeOver(target);
    const ClosestPointTree& onTarget = targetTree ? *targetTree : ownTree;
    r.sourceOnTarget.resize(source.vertexCount());
    const std::vector<ClosestPointTree::Hit> onTargetHits = onTarget.closestAll(aligned.V);
    for (int v = 0; v < source.vertexCount(); ++v) r.sourceOnTarget[v] = evaluate(target, onTargetHits[v].point);
    return r;
}

}  // namespace rt
