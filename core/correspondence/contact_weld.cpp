#include "core/correspondence/contact_weld.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rt {

ContactWeld weldContacts(const TriMesh& mesh, double relTolerance) {
    ContactWeld out;
    const int n = mesh.vertexCount();
    const double tol = relTolerance * boundingBoxDiagonal(mesh.V);
    // Sweep in x order: only vertices within tol in x can be within tol (a few per vertex at this tolerance).
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return mesh.V(a, 0) < mesh.V(b, 0); });
    std::vector<int> first(n);  // the lowest index it is joined with
    std::iota(first.begin(), first.end(), 0);
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n && mesh.V(order[j], 0) - mesh.V(order[i], 0) <= tol; ++j) {
            const int a = std::min(order[i], order[j]), b = std::max(order[i], order[j]);
            if ((mesh.V.row(a) - mesh.V.row(b)).norm() <= tol) first[b] = std::min(first[b], first[a]);
        }
    out.joined.assign(n, -1);
    std::vector<int> firstOf;  // joined vertex → its first input vertex
    for (int v = 0; v < n; ++v) {
        if (first[v] == v) {
            out.joined[v] = static_cast<int>(firstOf.size());
            firstOf.push_back(v);
        } else {
            out.joined[v] = out.joined[first[v]];
        }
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
