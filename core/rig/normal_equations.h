#pragma once
/// Dense normal equations of a linearised least-squares energy, for the articulated pose fit
/// (core/rig/articulated_prefit.cpp): rows are gathered into a Jacobian, multiplied out at once and
/// solved with a Levenberg-Marquardt damping, some unknowns pinned.

#include <Eigen/Dense>
#include <cmath>
#include <utility>
#include <vector>

namespace rt {

/// Normal equations of the linearised energy over the unknowns: 7 for the similarity (rotation about the
/// centre, log-scale, translation), 3 per free joint's turn, 1 per bone length. Rows are gathered into a
/// dense Jacobian and multiplied out at once (a few thousand rows × about a hundred unknowns).
class NormalEquations {
public:
    NormalEquations(int unknowns, int rows) : m_n(unknowns) {
        m_J.setZero(rows, unknowns);
        m_r.setZero(rows);
    }
    /// One scalar residual r and its gradient as sparse (column, value) entries.
    void add(double weight, double r, const std::vector<std::pair<int, double>>& row) {
        if (weight <= 0 || m_rows >= m_J.rows()) return;
        const double w = std::sqrt(weight);
        for (const auto& [a, va] : row) m_J(m_rows, a) += w * va;
        m_r[m_rows++] = w * r;
    }
    /// H = JᵀJ and g = Jᵀr of the rows added; then priors go straight into H and g.
    void finish() {
        const auto J = m_J.topRows(m_rows);
        H.setZero(m_n, m_n);
        H.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
        H = H.selfadjointView<Eigen::Lower>();
        g = J.transpose() * m_r.head(m_rows);
    }
    /// (H + μ diag(H) + ε) δ = −g with the inactive unknowns pinned at 0.
    Eigen::VectorXd solve(const std::vector<bool>& active, double mu) const {
        Eigen::MatrixXd A = H;
        Eigen::VectorXd b = -g;
        for (int i = 0; i < m_n; ++i) {
            A(i, i) += 1e-12 + mu * A(i, i);
            if (!active[i]) {
                A.row(i).setZero();
                A.col(i).setZero();
                A(i, i) = 1;
                b[i] = 0;
            }
        }
        return A.ldlt().solve(b);
    }
    Eigen::MatrixXd H;
    Eigen::VectorXd g;

private:
    int m_n, m_rows = 0;
    Eigen::MatrixXd m_J;
    Eigen::VectorXd m_r;
};

}  // namespace rt
