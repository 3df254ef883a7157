#include "core/correspondence/contact_weld.h"

#include <array>
#include <cmath>
#include <map>

namespace rt {

ContactWeld weldContacts(const TriMesh& mesh, double relTolerance) {
    ContactWeld out;
    const int n = mesh.vertexCount();
    const double tol = relTolerance * boundingBoxDiagonal(mesh.V);
    const double cell = tol > 0 ? 2 * tol : 1.0;
    // Grid of cell 2 × tol: a vertex within tol lies in the same or a neighbouring cell.
    std::map<std::array<long long, 3>, std::vector<int>> grid;
    const auto key = [&](const Eigen::Vector3d& p) {
        return std::array<long long, 3>{static_cast<long long>(std::floor(p.x() / cell)),
                                        static_cast<long long>(std::floor(p.y() / cell)),
                                        static_cast<long long>(std::floor(p.z() / cell))};
    };
    out.joined.assign(n, -1);
    std::vector<int> firstOf;  // joined vertex → its first input vertex
    for (int v = 0; v < n; ++v) {
        const Eigen::Vector3d p = mesh.V.row(v).transpose();
        const auto k = key(p);
        int found = -1;
        for (long long dx = -1; dx <= 1 && found < 0; ++dx)
            for (long long dy = -1; dy <= 1 && found < 0; ++dy)
                for (long long dz = -1; dz <= 1 && found < 0; ++dz) {
                    const auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
                    if (it == grid.end()) continue;
                    for (int j : it->second)
                        if ((mesh.V.row(firstOf[j]).transpose() - p).norm() <= tol) {
                            found = j;
                            break;
                        }
                }
        if (found < 0) {
            found = static_cast<int>(firstOf.size());
            firstOf.push_back(v);
            grid[k].push_back(found);
        }
        out.joined[v] = found;
    }
    out.changed = static_cast<int>(firstOf.size()) < n;
    if (!out.changed) {
        out.mesh = mesh;
        return out;
    }
    out.mesh.V.resize(static_cast<Eigen::Index>(firstOf.size()), 3);
    for (size_t j = 0; j < firstOf.size(); ++j) out.mesh.V.row(static_cast<Eigen::Index>(j)) = mesh.V.row(firstOf[j]);
    std::vector<Eigen::Vector3i> faces;
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3i t(out.joined[mesh.F(f, 0)], out.joined[mesh.F(f, 1)], out.joined[mesh.F(f, 2)]);
        if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) faces.push_back(t);
    }
    out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
    return out;
}

}  // namespace rt
