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

}  // namespace

CandidateResult computeCandidates(const TriMesh& mesh, const CandidateParams& params, const Progress& progress) {
    const int nv = mesh.vertexCount();
    CandidateResult result;
    if (nv == 0) throw InputError("<mesh>", "cannot place marker candidates on an empty mesh");
    if (params.count < 1) throw InputError("<mesh>", "candidate count must be at least 1");
    const int k = std::min(params.count, nv);

    std::vector<int> comp;
    const int nc = connectedComponents(mesh, comp);
    std::vector<double> area(nc, 0.0);
    std::vector<int> size(nc, 0);
    const Eigen::VectorXd A = faceAreas(mesh);
    for (int f = 0; f < mesh.faceCount(); ++f) area[comp[mesh.F(f, 0)]] += A[f];
    for (int v = 0; v < nv; ++v) ++size[comp[v]];
    // Components without area (isolated vertices, fully degenerate pieces) only get heads when
    // there is nothing else.
    bool anyArea = false;
    for (double a : area) anyArea = anyArea || a > 0;
    std::vector<double> weight = area;
    if (!anyArea)
        for (int c = 0; c < nc; ++c) weight[c] = size[c];
    std::vector<int> eligible = size;
    for (int c = 0; c < nc; ++c)
        if (weight[c] <= 0) eligible[c] = 0;
    std::vector<int> quota = headQuota(k, weight, eligible);

    std::vector<std::vector<int>> verticesOf(nc);
    for (int v = 0; v < nv; ++v) verticesOf[comp[v]].push_back(v);

    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> dist(nv, inf);
    result.clusterOf.assign(nv, -1);
    EdgeGraph graph;
    if (params.geodesic) graph = buildGraph(mesh);

    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    auto addHead = [&](int h) {
        const int id = static_cast<int>(result.heads.size());
        result.heads.push_back(h);
        --quota[comp[h]];
        dist[h] = 0;
        result.clusterOf[h] = id;
        if (params.geodesic) {
            // Incremental Dijkstra: only vertices that get closer to the new head are touched.
            heap.emplace(0.0, h);
            while (!heap.empty()) {
                const auto [d, v] = heap.top();
                heap.pop();
                if (d > dist[v]) continue;
                for (int e = graph.start[v]; e < graph.start[v + 1]; ++e) {
                    const int u = graph.to[e];
                    const double nd = d + graph.length[e];
                    if (nd < dist[u]) {
                        dist[u] = nd;
                        result.clusterOf[u] = id;
                        heap.emplace(nd, u);
                    }
                }
            }
        } else {
            const Eigen::RowVector3d p = mesh.V.row(h);
            for (int v : verticesOf[comp[h]]) {
                const double d = (mesh.V.row(v) - p).norm();
                if (d < dist[v]) {
                    dist[v] = d;
                    result.clusterOf[v] = id;
                }
            }
        }
    };

    // First head of each component: drawn from the seed (the largest component first).
    std::mt19937 rng(params.seed);
    std::vector<int> order(nc);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return weight[a] > weight[b]; });
    for (int c : order) {
        if (quota[c] <= 0) continue;
        std::uniform_int_distribution<int> pick(0, size[c] - 1);
        addHead(verticesOf[c][pick(rng)]);
        progress.update(double(result.heads.size()) / k, "marker candidates");
    }
    // Gonzalez: the next head is the vertex farthest from all heads, among components with quota left.
    while (static_cast<int>(result.heads.size()) < k) {
        int best = -1;
        double bestD = -1;
        for (int v = 0; v < nv; ++v)
            if (quota[comp[v]] > 0 && dist[v] > bestD) {
                bestD = dist[v];
                best = v;
            }
        if (best < 0 || bestD <= 0) break;  // every remaining vertex coincides with a head
        addHead(best);
        if (result.heads.size() % 8 == 0) progress.update(double(result.heads.size()) / k, "marker candidates");
    }

    // Vertices of components without heads: nearest head in space (not counted in the radius).
    for (int v = 0; v < nv; ++v) {
        if (result.clusterOf[v] >= 0) {
            result.coverageRadius = std::max(result.coverageRadius, dist[v]);
            continue;
        }
        double bestD = inf;
        for (size_t h = 0; h < result.heads.size(); ++h) {
            const double d = (mesh.V.row(v) - mesh.V.row(result.heads[h])).squaredNorm();
            if (d < bestD) {
                bestD = d;
                result.clusterOf[v] = static_cast<int>(h);
            }
        }
    }
    progress.update(1.0, "marker candidates");
    return result;
}

}  // namespace rt
