#include "core/markers/candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <random>

#include "core/error.h"

namespace rt {
namespace {

// Compressed edge graph with Euclidean edge lengths.
struct EdgeGraph {
    std::vector<int> start;  // #V+1
    std::vector<int> to;
    std::vector<double> length;
};

EdgeGraph buildGraph(const TriMesh& mesh) {
    const auto adj = vertexAdjacency(mesh);
    EdgeGraph g;
    g.start.resize(adj.size() + 1, 0);
    for (size_t v = 0; v < adj.size(); ++v) g.start[v + 1] = g.start[v] + static_cast<int>(adj[v].size());
    g.to.reserve(g.start.back());
    g.length.reserve(g.start.back());
    for (size_t v = 0; v < adj.size(); ++v)
        for (int u : adj[v]) {
            g.to.push_back(u);
            g.length.push_back((mesh.V.row(v) - mesh.V.row(u)).norm());
        }
    return g;
}

// Heads per component: proportional to area (largest remainder), at least one per component with
// area while heads last, never more than the component's vertex count.
std::vector<int> headQuota(int k, const std::vector<double>& area, const std::vector<int>& size) {
    const int n = static_cast<int>(area.size());
    std::vector<int> quota(n, 0);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return area[a] != area[b] ? area[a] > area[b] : a < b; });
    int left = k;
    for (int c : order)
        if (left > 0 && size[c] > 0) {
            quota[c] = 1;
            --left;
        }
    double total = 0;
    for (int c = 0; c < n; ++c)
        if (quota[c] > 0) total += area[c];
    while (left > 0) {
        // Give the next head to the component furthest below its share.
        int best = -1;
        double bestDeficit = -std::numeric_limits<double>::infinity();
        for (int c : order) {
            if (quota[c] == 0 || quota[c] >= size[c]) continue;
            const double share = total > 0 ? k * area[c] / total : 1.0;
            const double deficit = (share - quota[c]) / std::max(share, 1e-300);
            if (deficit > bestDeficit) {
                bestDeficit = deficit;
                best = c;
            }
        }
        if (best < 0) break;
        ++quota[best];
        --left;
    }
    return quota;
}

// The connected components of a mesh and how many heads each gets.
struct Components {
    std::vector<int> comp;  // #V: component of each vertex
    int count = 0;
    std::vector<double> weight;  // area, or vertex count when no component has area
    std::vector<int> size;       // vertices
    std::vector<int> quota;      // heads still to place
    std::vector<std::vector<int>> verticesOf;
};

Components componentsWithQuota(const TriMesh& mesh, int k) {
    Components cs;
    const int nv = mesh.vertexCount();
    cs.count = connectedComponents(mesh, cs.comp);
    const int nc = cs.count;
    std::vector<double> area(nc, 0.0);
    cs.size.assign(nc, 0);
    const Eigen::VectorXd A = faceAreas(mesh);
    for (int f = 0; f < mesh.faceCount(); ++f) area[cs.comp[mesh.F(f, 0)]] += A[f];
    for (int v = 0; v < nv; ++v) ++cs.size[cs.comp[v]];
    // Components without area (isolated vertices, fully degenerate pieces) only get heads when
    // there is nothing else.
    bool anyArea = false;
    for (double a : area) anyArea = anyArea || a > 0;
    cs.weight = area;
    if (!anyArea)
        for (int c = 0; c < nc; ++c) cs.weight[c] = cs.size[c];
    std::vector<int> eligible = cs.size;
    for (int c = 0; c < nc; ++c)
        if (cs.weight[c] <= 0) eligible[c] = 0;
    cs.quota = headQuota(k, cs.weight, eligible);
    cs.verticesOf.resize(nc);
    for (int v = 0; v < nv; ++v) cs.verticesOf[cs.comp[v]].push_back(v);
    return cs;
}

// Places heads one by one, keeping each vertex's distance to the nearest head (geodesic along the edges, or
// Euclidean within its component) and that head's cluster in `result`; a head uses up its component's quota.
class HeadPlacer {
public:
    HeadPlacer(const TriMesh& mesh, bool geodesic, Components& cs, CandidateResult& result)
        : m_mesh(mesh), m_geodesic(geodesic), m_cs(cs), m_result(result),
          m_dist(mesh.vertexCount(), std::numeric_limits<double>::infinity()) {
        result.clusterOf.assign(mesh.vertexCount(), -1);
        if (geodesic) m_graph = buildGraph(mesh);
    }
    const std::vector<double>& dist() const { return m_dist; }

    void add(int h) {
        const int id = static_cast<int>(m_result.heads.size());
        m_result.heads.push_back(h);
        --m_cs.quota[m_cs.comp[h]];
        m_dist[h] = 0;
        m_result.clusterOf[h] = id;
        if (m_geodesic) {
            // Incremental Dijkstra: only vertices that get closer to the new head are touched.
            m_heap.emplace(0.0, h);
            while (!m_heap.empty()) {
                const auto [d, v] = m_heap.top();
                m_heap.pop();
                if (d > m_dist[v]) continue;
                for (int e = m_graph.start[v]; e < m_graph.start[v + 1]; ++e) {
                    const int u = m_graph.to[e];
                    const double nd = d + m_graph.length[e];
                    if (nd < m_dist[u]) {
                        m_dist[u] = nd;
                        m_result.clusterOf[u] = id;
                        m_heap.emplace(nd, u);
                    }
                }
            }
        } else {
            const Eigen::RowVector3d p = m_mesh.V.row(h);
            for (int v : m_cs.verticesOf[m_cs.comp[h]]) {
                const double d = (m_mesh.V.row(v) - p).norm();
                if (d < m_dist[v]) {
                    m_dist[v] = d;
                    m_result.clusterOf[v] = id;
                }
            }
        }
    }

private:
    using Item = std::pair<double, int>;
    const TriMesh& m_mesh;
    const bool m_geodesic;
    Components& m_cs;
    CandidateResult& m_result;
    std::vector<double> m_dist;
    EdgeGraph m_graph;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> m_heap;
};

// Vertices of components without heads: nearest head in space (not counted in the radius); the others set
// the coverage radius.
void finishClusters(const TriMesh& mesh, const std::vector<double>& dist, CandidateResult& result) {
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        if (result.clusterOf[v] >= 0) {
            result.coverageRadius = std::max(result.coverageRadius, dist[v]);
            continue;
        }
        double bestD = std::numeric_limits<double>::infinity();
        for (size_t h = 0; h < result.heads.size(); ++h) {
            const double d = (mesh.V.row(v) - mesh.V.row(result.heads[h])).squaredNorm();
            if (d < bestD) {
                bestD = d;
                result.clusterOf[v] = static_cast<int>(h);
            }
        }
    }
}

}  // namespace

CandidateResult computeCandidates(const TriMesh& mesh, const CandidateParams& params, const Progress& progress) {
    const int nv = mesh.vertexCount();
    CandidateResult result;
    if (nv == 0) throw InputError("<mesh>", "cannot place marker candidates on an empty mesh");
    if (params.count < 1) throw InputError("<mesh>", "candidate count must be at least 1");
    const int k = std::min(params.count, nv);
    Components cs = componentsWithQuota(mesh, k);
    HeadPlacer placer(mesh, params.geodesic, cs, result);
    const std::vector<double>& dist = placer.dist();

    // First head of each component: drawn from the seed (the largest component first).
    std::mt19937 rng(params.seed);
    std::vector<int> order(cs.count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cs.weight[a] > cs.weight[b]; });
    for (int c : order) {
        if (cs.quota[c] <= 0) continue;
        std::uniform_int_distribution<int> pick(0, cs.size[c] - 1);
        placer.add(cs.verticesOf[c][pick(rng)]);
        progress.update(double(result.heads.size()) / k, "marker candidates");
    }
    // Gonzalez: the next head is the vertex farthest from all heads, among components with quota left.
    while (static_cast<int>(result.heads.size()) < k) {
        int best = -1;
        double bestD = -1;
        for (int v = 0; v < nv; ++v)
            if (cs.quota[cs.comp[v]] > 0 && dist[v] > bestD) {
                bestD = dist[v];
                best = v;
            }
        if (best < 0 || bestD <= 0) break;  // every remaining vertex coincides with a head
        placer.add(best);
        if (result.heads.size() % 8 == 0) progress.update(double(result.heads.size()) / k, "marker candidates");
    }
    finishClusters(mesh, dist, result);
    progress.update(1.0, "marker candidates");
    return result;
}

}  // namespace rt
