#include "core/rig/skin_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/contact_weld.h"
#include "core/error.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/mirror_plane.h"
#include "core/rig/weight_inpainting.h"
#include "core/rig/weight_touchup.h"

namespace rt {

namespace {

/// A trusted match whose joints none of its neighbours' matches has (a fingertip beside a thigh matched to the
/// thigh, after a marker pulled the fit across the gap) is no match: weights change gradually along a part,
/// so a vertex shares some joint with at least one neighbour. It is inpainted from them instead.
void dropIsolatedMatches(const TriMesh& target, const std::vector<std::vector<Influence>>& matched,
                         std::vector<double>& reliability) {
    const int n = target.vertexCount();
    std::vector<std::vector<int>> ring(n);
    for (int f = 0; f < target.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int a = target.F(f, k), b = target.F(f, (k + 1) % 3);
            ring[a].push_back(b);
            ring[b].push_back(a);
        }
    const auto shares = [&](int a, int b) {
        for (const Influence& x : matched[a])
            for (const Influence& y : matched[b])
                if (x.joint == y.joint && x.weight > 0 && y.weight > 0) return true;
        return false;
    };
    for (int t = 0; t < n; ++t) {
        if (reliability[t] <= 0 || matched[t].empty()) continue;
        std::sort(ring[t].begin(), ring[t].end());
        ring[t].erase(std::unique(ring[t].begin(), ring[t].end()), ring[t].end());
        int others = 0;
        bool any = false;
        for (int u : ring[t]) {
            if (matched[u].empty()) continue;
            ++others;
            any = any || shares(t, u);
        }
        if (others >= 2 && !any) reliability[t] = 0.0;
    }
}

/// Which vertices the inpainting solves: all but the trusted ones (out.matched) and those of components
/// (and isolated vertices) that no trusted match reaches, which keep their untrusted matches (out.unreached).
InpaintingUnknowns findUnknowns(const TriMesh& target, const SkinTransferParams& params, SkinTransferResult& out) {
    const int n = target.vertexCount();
    std::vector<int> comp;
    const int ncomp = connectedComponents(target, comp);
    std::vector<int> trustedInComp(ncomp, 0);
    for (int t = 0; t < n; ++t)
        if (out.reliability[t] > 0) ++trustedInComp[comp[t]];
    std::vector<bool> hasFace(n, false);
    for (int f = 0; f < target.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) hasFace[target.F(f, k)] = true;
    std::vector<char> fixed(n, 0);
    for (int t = 0; t < n; ++t) {
        if (out.reliability[t] > 0) {
            fixed[t] = 1;
            ++out.matched;
        } else if (trustedInComp[comp[t]] == 0 || !hasFace[t]) {
            fixed[t] = 1;
            ++out.unreached;
        }
    }
    int unreachedComps = 0;
    for (int c = 0; c < ncomp; ++c) unreachedComps += trustedInComp[c] == 0;
    if (unreachedComps > 0 && params.inpaint)
        out.warnings.push_back(std::to_string(unreachedComps) +
                               " target component(s) have no trusted match; their weights are copied from the closest matches");
    std::vector<int> unknown;
    std::vector<int> slot(n, -1);
    for (int t = 0; t < n; ++t)
        if (!fixed[t]) {
            slot[t] = static_cast<int>(unknown.size());
            unknown.push_back(t);
        }
    out.inpainted = static_cast<int>(unknown.size());
    return {std::move(fixed), std::move(unknown), std::move(slot)};
}

/// SkinTransferParams::pastBoneEndToChild on the unknown rows.
void giveWeightPastBoneEnds(const TriMesh& target, const Skeleton& sk, const std::vector<std::vector<Influence>>& sourceWeights,
                            const std::vector<int>& jointOf, const std::map<int, int>& column, const InpaintingUnknowns& u,
                            Eigen::MatrixXd& Wd) {
    const std::vector<double> below = subtreeWeights(sk, sourceWeights);
    const int nj = static_cast<int>(Wd.cols());
    std::vector<int> childColumn(nj, -1);
    std::vector<Eigen::Vector3d> from(nj), axis(nj);
    std::vector<double> length(nj, 0.0);
    for (int c = 0; c < nj; ++c) {
        const int j = jointOf[c];
        if (j < 0 || j >= sk.jointCount()) continue;
        int best = -1;
        for (int ch : sk.children(j))
            if (below[ch] > 0 && (best < 0 || below[ch] > below[best])) best = ch;
        if (best < 0) continue;
        const auto it = column.find(best);
        if (it == column.end()) continue;
        from[c] = sk.joints[j].globalBind.block<3, 1>(0, 3);
        const Eigen::Vector3d d = Eigen::Vector3d(sk.joints[best].globalBind.block<3, 1>(0, 3)) - from[c];
        length[c] = d.norm();
        if (length[c] <= 0) continue;
        axis[c] = d / length[c];
        childColumn[c] = it->second;
    }
    // ... and only onto a child whose own bone the vertex lies along (within its span): past the shin's end
    // a robe's hem is not the foot's.
    const auto alongChild = [&](int c, const Eigen::Vector3d& x) {
        const int k = childColumn[c];
        if (length[k] <= 0) return false;
        const double s = (x - from[k]).dot(axis[k]);
        return s >= 0 && s <= length[k];
    };
    for (int t : u.unknown) {
        const Eigen::Vector3d x = target.V.row(t).transpose();
        Eigen::RowVectorXd w = Wd.row(t);
        for (int c = 0; c < nj; ++c)
            if (childColumn[c] >= 0 && w[c] > 0 && (x - from[c]).dot(axis[c]) > length[c] && alongChild(c, x)) {
                w[childColumn[c]] += w[c];
                w[c] = 0;
            }
        Wd.row(t) = w;
    }
}

/// WeightSymmetry::symmetricPlane on the trusted rows: those on the plane whose match lies off the source's
/// take symmetric weights; returns how many.
int symmetriseTrustedOnPlane(const WeightSymmetry& symmetry, const std::vector<int>& jointOf, const std::map<int, int>& column,
                             const std::vector<char>& fixed, const std::vector<double>& reliability, Eigen::MatrixXd& Wd) {
    std::vector<int> onPlane;
    for (int t = 0; t < static_cast<int>(fixed.size()); ++t)
        if (fixed[t] && reliability[t] > 0 && symmetry.vertexMirror[t] == t && t < static_cast<int>(symmetry.offPlaneMatch.size()) &&
            symmetry.offPlaneMatch[t])
            onPlane.push_back(t);
    symmetriseRows(symmetry, jointOf, column, onPlane, Wd);
    return static_cast<int>(onPlane.size());
}

/// The stray vertices take their neighbours' weights (SkinTransferParams::strayHops), said in a warning.
void replaceStrays(const TriMesh& target, const Skeleton& bones, const SkinTransferParams& params,
                   std::vector<std::vector<Influence>>& weights, SkinTransferResult& out) {
    out.strays = replaceStrayWeights(weights, vertexAdjacency(target), bones, params.strayHops);
    if (out.strays > 0)
        out.warnings.push_back(std::to_string(out.strays) + (out.strays == 1 ? " vertex was" : " vertices were") +
                               " weighted to a joint far from all its neighbours' (a hand on the thigh it touches) and took "
                               "their weights instead");
}

}  // namespace

std::vector<double> matchReliability(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr,
                                     const SkinTransferParams& params) {
    const int n = target.vertexCount();
    std::vector<double> rel(n, 0.0);
    const Eigen::MatrixX3d Nt = vertexNormals(target);
    // Interpolated vertex normals (not face normals): at creases a closest vertex may report any of its faces.
    const Eigen::MatrixX3d Ns = vertexNormals(source);
    const Eigen::Matrix3d A = corr.alignment.block<3, 3>(0, 0);
    const bool haveMoved = static_cast<int>(corr.sourceOnTarget.size()) == source.vertexCount();
    Eigen::MatrixX3d Nm;
    if (haveMoved) {
        TriMesh moved = source;
        for (int v = 0; v < source.vertexCount(); ++v) moved.V.row(v) = corr.sourceOnTarget[v].transpose();
        Nm = vertexNormals(moved);
    }
    const double cosMax = std::cos(params.maxNormalAngle * M_PI / 180.0);
    const double cosTouching = std::min(cosMax, std::cos(params.touchAngle * M_PI / 180.0));  // touchDistance
    // At a contact (coincident vertices of touching parts) the surface the fit matched is the one joined across
    // the contact: its normal also counts (a flap's edge vertex has a normal of the flap's few faces only).
    const ContactWeld joined = weldContacts(target);
    Eigen::MatrixX3d Nj;
    if (joined.changed) Nj = vertexNormals(joined.mesh);
    auto interpolated = [](const Eigen::MatrixX3d& N, const TriMesh& m, const SurfacePoint& sp) {
        const Eigen::Vector3d v = interpolateAt(m, N, sp);
        const double len = v.norm();
        return len > 0 ? Eigen::Vector3d(v / len) : v;
    };
#pragma omp parallel for schedule(static)
    for (int t = 0; t < n; ++t) {
        const SurfacePoint& sp = corr.targetToSource[t];
        if (!sp.isValid()) continue;
        const double d = t < static_cast<int>(corr.targetResidual.size()) ? corr.targetResidual[t] : 0.0;
        if (!(d <= params.maxDistance)) continue;
        const Eigen::Vector3d nt = Nt.row(t).transpose();
        Eigen::Vector3d n1 = A * interpolated(Ns, source, sp);
        if (n1.norm() > 0) n1.normalize();
        const double cosHere = d <= params.touchDistance ? cosTouching : cosMax;
        bool ok = nt.dot(n1) >= cosHere;
        if (!ok && haveMoved) ok = nt.dot(interpolated(Nm, source, sp)) >= cosHere;
        if (!ok && Nj.rows() > 0) {
            const Eigen::Vector3d nj = Nj.row(joined.joined[t]).transpose();
            ok = nj.dot(n1) >= cosMax || (haveMoved && nj.dot(interpolated(Nm, source, sp)) >= cosMax);
        }
        if (ok) rel[t] = 1.0;
    }
    return rel;
}

std::vector<std::vector<Influence>> interpolateWeights(const TriMesh& source,
                                                       const std::vector<std::vector<Influence>>& sourceWeights,
                                                       const std::vector<SurfacePoint>& points) {
    std::vector<std::vector<Influence>> out(points.size());
    const int n = static_cast<int>(points.size());
#pragma omp parallel for schedule(static)
    for (int t = 0; t < n; ++t) {
        const SurfacePoint& sp = points[t];
        if (!sp.isValid()) continue;
        std::map<int, double> acc;
        for (int k = 0; k < 3; ++k)
            for (const Influence& inf : sourceWeights[source.F(sp.face, k)]) acc[inf.joint] += sp.bary[k] * inf.weight;
        for (const auto& [j, w] : acc)
            if (w > 0) out[t].push_back({j, w});
        std::sort(out[t].begin(), out[t].end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
    }
    return out;
}

SkinTransferResult transferSkin(const TriMesh& source, const std::vector<std::vector<Influence>>& sourceWeights,
                                const TriMesh& target, const CorrespondenceResult& corr,
                                const SkinTransferParams& params, const Progress& progress,
                                const WeightSymmetry* symmetry, const Skeleton* bones) {
    const int n = target.vertexCount();
    if (static_cast<int>(corr.targetToSource.size()) != n)
        throw InputError("<correspondence>", "the correspondence does not match the target surface");
    if (static_cast<int>(sourceWeights.size()) != source.vertexCount())
        throw InputError("<source>", "skin weights do not match the source surface");
    if (params.maxInfluences < 1 || params.maxInfluences > 8)
        throw InputError("<parameters>", "maxInfluences must be 1..8");

    SkinTransferResult out;
    const std::vector<std::vector<Influence>> matchedWeights = interpolateWeights(source, sourceWeights, corr.targetToSource);
    out.reliability = params.inpaint ? matchReliability(source, target, corr, params) : std::vector<double>(n, 1.0);
    for (int t = 0; t < n; ++t)
        if (matchedWeights[t].empty()) out.reliability[t] = 0.0;
    if (params.inpaint) dropIsolatedMatches(target, matchedWeights, out.reliability);
    progress.update(0.2, "matching");

    const InpaintingUnknowns u = findUnknowns(target, params, out);
    const std::vector<char>& fixed = u.fixed;

    // Joints present anywhere: the dense working columns.
    std::map<int, int> column;
    for (int t = 0; t < n; ++t)
        for (const Influence& inf : matchedWeights[t]) column.emplace(inf.joint, 0);
    // The mirror of every joint present too: a side whose matches all went elsewhere (a fingertip matched
    // to the hand) still receives its own joints when the other side's weights are mirrored onto it (else
    // a left fingertip kept the right fingertip's joint).
    if (symmetry && !symmetry->isEmpty()) {
        std::vector<int> present;
        for (const auto& [j, c] : column) present.push_back(j);
        for (int j : present)
            if (j >= 0 && j < static_cast<int>(symmetry->jointMirror.size()) && symmetry->jointMirror[j] >= 0)
                column.emplace(symmetry->jointMirror[j], 0);
    }
    std::vector<int> jointOf;
    for (auto& [j, c] : column) {
        c = static_cast<int>(jointOf.size());
        jointOf.push_back(j);
    }
    const int nj = static_cast<int>(jointOf.size());
    Eigen::MatrixXd Wd = Eigen::MatrixXd::Zero(n, nj);
    for (int t = 0; t < n; ++t)
        if (fixed[t])
            for (const Influence& inf : matchedWeights[t]) Wd(t, column[inf.joint]) += inf.weight;
    // Trusted vertices on the plane of a target whose source has symmetric plane weights: symmetric too,
    // before they constrain the inpainting.
    if (symmetry && !symmetry->isEmpty() && symmetry->symmetricPlane)
        out.symmetrisedOnPlane = symmetriseTrustedOnPlane(*symmetry, jointOf, column, fixed, out.reliability, Wd);

    if (!u.unknown.empty()) {
        solveInpainting(source, target, corr, matchedWeights, column, u, params, progress, Wd);
        // Averaging passes, then a sharpening of the inpainted weights (w^p, renormalised) for vertices far
        // from the source surface: loose clothing follows its dominant bone more than the smooth blend of
        // the inpainting suggests.
        smoothInpainted(target, u, params, Wd);
        // Mirror vertices of a symmetric target get mirrored weights (the inpainting leans to whichever side
        // has more trusted matches; on a centre line that tips a 50/50 blend to one leg).
        if (symmetry && !symmetry->isEmpty()) symmetriseInpainted(*symmetry, jointOf, column, u, Wd);
        sharpenInpainted(corr, u, params, Wd);
        if (params.pastBoneEndToChild && bones) giveWeightPastBoneEnds(target, *bones, sourceWeights, jointOf, column, u, Wd);
    }

    Skin skin;
    skin.weights.resize(n);
    for (int t = 0; t < n; ++t)
        for (int c = 0; c < nj; ++c)
            if (Wd(t, c) > 1e-9) skin.weights[t].push_back({jointOf[c], Wd(t, c)});
    if (params.inpaint && bones) replaceStrays(target, *bones, params, skin.weights, out);
    skin.limitInfluences(params.maxInfluences);
    int empty = 0;
    for (const auto& w : skin.weights) empty += w.empty();
    if (empty > 0) out.warnings.push_back(std::to_string(empty) + " target vertices received no weights");
    out.weights = std::move(skin.weights);
    progress.update(1.0, "weights");
    return out;
}

WeightSymmetry findWeightSymmetry(const TriMesh& mesh, const Skeleton& skeleton, double tolerance, double minFraction,
                                  const ClosestPointTree* sharedTree, const std::vector<int>* vertices,
                                  const Skeleton* pairing) {
    WeightSymmetry out;
    // Sides from the skeleton's own mirror symmetry, not from joint names (Rigify, Mixamo, Biped, l_/r_ ...).
    const JointSymmetry joints = findJointSymmetry(skeleton);
    if (!joints.found || mesh.vertexCount() == 0) return out;
    // An unmatched joint (off the plane, no pair) is -1: a weight on it has no mirror (symmetriseRows).
    const auto mirrorsOf = [](const JointSymmetry& s) {
        std::vector<int> m = s.mirror;
        for (size_t j = 0; j < m.size() && j < s.matched.size(); ++j)
            if (!s.matched[j]) m[j] = -1;
        return m;
    };
    std::vector<int> jm = mirrorsOf(joints);
    if (pairing && pairing->jointCount() == skeleton.jointCount()) {
        const JointSymmetry paired = findJointSymmetry(*pairing);
        if (paired.found) jm = mirrorsOf(paired);
    }
    ClosestPointTree ownTree;
    if (!sharedTree) ownTree.build(mesh);
    const ClosestPointTree& tree = sharedTree ? *sharedTree : ownTree;
    if (tree.isEmpty()) return out;
    const double tol = tolerance * std::max(boundingBoxDiagonal(mesh.V), 1e-12);
    Eigen::Vector3d normal = joints.normal, point = joints.point;
    mirrorPlaneOnSurface(mesh, tree, tolerance, 4 * tolerance, normal, point);
    out.hasPlane = true;
    out.planeNormal = normal;
    out.planePoint = point;
    const auto mirrorOf = [&](int v) {
        const Eigen::Vector3d x = mesh.V.row(v).transpose();
        const Eigen::Vector3d y = x - 2 * (x - point).dot(normal) * normal;
        const ClosestPointTree::Hit hit = tree.closestWithin(y, tol);
        if (!hit.point.isValid()) return -1;
        int best = -1;
        double bd = tol;
        for (int k = 0; k < 3; ++k) {
            const int u = mesh.F(hit.point.face, k);
            const double d = (mesh.V.row(u).transpose() - y).norm();
            if (d <= bd) bd = d, best = u;
        }
        return best;
    };
    const int stride = std::max(1, (mesh.vertexCount() + 1999) / 2000);
    int found = 0, tested = 0;
    for (int v = 0; v < mesh.vertexCount(); v += stride, ++tested) found += mirrorOf(v) >= 0;
    if (found < minFraction * tested) return out;
    std::vector<int> vm(mesh.vertexCount(), -1);
    std::vector<int> all;
    if (!vertices) {
        all.resize(mesh.vertexCount());
        for (int v = 0; v < mesh.vertexCount(); ++v) all[v] = v;
    }
    const std::vector<int>& wanted = vertices ? *vertices : all;
    const int count = static_cast<int>(wanted.size());
    // Each vertex's own answer (the tree is read-only): the same whatever the thread count.
#pragma omp parallel for schedule(static) if (count > 1024)
    for (int i = 0; i < count; ++i) {
        const int v = wanted[i];
        if (v >= 0 && v < mesh.vertexCount()) vm[v] = mirrorOf(v);
    }
    out.vertexMirror = std::move(vm);
    out.jointMirror = jm;
    return out;
}

double planeWeightAsymmetry(const WeightSymmetry& symmetry, const std::vector<std::vector<Influence>>& weights) {
    double sum = 0;
    int count = 0;
    const int nj = static_cast<int>(symmetry.jointMirror.size());
    for (size_t v = 0; v < symmetry.vertexMirror.size() && v < weights.size(); ++v) {
        if (symmetry.vertexMirror[v] != static_cast<int>(v)) continue;
        std::map<int, double> diff;
        for (const Influence& inf : weights[v]) {
            diff[inf.joint] += inf.weight;
            const int m = inf.joint >= 0 && inf.joint < nj ? symmetry.jointMirror[inf.joint] : inf.joint;
            diff[m >= 0 ? m : inf.joint] -= inf.weight;
        }
        double l1 = 0;
        for (const auto& [j, d] : diff) l1 += std::abs(d);
        sum += 0.5 * l1;
        ++count;
    }
    return count > 0 ? sum / count : -1.0;
}

bool hasSymmetricPlaneWeights(const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                              const Skeleton& sourceSkeleton, double maxAsymmetry) {
    // Only the vertices near the skeleton's plane can be on the plane (the refined one stays within a few
    // tenths of a per cent of it on a symmetric source): their mirrors alone are sought.
    const JointSymmetry plane = findJointSymmetry(sourceSkeleton);
    if (!plane.found) return false;
    const double band = 0.02 * std::max(boundingBoxDiagonal(source.V), 1e-12);
    std::vector<int> near;
    for (int v = 0; v < source.vertexCount(); ++v)
        if (std::abs((source.V.row(v).transpose() - plane.point).dot(plane.normal)) <= band) near.push_back(v);
    const double a = planeWeightAsymmetry(findWeightSymmetry(source, sourceSkeleton, 0.005, 0.9, nullptr, &near), weights);
    return a >= 0 && a <= maxAsymmetry;
}

namespace {
/// A plane match whose weights come more than this share from source vertices off the plane (a face between
/// two one-sided vertices) reads one side's weights: it is symmetrised as a match off the plane is. Swept on
/// the quality set: 0.01 / 0.1 / 0.5 change only m_hero_tunic alike (0.244 -> 0.223 % mean), 0.01 also moves
/// four cases by noise and one reversed horse's max up (1.07 -> 1.46 %).
constexpr double kOffPlaneShare = 0.1;

/// Per vertex of `mesh`, 1 when it lies within `band` of `plane` and is its own mirror: no other vertex is
/// nearer its reflection than itself (m_naked's crotch has a vertex 0.25 % of the diagonal either side of
/// the plane, each weighted to its own thigh: they mirror each other, neither is on the plane).
std::vector<char> ownPlaneVertices(const TriMesh& mesh, const JointSymmetry& plane, double band) {
    // A vertex at distance d from the plane is rivalled by vertices within 2 d of its reflection, so up to
    // 3 d from the plane: candidates come from three times the band.
    const auto offPlane = [&](int v) { return std::abs((mesh.V.row(v).transpose() - plane.point).dot(plane.normal)); };
    std::vector<int> near;
    for (int v = 0; v < mesh.vertexCount(); ++v)
        if (offPlane(v) <= 3 * band) near.push_back(v);
    std::vector<char> out(mesh.vertexCount(), 0);
    if (near.empty()) return out;
    // Sorted along the axis they spread most on: a reflection's rivals lie within `own` of it on that axis.
    Eigen::Vector3d lo = mesh.V.row(near[0]).transpose(), hi = lo;
    for (int v : near) lo = lo.cwiseMin(mesh.V.row(v).transpose()), hi = hi.cwiseMax(mesh.V.row(v).transpose());
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    std::sort(near.begin(), near.end(), [&](int a, int b) { return mesh.V(a, axis) < mesh.V(b, axis) || (mesh.V(a, axis) == mesh.V(b, axis) && a < b); });
    std::vector<double> key(near.size());
    for (size_t i = 0; i < near.size(); ++i) key[i] = mesh.V(near[i], axis);
    for (int v : near) {
        if (offPlane(v) > band) continue;
        const Eigen::Vector3d x = mesh.V.row(v).transpose(), y = plane.reflect(x);
        const double own = (x - y).norm();
        bool nearer = false;
        for (std::ptrdiff_t i = std::lower_bound(key.begin(), key.end(), y[axis] - own) - key.begin();
             !nearer && i < static_cast<std::ptrdiff_t>(near.size()) && key[i] <= y[axis] + own; ++i)
            nearer = near[i] != v && (mesh.V.row(near[i]).transpose() - y).norm() < own;
        out[v] = !nearer;
    }
    return out;
}
}  // namespace

void addSymmetricPlane(const TriMesh& source, const Skeleton& sourceSkeleton, const TriMesh& target, const Skeleton& targetSkeleton,
                       const CorrespondenceResult& corr, WeightSymmetry& symmetry, const ClosestPointTree* targetTree) {
    const JointSymmetry sourcePlane = findJointSymmetry(sourceSkeleton), targetPlane = findJointSymmetry(targetSkeleton);
    if (!sourcePlane.found || !targetPlane.found || sourcePlane.mirror.size() != targetPlane.mirror.size()) return;
    // Whether x lies within 0.5 % of `diagonal` of a plane.
    const auto within = [](const JointSymmetry& plane, double diagonal, const Eigen::Vector3d& x) {
        return std::abs((x - plane.point).dot(plane.normal)) <= 0.005 * diagonal;
    };
    const double sourceDiagonal = std::max(boundingBoxDiagonal(source.V), 1e-12),
                 targetDiagonal = std::max(boundingBoxDiagonal(target.V), 1e-12);
    symmetry.symmetricPlane = true;
    if (symmetry.jointMirror.empty()) symmetry.jointMirror = sourcePlane.mirror;
    if (symmetry.vertexMirror.empty()) symmetry.vertexMirror.assign(target.vertexCount(), -1);
    JointSymmetry plane = targetPlane;  // the surface's refinement of it where findWeightSymmetry made one
    if (symmetry.hasPlane) plane.normal = symmetry.planeNormal, plane.point = symmetry.planePoint;
    ClosestPointTree ownTree;
    if (!targetTree || targetTree->isEmpty()) ownTree.build(target);
    const ClosestPointTree& tree = targetTree && !targetTree->isEmpty() ? *targetTree : ownTree;
    // Its own mirror: no other vertex of the surface nearer its reflection than itself (a horse's chest
    // between the forelegs has vertex pairs 0.4 % of the diagonal either side of the plane).
    const auto ownMirror = [&](int t) {
        const Eigen::Vector3d x = target.V.row(t).transpose(), y = plane.reflect(x);
        const double own = (x - y).norm();
        const auto nearer = [&](int f) {
            for (int k = 0; k < 3; ++k) {
                const int u = target.F(f, k);
                if (u != t && (target.V.row(u).transpose() - y).norm() < own) return true;
            }
            return false;
        };
        // The face closest to the reflection first (it mostly holds the mirror vertex), then every face
        // within `own` of it (few: a vertex on the plane has a small `own`).
        const ClosestPointTree::Hit hit = tree.closestWithin(y, own);
        if (!hit.point.isValid()) return true;
        if (nearer(hit.point.face)) return false;
        for (int f : tree.facesNear(y, own))
            if (nearer(f)) return false;
        return true;
    };
    for (int t = 0; t < target.vertexCount(); ++t)
        if (within(plane, targetDiagonal, target.V.row(t).transpose()) && ownMirror(t)) symmetry.vertexMirror[t] = t;
    const std::vector<char> sourceOnPlane =
        corr.targetToSource.empty() ? std::vector<char>() : ownPlaneVertices(source, sourcePlane, 0.005 * sourceDiagonal);
    symmetry.offPlaneMatch.assign(corr.targetToSource.size(), 0);
    for (size_t t = 0; t < corr.targetToSource.size(); ++t) {
        const SurfacePoint& sp = corr.targetToSource[t];
        if (!sp.isValid()) continue;
        Eigen::Vector3d q = Eigen::Vector3d::Zero();
        double offShare = 0;  // of the match's weights, the share read from source vertices off the plane
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d c = source.V.row(source.F(sp.face, k)).transpose();
            q += sp.bary[k] * c;
            if (!sourceOnPlane[source.F(sp.face, k)]) offShare += std::max(0.0, sp.bary[k]);
        }
        symmetry.offPlaneMatch[t] = !within(sourcePlane, sourceDiagonal, q) || offShare > kOffPlaneShare;
    }
}

void applyWeldedWeights(Character& character, const WeldedSurface& surface,
                        const std::vector<std::vector<Influence>>& weights) {
    for (size_t m = 0; m < character.meshes.size(); ++m) {
        Mesh& mesh = character.meshes[m];
        mesh.skin.weights.assign(mesh.vertexCount(), {});
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            int w = surface.welded(static_cast<int>(m), v);
            if (w < 0) {  // no face uses it: the weights of the nearest welded vertex, so every vertex has weights
                double best = std::numeric_limits<double>::infinity();
                for (int u = 0; u < surface.mesh.vertexCount(); ++u) {
                    const double d = (surface.mesh.V.row(u) - mesh.V.row(v)).squaredNorm();
                    if (d < best) best = d, w = u;
                }
                if (w < 0) continue;
            }
            mesh.skin.weights[v] = weights[w];
        }
    }
}

}  // namespace rt
