#include "core/correspondence/embedding.h"

#include <algorithm>
#include <cmath>

#include "core/correspondence/fairing.h"
#include "core/markers/candidates.h"

namespace rt {

Embedding buildEmbedding(const TriMesh& mesh, int maxNodes, int reducedNodes, const Progress& progress) {
    Embedding e;
    const int n = mesh.vertexCount();
    e.node.resize(n);
    e.weight.resize(n);
    e.count.assign(n, 1);
    if (n <= maxNodes) {
        e.nodes = n;
        for (int i = 0; i < n; ++i) {
            e.node[i] = {i, 0, 0, 0};
            e.weight[i] = {1, 0, 0, 0};
        }
        e.edges = uniqueEdges(mesh.F);
        return e;
    }
    CandidateParams cp;
    cp.count = std::max(1, std::min(reducedNodes, maxNodes));
    cp.geodesic = true;
    cp.seed = 1;
    const CandidateResult cr = computeCandidates(mesh, cp, progress);
    e.nodes = static_cast<int>(cr.heads.size());
    std::vector<std::pair<int, int>> ne;
    for (const auto& [a, b] : uniqueEdges(mesh.F)) {
        const int ca = cr.clusterOf[a], cb = cr.clusterOf[b];
        if (ca != cb) ne.emplace_back(std::min(ca, cb), std::max(ca, cb));
    }
    std::sort(ne.begin(), ne.end());
    ne.erase(std::unique(ne.begin(), ne.end()), ne.end());
    e.edges = ne;
    std::vector<std::vector<int>> nbr(e.nodes);
    for (const auto& [a, b] : ne) {
        nbr[a].push_back(b);
        nbr[b].push_back(a);
    }
    std::vector<std::pair<double, int>> cand;
    for (int v = 0; v < n; ++v) {
        const int c = cr.clusterOf[v];
        cand.clear();
        const Eigen::RowVector3d p = mesh.V.row(v);
        cand.emplace_back((mesh.V.row(cr.heads[c]) - p).norm(), c);
        for (int o : nbr[c]) cand.emplace_back((mesh.V.row(cr.heads[o]) - p).norm(), o);
        std::sort(cand.begin(), cand.end());
        const int k = std::min<int>(4, static_cast<int>(cand.size()));
        const double dmax = cand.size() > 4 ? cand[4].first : 1.5 * cand[k - 1].first + 1e-12;
        double sum = 0;
        e.count[v] = k;
        for (int a = 0; a < k; ++a) {
            e.node[v][a] = cand[a].second;
            e.weight[v][a] = std::pow(std::max(0.0, 1 - cand[a].first / std::max(dmax, 1e-300)), 2);
            sum += e.weight[v][a];
        }
        if (sum <= 0) {
            e.count[v] = 1;
            e.node[v] = {c, 0, 0, 0};
            e.weight[v] = {1, 0, 0, 0};
        } else {
            for (int a = 0; a < k; ++a) e.weight[v][a] /= sum;
        }
    }
    return e;
}

Eigen::MatrixX3d deformed(const Eigen::MatrixX3d& rest, const Embedding& e, const Eigen::VectorXd& U) {
    Eigen::MatrixX3d Y = rest;
    const int n = static_cast<int>(rest.rows());
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i)
        for (int a = 0; a < e.count[i]; ++a) Y.row(i) += e.weight[i][a] * U.segment<3>(3 * e.node[i][a]).transpose();
    return Y;
}

}  // namespace rt
