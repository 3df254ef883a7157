#include "core/correspondence/fit_solver.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/error.h"

namespace rt {
namespace {

using SpMat = Eigen::SparseMatrix<double>;

// Normal equations A·U = b of the quadratic E(U) = UᵀAU − 2bᵀU + c.
struct Quadratic {
    SpMat A;
    Eigen::VectorXd b;
    double c = 0;
};

Eigen::Matrix3d termMatrix(const FitTerm& t) {
    return t.wPlane * t.normal * t.normal.transpose() + t.wPoint * Eigen::Matrix3d::Identity();
}

}  // namespace

// Block sparsity pattern of A (3×3 blocks per node pair), values refilled every round.
struct FitCache::Impl {
    int nodes = -1;
    std::vector<int> colStart;  // per block column b: range in rowNode/blockBase
    std::vector<int> rowNode;
    std::vector<std::array<int, 3>> blockBase;  // value index of row 3a in columns 3b, 3b+1, 3b+2
    Quadratic q;
    Eigen::SimplicialLDLT<SpMat> ldlt;
    bool analyzed = false;

    int find(int a, int b) const {
        const auto first = rowNode.begin() + colStart[b], last = rowNode.begin() + colStart[b + 1];
        const auto it = std::lower_bound(first, last, a);
        return it != last && *it == a ? static_cast<int>(it - rowNode.begin()) : -1;
    }

    void buildPattern(const FitProblem& p) {
        nodes = p.nodes;
        analyzed = false;
        std::vector<std::vector<int>> rows(p.nodes);
        for (int a = 0; a < p.nodes; ++a) rows[a].push_back(a);
        for (const FitTerm& t : p.terms)
            for (int a = 0; a < t.count; ++a)
                for (int b = 0; b < t.count; ++b) rows[t.node[b]].push_back(t.node[a]);
        for (const auto& [a, b] : p.edges) {
            rows[b].push_back(a);
            rows[a].push_back(b);
        }
        colStart.assign(p.nodes + 1, 0);
        rowNode.clear();
        for (int b = 0; b < p.nodes; ++b) {
            auto& r = rows[b];
            std::sort(r.begin(), r.end());
            r.erase(std::unique(r.begin(), r.end()), r.end());
            rowNode.insert(rowNode.end(), r.begin(), r.end());
            colStart[b + 1] = static_cast<int>(rowNode.size());
        }
        const int n = 3 * p.nodes;
        SpMat& A = q.A;
        A.resize(n, n);
        A.reserve(Eigen::VectorXi::Constant(n, 0));
        std::vector<int> outer(n + 1, 0);
        for (int b = 0; b < p.nodes; ++b)
            for (int j = 0; j < 3; ++j) outer[3 * b + j + 1] = outer[3 * b + j] + 3 * (colStart[b + 1] - colStart[b]);
        std::vector<int> inner(outer[n]);
        blockBase.assign(rowNode.size(), {0, 0, 0});
        for (int b = 0; b < p.nodes; ++b)
            for (int j = 0; j < 3; ++j) {
                int at = outer[3 * b + j];
                for (int k = colStart[b]; k < colStart[b + 1]; ++k) {
                    blockBase[k][j] = at;
                    for (int i = 0; i < 3; ++i) inner[at++] = 3 * rowNode[k] + i;
                }
            }
        A = Eigen::Map<const SpMat>(n, n, outer[n], outer.data(), inner.data(), std::vector<double>(outer[n], 0.0).data());
        A.makeCompressed();
    }

    bool covers(const FitProblem& p) const {
        if (nodes != p.nodes) return false;
        for (const FitTerm& t : p.terms)
            for (int a = 0; a < t.count; ++a)
                for (int b = 0; b < t.count; ++b)
                    if (find(t.node[a], t.node[b]) < 0) return false;
        return true;
    }

    void fill(const FitProblem& p) {
        if (!covers(p)) buildPattern(p);
        double* val = q.A.valuePtr();
        std::fill(val, val + q.A.nonZeros(), 0.0);
        q.b = Eigen::VectorXd::Zero(3 * p.nodes);
        q.c = 0;
        auto add = [&](int a, int b, const Eigen::Matrix3d& M) {
            const int k = find(a, b);
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) val[blockBase[k][j] + i] += M(i, j);
        };
        for (const FitTerm& t : p.terms) {
            const Eigen::Matrix3d P = termMatrix(t);
            const Eigen::Vector3d Po = P * t.offset;
            q.c += t.offset.dot(Po);
            for (int a = 0; a < t.count; ++a) {
                q.b.segment<3>(3 * t.node[a]) -= t.weight[a] * Po;
                for (int b = 0; b < t.count; ++b) add(t.node[a], t.node[b], t.weight[a] * t.weight[b] * P);
            }
        }
        const Eigen::Matrix3d S = p.stiffness * Eigen::Matrix3d::Identity();
        for (const auto& [a, b] : p.edges) {
            add(a, a, S);
            add(b, b, S);
            add(a, b, -S);
            add(b, a, -S);
        }
        const Eigen::Matrix3d Rg = p.ridge * Eigen::Matrix3d::Identity();
        for (int a = 0; a < p.nodes; ++a) add(a, a, Rg);
    }
};

FitCache::FitCache() : impl(std::make_unique<Impl>()) {}
FitCache::~FitCache() = default;

namespace {

void checkFinite(const Eigen::VectorXd& U, Solver s) {
    if (!U.allFinite()) throw SolverError(std::string("correspondence fitting (") + solverName(s) + ") produced non-finite values");
}

// ---- first-order solvers (Ceres GradientProblemSolver), Jacobi-preconditioned: U = D^{-1/2} z ----
class QuadraticFunction : public ceres::FirstOrderFunction {
public:
    QuadraticFunction(const Quadratic& q, const Eigen::VectorXd& scale) : m_q(q), m_s(scale) {}
    bool Evaluate(const double* z, double* cost, double* gradient) const override {
        const Eigen::Map<const Eigen::VectorXd> zz(z, m_s.size());
        const Eigen::VectorXd u = m_s.cwiseProduct(zz);
        const Eigen::VectorXd Au = m_q.A * u;
        cost[0] = u.dot(Au) - 2 * m_q.b.dot(u) + m_q.c;
        if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, m_s.size()) = 2 * m_s.cwiseProduct(Au - m_q.b);
        return std::isfinite(cost[0]);
    }
    int NumParameters() const override { return static_cast<int>(m_s.size()); }

private:
    const Quadratic& m_q;
    const Eigen::VectorXd& m_s;
};

class CancelCallback : public ceres::IterationCallback {
public:
    explicit CancelCallback(const Progress& p) : m_p(p) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
        return m_p.isCancelled() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
    }

private:
    const Progress& m_p;
};

FitSolveStats solveFirstOrder(const FitProblem& p, Solver solver, Eigen::VectorXd& U, const Progress& progress,
                              FitCache::Impl& cache) {
    cache.fill(p);
    const Quadratic& q = cache.q;
    Eigen::VectorXd scale(q.A.rows());
    const Eigen::VectorXd d = q.A.diagonal();
    for (Eigen::Index i = 0; i < d.size(); ++i) scale[i] = d[i] > 0 ? 1.0 / std::sqrt(d[i]) : 1.0;
    Eigen::VectorXd z = U.cwiseQuotient(scale);
    ceres::GradientProblem problem(new QuadraticFunction(q, scale));
    ceres::GradientProblemSolver::Options options;
    options.line_search_direction_type =
        solver == Solver::LBFGS ? ceres::LBFGS : ceres::NONLINEAR_CONJUGATE_GRADIENT;
    if (solver == Solver::ConjugateGradient) {
        options.nonlinear_conjugate_gradient_type = ceres::POLAK_RIBIERE;
        options.line_search_type = ceres::WOLFE;
    }
    options.max_num_iterations = 3000;
    options.function_tolerance = 1e-13;
    options.gradient_tolerance = 1e-12 * std::max(1.0, q.b.lpNorm<Eigen::Infinity>());
    options.parameter_tolerance = 1e-12;
    options.logging_type = ceres::SILENT;
    CancelCallback cb(progress);
    options.callbacks.push_back(&cb);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, z.data(), &summary);
    progress.checkCancelled();
    FitSolveStats st;
    st.iterations = static_cast<int>(summary.iterations.size());
    st.message = summary.message;
    if (summary.termination_type == ceres::FAILURE && !std::isfinite(summary.final_cost))
        throw SolverError(std::string("correspondence fitting (") + solverName(solver) + ") failed: " + summary.message);
    st.converged = summary.termination_type == ceres::CONVERGENCE;
    U = scale.cwiseProduct(z);
    checkFinite(U, solver);
    st.energy = fitEnergy(p, U);
    return st;
}

// ---- Levenberg-Marquardt on the residuals (Ceres Problem) ----
class TermCost : public ceres::CostFunction {
public:
    explicit TermCost(const FitTerm& t) : m_t(t), m_sp(std::sqrt(t.wPlane)), m_sq(std::sqrt(t.wPoint)) {
        set_num_residuals(4);
        for (int a = 0; a < t.count; ++a) mutable_parameter_block_sizes()->push_back(3);
    }
    bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
        Eigen::Vector3d r = m_t.offset;
        for (int a = 0; a < m_t.count; ++a) r += m_t.weight[a] * Eigen::Map<const Eigen::Vector3d>(params[a]);
        residuals[0] = m_sp * m_t.normal.dot(r);
        for (int k = 0; k < 3; ++k) residuals[1 + k] = m_sq * r[k];
        if (jacobians)
            for (int a = 0; a < m_t.count; ++a) {
                if (!jacobians[a]) continue;
                Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> J(jacobians[a]);
                J.row(0) = m_sp * m_t.weight[a] * m_t.normal.transpose();
                J.bottomRows<3>() = m_sq * m_t.weight[a] * Eigen::Matrix3d::Identity();
            }
        return true;
    }

private:
    const FitTerm& m_t;
    double m_sp, m_sq;
};

class EdgeCost : public ceres::SizedCostFunction<3, 3, 3> {
public:
    explicit EdgeCost(double w) : m_w(std::sqrt(w)) {}
    bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
        for (int k = 0; k < 3; ++k) residuals[k] = m_w * (params[0][k] - params[1][k]);
        if (jacobians) {
            for (int s = 0; s < 2; ++s)
                if (jacobians[s]) {
                    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[s]);
                    J = (s == 0 ? m_w : -m_w) * Eigen::Matrix3d::Identity();
                }
        }
        return true;
    }

private:
    double m_w;
};

class RidgeCost : public ceres::SizedCostFunction<3, 3> {
public:
    explicit RidgeCost(double w) : m_w(std::sqrt(w)) {}
    bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
        for (int k = 0; k < 3; ++k) residuals[k] = m_w * params[0][k];
        if (jacobians && jacobians[0]) {
            Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
            J = m_w * Eigen::Matrix3d::Identity();
        }
        return true;
    }

private:
    double m_w;
};

FitSolveStats solveLM(const FitProblem& p, Eigen::VectorXd& U, const Progress& progress) {
    // Ceres aborts on misuse: validate every block before handing it over.
    if (U.size() != 3 * p.nodes || p.nodes <= 0) throw SolverError("correspondence fitting (LM): bad problem size");
    for (const FitTerm& t : p.terms) {
        if (t.count < 1 || t.count > 4) throw SolverError("correspondence fitting (LM): bad term");
        for (int a = 0; a < t.count; ++a) {
            if (t.node[a] < 0 || t.node[a] >= p.nodes) throw SolverError("correspondence fitting (LM): bad node");
            for (int b = 0; b < a; ++b)
                if (t.node[a] == t.node[b]) throw SolverError("correspondence fitting (LM): repeated node in a term");
        }
    }
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (int i = 0; i < p.nodes; ++i) problem.AddParameterBlock(U.data() + 3 * i, 3);
    std::vector<double*> blocks;
    for (const FitTerm& t : p.terms) {
        if (t.wPlane <= 0 && t.wPoint <= 0) continue;
        blocks.clear();
        for (int a = 0; a < t.count; ++a) blocks.push_back(U.data() + 3 * t.node[a]);
        problem.AddResidualBlock(new TermCost(t), nullptr, blocks);
    }
    for (const auto& [a, b] : p.edges)
        if (a != b && a >= 0 && b >= 0 && a < p.nodes && b < p.nodes)
            problem.AddResidualBlock(new EdgeCost(p.stiffness), nullptr, U.data() + 3 * a, U.data() + 3 * b);
    for (int i = 0; i < p.nodes; ++i) problem.AddResidualBlock(new RidgeCost(p.ridge), nullptr, U.data() + 3 * i);

    ceres::Solver::Options options;
    options.minimizer_type = ceres::TRUST_REGION;
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
        options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
        options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
        options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
        options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    } else {
        options.linear_solver_type = ceres::CGNR;
    }
    options.initial_trust_region_radius = 1e8;
    options.max_num_iterations = 50;
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = 1e-14;
    options.parameter_tolerance = 1e-12;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    CancelCallback cb(progress);
    options.callbacks.push_back(&cb);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    progress.checkCancelled();
    if (summary.termination_type == ceres::FAILURE)
        throw SolverError("correspondence fitting (Levenberg-Marquardt) failed: " + summary.message);
    checkFinite(U, Solver::LevenbergMarquardt);
    FitSolveStats st;
    st.iterations = static_cast<int>(summary.iterations.size());
    st.converged = summary.termination_type == ceres::CONVERGENCE;
    st.message = summary.message;
    st.energy = fitEnergy(p, U);
    return st;
}

}  // namespace

double fitEnergy(const FitProblem& p, const Eigen::VectorXd& U) {
    double e = 0;
    for (const FitTerm& t : p.terms) {
        Eigen::Vector3d r = t.offset;
        for (int a = 0; a < t.count; ++a) r += t.weight[a] * U.segment<3>(3 * t.node[a]);
        e += t.wPlane * std::pow(t.normal.dot(r), 2) + t.wPoint * r.squaredNorm();
    }
    for (const auto& [a, b] : p.edges) e += p.stiffness * (U.segment<3>(3 * a) - U.segment<3>(3 * b)).squaredNorm();
    return e + p.ridge * U.squaredNorm();
}

FitSolveStats solveFit(const FitProblem& p, Solver solver, Eigen::VectorXd& U, const Progress& progress,
                       FitCache* cache) {
    FitCache local;
    FitCache::Impl& c = cache ? *cache->impl : *local.impl;
    // Ceres logs every nonlinear-CG restart through glog; those are expected here, not warnings for the user.
    if (FLAGS_minloglevel < google::GLOG_ERROR) FLAGS_minloglevel = google::GLOG_ERROR;
    if (U.size() != 3 * p.nodes) U = Eigen::VectorXd::Zero(3 * p.nodes);
    if (p.nodes == 0) return {};
    switch (solver) {
        case Solver::Cholesky: {
            c.fill(p);
            if (!c.analyzed) {
                c.ldlt.analyzePattern(c.q.A);
                c.analyzed = true;
            }
            c.ldlt.factorize(c.q.A);
            if (c.ldlt.info() != Eigen::Success) throw SolverError("correspondence fitting (cholesky): factorisation failed");
            U = c.ldlt.solve(c.q.b);
            if (c.ldlt.info() != Eigen::Success) throw SolverError("correspondence fitting (cholesky): solve failed");
            checkFinite(U, solver);
            FitSolveStats st;
            st.iterations = 1;
            st.energy = fitEnergy(p, U);
            return st;
        }
        case Solver::LBFGS:
        case Solver::ConjugateGradient: return solveFirstOrder(p, solver, U, progress, c);
        case Solver::LevenbergMarquardt: return solveLM(p, U, progress);
    }
    return {};
}

}  // namespace rt
