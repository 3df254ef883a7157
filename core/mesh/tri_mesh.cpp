#include "core/mesh/tri_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace rt {

Eigen::AlignedBox3d boundingBox(const Eigen::MatrixX3d& V) {
    Eigen::AlignedBox3d box;
    for (Eigen::Index i = 0; i < V.rows(); ++i) box.extend(V.row(i).transpose());
    return box;
}

double boundingBoxDiagonal(const Eigen::MatrixX3d& V) {
    if (V.rows() == 0) return 0.0;
    return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

int nearestVertex(const Eigen::MatrixX3d& V, const Eigen::Vector3d& p) {
    int best = -1;
    double bestD = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
        const double d = (V.row(i).transpose() - p).squaredNorm();
        if (d < bestD) {
            bestD = d;
            best = static_cast<int>(i);
        }
    }
    return best;
}

Eigen::MatrixX3d vertexNormals(const TriMesh& mesh) {
    Eigen::MatrixX3d N = Eigen::MatrixX3d::Zero(mesh.V.rows(), 3);
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        const Eigen::Vector3d n = (b - a).cross(c - a);  // length = 2 * area: area weighting
        for (int k = 0; k < 3; ++k) N.row(mesh.F(f, k)) += n.transpose();
    }
    for (Eigen::Index i = 0; i < N.rows(); ++i) {
        const double len = N.row(i).norm();
        if (len > 0) N.row(i) /= len;
    }
    return N;
}

Eigen::VectorXd faceAreas(const TriMesh& mesh) {
    Eigen::VectorXd A(mesh.faceCount());
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        A[f] = 0.5 * (b - a).cross(c - a).norm();
    }
    return A;
}

Eigen::Vector3d evaluate(const TriMesh& mesh, const SurfacePoint& p) {
    const auto f = mesh.F.row(p.face);
    return p.bary[0] * mesh.V.row(f[0]).transpose() + p.bary[1] * mesh.V.row(f[1]).transpose() +
           p.bary[2] * mesh.V.row(f[2]).transpose();
}

Eigen::Vector3d interpolateAt(const TriMesh& mesh, const Eigen::MatrixX3d& perVertex, const SurfacePoint& p) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) v += p.bary[k] * perVertex.row(mesh.F(p.face, k)).transpose();
    return v;
}

std::vector<std::vector<int>> vertexAdjacency(const TriMesh& mesh) {
    std::vector<std::vector<int>> adj(mesh.vertexCount());
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
            if (a == b) continue;
            adj[a].push_back(b);
            adj[b].push_back(a);
        }
    for (auto& n : adj) {
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    return adj;
}

int connectedComponents(const TriMesh& mesh, std::vector<int>& comp) {
    const int n = mesh.vertexCount();
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 1; k < 3; ++k) {
            const int a = find(mesh.F(f, 0)), b = find(mesh.F(f, k));
            if (a != b) parent[a] = b;
        }
    comp.assign(n, -1);
    std::vector<int> idOfRoot(n, -1);
    int count = 0;
    for (int v = 0; v < n; ++v) {
        const int r = find(v);
        if (idOfRoot[r] < 0) idOfRoot[r] = count++;
        comp[v] = idOfRoot[r];
    }
    return count;
}

TriMesh subdivideMidpoint(const TriMesh& mesh, std::vector<std::pair<int, int>>* parents) {
    std::map<std::pair<int, int>, int> mid;
    std::vector<std::pair<int, int>> edges;
    const int n = mesh.vertexCount();
    auto midpoint = [&](int a, int b) {
        const auto key = std::minmax(a, b);
        const auto [it, inserted] = mid.emplace(key, n + static_cast<int>(edges.size()));
        if (inserted) edges.push_back(key);
        return it->second;
    };
    TriMesh out;
    out.F.resize(mesh.faceCount() * 4, 3);
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
        const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
        out.F.row(4 * f + 0) << a, ab, ca;
        out.F.row(4 * f + 1) << ab, b, bc;
        out.F.row(4 * f + 2) << ca, bc, c;
        out.F.row(4 * f + 3) << ab, bc, ca;
    }
    out.V.resize(n + static_cast<int>(edges.size()), 3);
    out.V.topRows(n) = mesh.V;
    for (size_t i = 0; i < edges.size(); ++i) out.V.row(n + i) = 0.5 * (mesh.V.row(edges[i].first) + mesh.V.row(edges[i].second));
    if (parents) *parents = std::move(edges);
    return out;
}

std::optional<Eigen::Vector3d> insideMidpoint(const TriMesh& mesh, const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& direction) {
    const double len = direction.norm();
    if (!(len > 0) || !origin.allFinite() || !direction.allFinite()) return std::nullopt;
    const Eigen::Vector3d d = direction / len;
    struct Hit {
        double t;
        int side;  ///< +1 entering (the face looks at the ray's origin), -1 leaving
    };
    std::vector<Hit> hits;  // Möller–Trumbore, both sides of every triangle
    constexpr double kEdge = 1e-12;  // barycentric slack: a ray along a shared edge hits both triangles
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
        const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.V.row(mesh.F(f, 1))) - a, e2 = Eigen::Vector3d(mesh.V.row(mesh.F(f, 2))) - a;
        const Eigen::Vector3d p = d.cross(e2);
        const double det = e1.dot(p);  // = -d · (e1 × e2)
        if (!(std::abs(det) > 1e-12 * e1.cross(e2).norm())) continue;  // degenerate, or seen edge-on
        const Eigen::Vector3d s = origin - a;
        const double u = s.dot(p) / det;
        if (u < -kEdge || u > 1 + kEdge) continue;
        const Eigen::Vector3d q = s.cross(e1);
        const double v = d.dot(q) / det;
        if (v < -kEdge || u + v > 1 + kEdge) continue;
        const double t = e2.dot(q) / det;
        if (t > 0 && std::isfinite(t)) hits.push_back({t, det > 0 ? 1 : -1});
    }
    if (hits.empty()) return std::nullopt;
    std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
    // A ray through an edge or a vertex hits the neighbouring triangles at the same depth: those count once.
    const double same = 1e-9 * std::max({1.0, hits.back().t, boundingBoxDiagonal(mesh.V)});
    std::vector<Hit> unique;
    for (const Hit& h : hits)
        if (unique.empty() || h.t > unique.back().t + same) unique.push_back(h);
    // Outward-facing triangles (consistent winding): walk in and out, and take the first stretch where the
    // ray is nested deepest (a leg inside a robe: the leg, not the gap between cloth and skin).
    int depth = 0, deepest = 0, from = -1;
    bool consistent = true;
    for (size_t i = 0; i < unique.size() && consistent; ++i) {
        depth += unique[i].side;
        if (depth < 0) consistent = false;
        if (depth > deepest) deepest = depth, from = static_cast<int>(i);
    }
    if (consistent && depth == 0 && from >= 0)
        return Eigen::Vector3d(origin + 0.5 * (unique[from].t + unique[from + 1].t) * d);
    // Otherwise (open or inconsistently wound meshes, a ray from inside): the first hit and the next one.
    if (unique.size() >= 2) return Eigen::Vector3d(origin + 0.5 * (unique[0].t + unique[1].t) * d);
    return Eigen::Vector3d(origin + unique[0].t * d);
}

}  // namespace rt
