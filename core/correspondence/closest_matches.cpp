#include "core/correspondence/closest_matches.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace rt {

namespace {

/// One part's closest point to a query vertex.
struct Candidate {
    int part;
    ClosestPointTree::Hit hit;
};

/// The closest point of each part within `reach` of `p` (the overall closest first).
std::vector<Candidate> candidatesNear(const ClosestPointTree& tree, const TriMesh& surface, const std::vector<int>& partOf,
                                      const Eigen::Vector3d& p, const ClosestPointTree::Hit& closest, double reach) {
    std::vector<Candidate> out{{partOf[surface.F(closest.point.face, 0)], closest}};
    const double limit = std::sqrt(closest.squaredDistance) + reach;
    for (int f : tree.facesNear(p, limit)) {
        const int part = partOf[surface.F(f, 0)];
        const Eigen::Vector3d a = surface.V.row(surface.F(f, 0)), b = surface.V.row(surface.F(f, 1)),
                              c = surface.V.row(surface.F(f, 2));
        ClosestPointTree::Hit h;
        h.point.face = f;
        h.point.bary = closestBarycentric(a, b, c, p);
        h.position = h.point.bary[0] * a + h.point.bary[1] * b + h.point.bary[2] * c;
        h.squaredDistance = (h.position - p).squaredNorm();
        if (!(std::sqrt(h.squaredDistance) <= limit)) continue;
        auto it = std::find_if(out.begin(), out.end(), [&](const Candidate& x) { return x.part == part; });
        if (it == out.end()) out.push_back({part, h});
        else if (it != out.begin() && h.squaredDistance < it->hit.squaredDistance) it->hit = h;
    }
    return out;
}

}  // namespace

std::vector<ClosestPointTree::Hit> closestMatches(const ClosestPointTree& tree, const TriMesh& surface,
                                                  const TriMesh& query, double tieDistance) {
    const int n = query.vertexCount();
    std::vector<ClosestPointTree::Hit> out(n);
    for (int v = 0; v < n; ++v) out[v] = tree.closest(query.V.row(v).transpose());
    std::vector<int> partOf, queryPartOf;
    if (tree.isEmpty() || connectedComponents(surface, partOf) < 2) return out;
    connectedComponents(query, queryPartOf);
    const double reach = tieDistance * boundingBoxDiagonal(surface.V);

    // Near-ties between parts; the vertices with one candidate part vote for their own part's partner.
    std::vector<std::pair<int, std::vector<Candidate>>> tied;
    std::map<std::pair<int, int>, int> votes;  // (query part, surface part) → vertices
    for (int v = 0; v < n; ++v) {
        std::vector<Candidate> c = candidatesNear(tree, surface, partOf, query.V.row(v).transpose(), out[v], reach);
        if (c.size() == 1) ++votes[{queryPartOf[v], c.front().part}];
        else tied.emplace_back(v, std::move(c));
    }
    if (tied.empty()) return out;

    const Eigen::MatrixX3d Ns = vertexNormals(surface), Nq = vertexNormals(query);
    // Normals that agree to this (cosine) are equal: coincident parts computed from faces of the same shape.
    const double sameAgreement = 1e-6;
    for (auto& [v, candidates] : tied) {
        std::vector<double> agreement;
        for (const Candidate& c : candidates) {
            Eigen::Vector3d ns = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k) ns += c.hit.point.bary[k] * Ns.row(surface.F(c.hit.point.face, k)).transpose();
            agreement.push_back(ns.norm() > 0 ? ns.normalized().dot(Nq.row(v)) : -1.0);
        }
        const double best = *std::max_element(agreement.begin(), agreement.end());
        int chosen = -1, chosenVotes = -1;
        for (size_t i = 0; i < candidates.size(); ++i) {
            if (agreement[i] < best - sameAgreement) continue;
            const auto it = votes.find({queryPartOf[v], candidates[i].part});
            const int count = it == votes.end() ? 0 : it->second;
            if (count > chosenVotes) chosen = static_cast<int>(i), chosenVotes = count;
        }
        out[v] = candidates[chosen].hit;
    }
    return out;
}

}  // namespace rt
