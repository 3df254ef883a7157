#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace rt {

/// Nearest neighbours among a few thousand points that move between queries (the pose fit's posed source
/// samples): a uniform grid of cell size `cell` over the points' bounding box (each cell's points in index
/// order, counted into one array), searched shell by shell. Holds a pointer to the points given to build();
/// they must outlive the queries.
class PointGrid {
public:
    void build(const std::vector<Eigen::Vector3d>& points, double cell) {
        m_points = &points;
        m_cell = cell;
        m_start.clear();
        m_items.clear();
        if (points.empty()) return;
        Eigen::Vector3d lo = points[0], hi = points[0];
        for (const Eigen::Vector3d& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        // A box of more cells than this (points spread far apart for their cell) gets larger cells: the
        // answers stay the nearest points, found in another order.
        constexpr double kMaxCells = 1 << 22;
        for (;;) {
            const Eigen::Vector3d n = ((hi - lo) / m_cell).array().floor() + 1.0;
            if (n.prod() <= kMaxCells) break;
            m_cell *= 2;
        }
        m_lo = lo;
        for (int a = 0; a < 3; ++a) m_dims[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / m_cell)) + 1;
        const size_t cells = static_cast<size_t>(m_dims[0]) * m_dims[1] * m_dims[2];
        m_start.assign(cells + 1, 0);
        std::vector<int> cellOfPoint(points.size());
        for (size_t i = 0; i < points.size(); ++i) {
            const Eigen::Vector3i c = cellOf(points[i]);
            cellOfPoint[i] = index(c[0], c[1], c[2]);
            ++m_start[cellOfPoint[i] + 1];
        }
        for (size_t c = 0; c < cells; ++c) m_start[c + 1] += m_start[c];
        m_items.resize(points.size());
        std::vector<int> fill(m_start.begin(), m_start.end() - 1);
        for (size_t i = 0; i < points.size(); ++i) m_items[fill[cellOfPoint[i]]++] = static_cast<int>(i);
    }
    /// Index of the nearest point within `maxDistance`, or -1. Searches shell after shell of cells and stops
    /// once no nearer point can lie further out.
    int nearest(const Eigen::Vector3d& p, double maxDistance) const {
        if (m_items.empty()) return -1;
        const Eigen::Vector3i c = cellOf(p);
        const int rings = static_cast<int>(std::ceil(maxDistance / m_cell));
        int best = -1;
        double bd = maxDistance * maxDistance;
        for (int r = 0; r <= rings; ++r) {
            for (int dx = -r; dx <= r; ++dx) {
                const int x = c[0] + dx;
                if (x < 0 || x >= m_dims[0]) continue;
                for (int dy = -r; dy <= r; ++dy) {
                    const int y = c[1] + dy;
                    if (y < 0 || y >= m_dims[1]) continue;
                    const bool face = std::abs(dx) == r || std::abs(dy) == r;
                    // On the shell: every z when x or y is on it, else only its two ends.
                    for (int dz = -r; dz <= r; dz += face || r == 0 ? 1 : 2 * r) {
                        const int z = c[2] + dz;
                        if (z < 0 || z >= m_dims[2]) continue;
                        const int cell = index(x, y, z);
                        for (int k = m_start[cell]; k < m_start[cell + 1]; ++k) {
                            const int i = m_items[k];
                            const double d = ((*m_points)[i] - p).squaredNorm();
                            if (d < bd) bd = d, best = i;
                        }
                    }
                }
            }
            // Every point in shell r + 1 or beyond is at least r·cell away.
            if (best >= 0 && bd <= (r * m_cell) * (r * m_cell)) break;
        }
        return best;
    }

private:
    Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
        Eigen::Vector3i c;
        for (int a = 0; a < 3; ++a) {
            // Outside the box (a query) the cell index runs on past it; the shells skip the missing cells.
            const double f = std::floor((p[a] - m_lo[a]) / m_cell);
            c[a] = static_cast<int>(std::clamp(f, -1e8, 1e8));
        }
        return c;
    }
    int index(int x, int y, int z) const { return (z * m_dims[1] + y) * m_dims[0] + x; }
    const std::vector<Eigen::Vector3d>* m_points = nullptr;
    double m_cell = 1;
    Eigen::Vector3d m_lo = Eigen::Vector3d::Zero();
    int m_dims[3] = {0, 0, 0};
    std::vector<int> m_start, m_items;
};

}  // namespace rt
