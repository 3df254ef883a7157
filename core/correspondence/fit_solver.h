#pragma once
// The linearised fitting energy of one round and the selectable solvers that minimise it
// (internal to the correspondence module; Ceres stays in fit_solver.cpp).
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/progress.h"

namespace rt {

/// One data or marker term: r = offset + Σ_a weight[a]·U[node[a]];  energy wPlane·(n·r)² + wPoint·|r|².
struct FitTerm {
    int count = 0;
    std::array<int, 4> node{};
    std::array<double, 4> weight{};
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double wPlane = 0;
    double wPoint = 0;
};

/// E(U) = Σ_terms … + stiffness·Σ_edges |U_a − U_b|² + ridge·|U|², U = node displacements (#nodes×3, xyz interleaved).
struct FitProblem {
    int nodes = 0;
    std::vector<FitTerm> terms;
    std::vector<std::pair<int, int>> edges;
    double stiffness = 1.0;
    double ridge = 1e-9;
};

struct FitSolveStats {
    double energy = 0;
    int iterations = 0;
    bool converged = true;
    std::string message;
};

double fitEnergy(const FitProblem& problem, const Eigen::VectorXd& U);

/// Reusable state across the rounds of one stage (sparsity pattern, symbolic factorisation).
class FitCache {
public:
    FitCache();
    ~FitCache();
    struct Impl;
    std::unique_ptr<Impl> impl;
};

/// Minimises `problem` with `solver`, starting from (and writing to) U (3·nodes).
/// \throws SolverError when the solver genuinely fails (non-finite, numerical breakdown), Cancelled.
FitSolveStats solveFit(const FitProblem& problem, Solver solver, Eigen::VectorXd& U, const Progress& progress = {},
                       FitCache* cache = nullptr);


}  // namespace rt
