#pragma once
/// Normal equations of a linearised least-squares energy, for the articulated pose fit
/// (core/rig/articulated_prefit.cpp): sparse rows added into H = JᵀJ and g = Jᵀr, solved with a
/// Levenberg-Marquardt damping, some unknowns pinned.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace rt {

/// Normal equations of the linearised energy over the unknowns: 7 for the similarity (rotation about the
/// centre, log-scale, translation), 3 per free joint's turn, 1 per bone length. Each row touches the
/// similarity and the turns of its vertex's chain only (a few dozen of about a hundred unknowns), so it is
/// added to H and g as the sparse row it is: a tenth of the work of multiplying out the dense Jacobian.
class NormalEquations {
public:
    explicit NormalEquations(int unknowns) : m_n(unknowns) {
        H.setZero(unknowns, unknowns);
        g.setZero(unknowns);
    }
    /// One scalar residual r and its gradient as sparse (column, value) entries (a column may repeat: its
    /// values add up).
    void add(double weight, double r, const std::vector<std::pair<int, double>>& row) {
        if (weight <= 0) return;
        m_row = row;
        std::sort(m_row.begin(), m_row.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        size_t n = 0;  // merged: one entry per column
        for (size_t i = 0; i < m_row.size(); ++i) {
            if (n > 0 && m_row[n - 1].first == m_row[i].first) m_row[n - 1].second += m_row[i].second;
            else m_row[n++] = m_row[i];
        }
        for (size_t i = 0; i < n; ++i) {
            const auto [a, va] = m_row[i];
            const double wa = weight * va;
            g[a] += wa * r;
            double* column = &H(0, a);
            for (size_t k = 0; k <= i; ++k) column[m_row[k].first] += wa * m_row[k].second;  // the upper triangle
        }
    }
    /// H = JᵀJ and g = Jᵀr of the rows added; then priors go straight into H and g.
    void finish() { H.triangularView<Eigen::StrictlyLower>() = H.transpose(); }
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
    int m_n;
    std::vector<std::pair<int, double>> m_row;  // add's sorted copy
};

}  // namespace rt
