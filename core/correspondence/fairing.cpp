#include "core/correspondence/fairing.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace rt {

std::vector<std::pair<int, int>> uniqueEdges(const Eigen::MatrixX3i& F) {
    std::vector<std::pair<int, int>> e;
    e.reserve(F.rows() * 3);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int a = F(f, k), b = F(f, (k + 1) % 3);
            if (a != b) e.emplace_back(std::min(a, b), std::max(a, b));
        }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
}

Eigen::MatrixX3d fairMesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& markerVertex,
                          const std::vector<Eigen::Vector3d>& goal, double length) {
    const int n = static_cast<int>(V.rows());
    const auto edges = uniqueEdges(F);
    double h = 0;
    int used = 0;
    for (const auto& [a, b] : edges) {
        const double l = (V.row(a) - V.row(b)).norm();
        if (l > 0) {
            h += l;
            ++used;
        }
    }
    if (used == 0 || length <= 0) return V;
    h /= used;
    const double t = std::pow(length / h, 2);
    std::vector<double> degree(n, 0.0);
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(edges.size() * 2 + n + markerVertex.size());
    for (const auto& [a, b] : edges) {
        degree[a] += 1;
        degree[b] += 1;
        trip.emplace_back(a, b, -t);
        trip.emplace_back(b, a, -t);
    }
    double meanDegree = 0;
    for (double d : degree) meanDegree += d;
    meanDegree /= std::max(n, 1);
    Eigen::MatrixX3d rhs(n, 3);
    for (int i = 0; i < n; ++i) {
        trip.emplace_back(i, i, degree[i] + 1 + t * degree[i]);
        rhs.row(i) = (degree[i] + 1) * V.row(i);
    }
    const double w = 1e3 * (1 + t) * (meanDegree + 1);
    for (size_t m = 0; m < markerVertex.size(); ++m) {
        trip.emplace_back(markerVertex[m], markerVertex[m], w);
        rhs.row(markerVertex[m]) += w * goal[m].transpose();
    }
    Eigen::SparseMatrix<double> K(n, n);
    K.setFromTriplets(trip.begin(), trip.end());
    // K is symmetric and diagonally dominant: Jacobi-preconditioned CG from the unfaired positions
    // converges in a few hundred iterations even at 250k vertices, far cheaper than a factorisation.
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg(K);
    cg.setTolerance(1e-7);
    cg.setMaxIterations(2000);
    Eigen::MatrixX3d X(n, 3);
    for (int k = 0; k < 3; ++k) {
        X.col(k) = cg.solveWithGuess(rhs.col(k), V.col(k));
        if (cg.info() != Eigen::Success && cg.error() > 1e-4) {
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);  // slow but certain
            if (ldlt.info() != Eigen::Success) throw SolverError("fairing: factorisation failed");
            X = ldlt.solve(rhs);
            break;
        }
    }
    if (!X.allFinite()) throw SolverError("fairing: solve failed");
    return X;
}

}  // namespace rt
