#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace rt {

/// Nearest neighbours among a few thousand points that move between queries (the pose fit's posed source
/// samples): a uniform hash grid of cell size `cell`, searched shell by shell. Holds a pointer to the
/// points given to build(); they must outlive the queries.
class PointGrid {
public:
    void build(const std::vector<Eigen::Vector3d>& points, double cell) {
        m_points = &points;
        m_cell = cell;
        m_cells.clear();
        for (int i = 0; i < static_cast<int>(points.size()); ++i) m_cells[key(cellOf(points[i]))].push_back(i);
    }
    /// Index of the nearest point within `maxDistance`, or -1. Searches shell after shell of cells and stops
    /// once no nearer point can lie further out.
    int nearest(const Eigen::Vector3d& p, double maxDistance) const {
        const Eigen::Vector3i c = cellOf(p);
        const int rings = static_cast<int>(std::ceil(maxDistance / m_cell));
        int best = -1;
        double bd = maxDistance * maxDistance;
        for (int r = 0; r <= rings; ++r) {
            for (int dx = -r; dx <= r; ++dx)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dz = -r; dz <= r; ++dz) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // the shell only
                        const auto it = m_cells.find(key(c + Eigen::Vector3i(dx, dy, dz)));
                        if (it == m_cells.end()) continue;
                        for (int i : it->second) {
                            const double d = ((*m_points)[i] - p).squaredNorm();
                            if (d < bd) bd = d, best = i;
                        }
                    }
            // Every point in shell r + 1 or beyond is at least r·cell away.
            if (best >= 0 && bd <= (r * m_cell) * (r * m_cell)) break;
        }
        return best;
    }

private:
    Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
        return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / m_cell)), static_cast<int>(std::floor(p.y() / m_cell)),
                               static_cast<int>(std::floor(p.z() / m_cell)));
    }
    static long long key(const Eigen::Vector3i& c) {
        return (static_cast<long long>(c.x() & 0x1fffff) << 42) | (static_cast<long long>(c.y() & 0x1fffff) << 21) |
               static_cast<long long>(c.z() & 0x1fffff);
    }
    const std::vector<Eigen::Vector3d>* m_points = nullptr;
    double m_cell = 1;
    std::unordered_map<long long, std::vector<int>> m_cells;
};

}  // namespace rt
