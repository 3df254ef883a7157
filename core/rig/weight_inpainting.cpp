#include "core/rig/weight_inpainting.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "core/correspondence/contact_weld.h"
#include "core/error.h"

namespace rt {

namespace {

/// Shortest screening length of the inpainting's pull towards an untrusted vertex's own match (× diagonal).
constexpr double kPullLength = 0.02;

/// Barycentric vertex areas (a third of each adjacent face's area), #V.
Eigen::VectorXd vertexAreas(const TriMesh& mesh) {
    const Eigen::VectorXd fa = faceAreas(mesh);
    Eigen::VectorXd out = Eigen::VectorXd::Zero(mesh.vertexCount());
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) out[mesh.F(f, k)] += fa[f] / 3;
    return out;
}

/// `A` with an edge between coincident vertices of touching parts (weldSurface keeps them apart) where one of
/// them is inpainted, as strong as the inpainted vertex's own neighbourhood (its degree): an untrusted vertex at
/// a contact (a flap's edge lying on the body) is inpainted from both sides, as it was when the weld joined
/// them. Trusted vertices keep their own part's weights (touching boxes rigid to different bones).
Eigen::SparseMatrix<double> withContactEdges(const Eigen::SparseMatrix<double>& A, const TriMesh& target,
                                             const std::vector<char>& fixed) {
    const ContactWeld joined = weldContacts(target);
    if (!joined.changed) return A;
    std::vector<std::vector<int>> copies(joined.mesh.vertexCount());
    for (int v = 0; v < target.vertexCount(); ++v) copies[joined.joined[v]].push_back(v);
    Eigen::VectorXd degree = Eigen::VectorXd::Zero(A.rows());
    for (int c = 0; c < A.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) degree[it.row()] += it.value();
    std::vector<Eigen::Triplet<double>> trip;
    for (const auto& list : copies)
        for (size_t i = 0; i < list.size(); ++i)
            for (size_t j = i + 1; j < list.size(); ++j) {
                const int a = list[i], b = list[j];
                if (fixed[a] && fixed[b]) continue;
                const double w = std::max(fixed[a] ? 0.0 : degree[a], fixed[b] ? 0.0 : degree[b]);
                trip.emplace_back(a, b, w);
                trip.emplace_back(b, a, w);
            }
    Eigen::SparseMatrix<double> C(A.rows(), A.cols());
    C.setFromTriplets(trip.begin(), trip.end());
    return A + C;
}

/// The smoothing passes see the same contacts: an inpainted vertex's coincident copies count as neighbours.
void addContactNeighbours(std::vector<std::vector<int>>& adj, const TriMesh& target, const std::vector<char>& fixed) {
    const ContactWeld joined = weldContacts(target);
    if (!joined.changed) return;
    std::vector<std::vector<int>> copies(joined.mesh.vertexCount());
    for (int v = 0; v < target.vertexCount(); ++v) copies[joined.joined[v]].push_back(v);
    const std::vector<std::vector<int>> own = adj;
    for (const auto& list : copies)
        for (int a : list)
            for (int b : list)
                if (a != b && !fixed[a]) adj[a].insert(adj[a].end(), own[b].begin(), own[b].end());
}

/// Per target vertex max(0, cos)^2 of the angle between its normal and its match's (aligned) normal.
Eigen::VectorXd matchAgreement(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr) {
    const Eigen::MatrixX3d Nt = vertexNormals(target), Ns = vertexNormals(source);
    const Eigen::Matrix3d A = corr.alignment.block<3, 3>(0, 0);
    Eigen::VectorXd out = Eigen::VectorXd::Zero(target.vertexCount());
    const int n = target.vertexCount();
#pragma omp parallel for schedule(static)
    for (int t = 0; t < n; ++t) {
        const SurfacePoint& sp = corr.targetToSource[t];
        if (!sp.isValid()) continue;
        const Eigen::Vector3d v = A * interpolateAt(source, Ns, sp);
        if (v.norm() <= 0) continue;
        const double c = std::max(0.0, Nt.row(t).dot(v.normalized().transpose()));
        out[t] = c * c;
    }
    return out;
}

}  // namespace

/// Off-diagonal Laplacian weights (symmetric, non-negative), #V×#V.
Eigen::SparseMatrix<double> adjacencyWeights(const TriMesh& mesh, bool cotangent) {
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(mesh.faceCount() * 6);
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int i = mesh.F(f, (k + 1) % 3), j = mesh.F(f, (k + 2) % 3), o = mesh.F(f, k);
            double w = 1.0;
            if (cotangent) {
                const Eigen::Vector3d a = mesh.V.row(i) - mesh.V.row(o), b = mesh.V.row(j) - mesh.V.row(o);
                const double cr = a.cross(b).norm();
                w = cr > 1e-300 ? 0.5 * a.dot(b) / cr : 0.0;
            } else {
                w = 0.5;  // each interior edge is seen twice
            }
            trip.emplace_back(i, j, w);
            trip.emplace_back(j, i, w);
        }
    Eigen::SparseMatrix<double> A(mesh.vertexCount(), mesh.vertexCount());
    A.setFromTriplets(trip.begin(), trip.end());
    // Clamp: negative cotangent weights (obtuse triangles) break the maximum principle (weights leave [0,1]).
    double mean = 0;
    int count = 0;
    for (int c = 0; c < A.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
            if (it.value() > 0) mean += it.value(), ++count;
    mean = count > 0 ? mean / count : 1.0;
    for (int c = 0; c < A.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
            it.valueRef() = std::max(it.value(), 1e-3 * mean);
    return A;
}

void solveInpainting(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr,
                     const std::vector<std::vector<Influence>>& matchedWeights, const std::map<int, int>& column,
                     const InpaintingUnknowns& u, const SkinTransferParams& params, const Progress& progress,
                     Eigen::MatrixXd& Wd) {
    const int n = target.vertexCount(), nj = static_cast<int>(Wd.cols());
    const std::vector<int>& unknown = u.unknown;
    const std::vector<int>& slot = u.slot;
    Eigen::SparseMatrix<double> A = adjacencyWeights(target, params.cotangent);
    A = withContactEdges(A, target, u.fixed);
    Eigen::VectorXd degree = Eigen::VectorXd::Zero(n);
    for (int c = 0; c < A.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) degree[it.row()] += it.value();
    std::vector<Eigen::Triplet<double>> trip;
    const int nu = static_cast<int>(unknown.size());
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, nj);
    const Eigen::VectorXd pull = params.matchPull > 0 ? matchAgreement(source, target, corr) : Eigen::VectorXd::Zero(n);
    // The pull's strength relative to the degree screens the inpainting over about half an edge, which
    // shrinks with the mesh (issue 13: a finer mesh kept more of each untrusted vertex's own match). It is
    // capped at the strength of a pull per unit area (the vertex's barycentric area) with a screening length
    // of kPullLength × diagonal: coarse meshes keep the degree-relative pull, finer ones converge.
    const Eigen::VectorXd area = vertexAreas(target) / std::pow(boundingBoxDiagonal(target.V), 2);
    for (int c = 0; c < A.outerSize(); ++c) {
        if (slot[c] < 0) continue;
        const double alpha = params.matchPull * pull[c] * std::min(degree[c], area[c] / (kPullLength * kPullLength));
        trip.emplace_back(slot[c], slot[c], degree[c] + alpha);
        if (alpha > 0)
            for (const Influence& inf : matchedWeights[c]) rhs(slot[c], column.at(inf.joint)) += alpha * inf.weight;
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
            const int r = static_cast<int>(it.row());
            if (slot[r] >= 0) trip.emplace_back(slot[r], slot[c], -it.value());
            else rhs.row(slot[c]) += it.value() * Wd.row(r);
        }
    }
    Eigen::SparseMatrix<double> L(nu, nu);
    L.setFromTriplets(trip.begin(), trip.end());
    progress.update(0.4, "inpainting");
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
    if (solver.info() != Eigen::Success) throw SolverError("weight inpainting: the Laplacian system is singular");
    const Eigen::MatrixXd X = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !X.allFinite()) throw SolverError("weight inpainting failed to solve");
    for (int i = 0; i < nu; ++i) Wd.row(unknown[i]) = X.row(i);
    progress.update(0.8, "inpainting");
}

void smoothInpainted(const TriMesh& target, const InpaintingUnknowns& u, const SkinTransferParams& params,
                     Eigen::MatrixXd& Wd) {
    const std::vector<int>& unknown = u.unknown;
    const int nu = static_cast<int>(unknown.size()), nj = static_cast<int>(Wd.cols());
    auto adj = vertexAdjacency(target);
    addContactNeighbours(adj, target, u.fixed);
    Eigen::MatrixXd next(nu, nj);  // the inpainted rows only (a dense #V × joints copy is 0.3 GiB at 1M vertices)
    for (int it = 0; it < params.smoothingIterations; ++it) {
#pragma omp parallel for schedule(static)
        for (int i = 0; i < nu; ++i) {
            const int t = unknown[i];
            if (adj[t].empty()) {
                next.row(i) = Wd.row(t);
                continue;
            }
            Eigen::RowVectorXd avg = Eigen::RowVectorXd::Zero(nj);
            for (int u : adj[t]) avg += Wd.row(u);
            avg /= static_cast<double>(adj[t].size());
            next.row(i) = (1 - params.smoothingStrength) * Wd.row(t) + params.smoothingStrength * avg;
        }
        for (int i = 0; i < nu; ++i) Wd.row(unknown[i]) = next.row(i);
    }
}

void symmetriseRows(const WeightSymmetry& symmetry, const std::vector<int>& jointOf, const std::map<int, int>& column,
                    const std::vector<int>& rows, Eigen::MatrixXd& Wd) {
    const int nr = static_cast<int>(rows.size()), nj = static_cast<int>(Wd.cols());
    std::vector<int> mirrorColumn(nj);
    std::vector<char> unmatched(nj, 0);  // a joint the symmetry left without a mirror (jointMirror -1)
    for (int c = 0; c < nj; ++c) {
        const int j = jointOf[c], mj = j < static_cast<int>(symmetry.jointMirror.size()) ? symmetry.jointMirror[j] : j;
        unmatched[c] = mj < 0;
        const auto it = column.find(mj);
        mirrorColumn[c] = it != column.end() ? it->second : c;
    }
    // A vertex weighted to an unmatched joint, or whose mirror is, keeps its weights: averaging would blend a
    // left foot with the right one (0.5 / 0.5) where the source's own bent knee hid the feet's pairing.
    const auto blocked = [&](int t, int m) {
        for (int c = 0; c < nj; ++c)
            if (unmatched[c] && (Wd(t, c) > 0 || Wd(m, c) > 0)) return true;
        return false;
    };
    // The mirrored rows, written back once all are computed from the unmirrored ones.
    Eigen::MatrixXd next(nr, nj);
    for (int i = 0; i < nr; ++i) next.row(i) = Wd.row(rows[i]);
    for (int i = 0; i < nr; ++i) {
        const int t = rows[i], m = symmetry.vertexMirror[t];
        if (m < 0 || blocked(t, m)) continue;
        for (int c = 0; c < nj; ++c) next(i, mirrorColumn[c]) = 0.5 * (Wd(t, mirrorColumn[c]) + Wd(m, c));
    }
    for (int i = 0; i < nr; ++i) Wd.row(rows[i]) = next.row(i);
}

void symmetriseInpainted(const WeightSymmetry& symmetry, const std::vector<int>& jointOf,
                         const std::map<int, int>& column, const InpaintingUnknowns& u, Eigen::MatrixXd& Wd) {
    symmetriseRows(symmetry, jointOf, column, u.unknown, Wd);
}

void sharpenInpainted(const CorrespondenceResult& corr, const InpaintingUnknowns& u, const SkinTransferParams& params,
                      Eigen::MatrixXd& Wd) {
    const double power = params.sharpenPower, d0 = params.sharpenDistance;
    const int nj = static_cast<int>(Wd.cols());
    if (power == 1.0) return;
    for (int t : u.unknown) {
        const double d = t < static_cast<int>(corr.targetResidual.size()) ? corr.targetResidual[t] : 0.0;
        const double g = 1 + (power - 1) * (d0 > 0 ? std::clamp(d / d0 - 1, 0.0, 1.0) : 1.0);
        double sum = 0;
        for (int c = 0; c < nj; ++c) {
            Wd(t, c) = std::pow(std::max(0.0, Wd(t, c)), g);
            sum += Wd(t, c);
        }
        if (sum > 0) Wd.row(t) /= sum;
    }
}

}  // namespace rt
