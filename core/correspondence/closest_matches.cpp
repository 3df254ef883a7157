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

/// The closest point of each part within `limit` of `p` (the overall closest first).
std::vector<Candidate> candidatesNear(const ClosestPointTree& tree, const TriMesh& surface,
                                      const std::vector<int>& partOf, const Eigen::Vector3d& p,
                                      const ClosestPointTree::Hit& closest, double limit) {
    std::vector<Candidate> out{{partOf[surface.F(closest.point.face, 0)], closest}};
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
        if (it == out.end())
            out.push_back({part, h});
        else if (it != out.begin() && h.squaredDistance < it->hit.squaredDistance)
            it->hit = h;
    }
    return out;
}

/// Cosine between the query normal `nq` and the surface's interpolated vertex normal at `sp` (-1: none).
double agreement(const TriMesh& surface, const Eigen::MatrixX3d& Ns, const SurfacePoint& sp,
                 const Eigen::Vector3d& nq) {
    const Eigen::Vector3d ns = interpolateAt(surface, Ns, sp);
    return ns.norm() > 0 ? ns.normalized().dot(nq) : -1.0;
}

/// The partner of each query part (of `queryParts`): the surface part more than half of its single-candidate
/// vertices (`votes`: (query part, surface part) → vertices) land on, else -1; and `typical`, the distance its
/// vertices on the partner match at (90th percentile of `out`'s distances, `partOfHit` the part of each hit).
std::vector<int> partnersOf(const std::map<std::pair<int, int>, int>& votes, int queryParts, const std::vector<int>& queryPartOf,
                            const std::vector<int>& partOfHit, const std::vector<ClosestPointTree::Hit>& out,
                            std::vector<double>& typical) {
    const int n = static_cast<int>(partOfHit.size());
    std::vector<int> partner(queryParts, -1);
    std::vector<int> total(queryParts, 0), most(queryParts, 0);
    for (const auto& [key, count] : votes) {
        total[key.first] += count;
        if (count > most[key.first]) most[key.first] = count, partner[key.first] = key.second;
    }
    std::vector<std::vector<double>> distances(queryParts);
    for (int v = 0; v < n; ++v)
        if (partner[queryPartOf[v]] == partOfHit[v])
            distances[queryPartOf[v]].push_back(std::sqrt(out[v].squaredDistance));
    typical.assign(queryParts, 0.0);
    for (int q = 0; q < queryParts; ++q) {
        if (2 * most[q] <= total[q] || distances[q].empty()) {
            partner[q] = -1;
            continue;
        }
        auto& d = distances[q];
        const auto k = d.begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(d.size() - 1));
        std::nth_element(d.begin(), k, d.end());
        typical[q] = *k;
    }
    return partner;
}


}  // namespace

std::vector<ClosestPointTree::Hit> closestMatches(const ClosestPointTree& tree, const TriMesh& surface,
                                                  const TriMesh& query, double tieDistance) {
    const int n = query.vertexCount();
    std::vector<ClosestPointTree::Hit> out = tree.closestAll(query.V);
    std::vector<int> partOf, queryPartOf;
    if (tree.isEmpty() || connectedComponents(surface, partOf) < 2) return out;
    const int queryParts = connectedComponents(query, queryPartOf);
    const double reach = tieDistance * boundingBoxDiagonal(surface.V);
    const Eigen::MatrixX3d Ns = vertexNormals(surface), Nq = vertexNormals(query);
    const auto agree = [&](int v, const SurfacePoint& sp) { return agreement(surface, Ns, sp, Nq.row(v).transpose()); };

    // Near-ties between parts; the vertices with one candidate part vote for their own part's partner.
    std::vector<std::pair<int, std::vector<Candidate>>> tied;
    std::map<std::pair<int, int>, int> votes;  // (query part, surface part) → vertices
    std::vector<int> partOfHit(n);
    std::vector<std::vector<Candidate>> near(n);
#pragma omp parallel for schedule(static)
    for (int v = 0; v < n; ++v)
        near[v] = candidatesNear(tree, surface, partOf, query.V.row(v).transpose(), out[v], std::sqrt(out[v].squaredDistance) + reach);
    for (int v = 0; v < n; ++v) {
        std::vector<Candidate> c = std::move(near[v]);
        partOfHit[v] = c.front().part;
        if (c.size() == 1)
            ++votes[{queryPartOf[v], c.front().part}];
        else
            tied.emplace_back(v, std::move(c));
    }

    // Normals that agree to this (cosine) are equal: coincident parts computed from faces of the same shape.
    const double sameAgreement = 1e-6;
    const auto voteOf = [&](int queryPart, int part) {
        const auto it = votes.find({queryPart, part});
        return it == votes.end() ? 0 : it->second;
    };
    for (auto& [v, candidates] : tied) {
        std::vector<double> a;
        for (const Candidate& c : candidates) a.push_back(agree(v, c.hit.point));
        const double best = *std::max_element(a.begin(), a.end());
        int chosen = -1, chosenVotes = -1;
        for (size_t i = 0; i < candidates.size(); ++i) {
            if (a[i] < best - sameAgreement) continue;
            const int count = voteOf(queryPartOf[v], candidates[i].part);
            if (count > chosenVotes) chosen = static_cast<int>(i), chosenVotes = count;
        }
        out[v] = candidates[chosen].hit;
        partOfHit[v] = candidates[chosen].part;
    }

    // A query part whose vertices land mostly (more than half) on one surface part stays on that partner where
    // it is nearly as close: within the distance the part's vertices typically match at (90th percentile),
    // and with a normal that agrees at least as well. Where the surfaces do not coincide (another
    // tessellation), a vertex at the contact is otherwise closer to the other part by the fit's error there.
    std::vector<double> typical;
    const std::vector<int> partner = partnersOf(votes, queryParts, queryPartOf, partOfHit, out, typical);
    for (int v = 0; v < n; ++v) {
        const int q = queryPartOf[v];
        if (partner[q] < 0 || partOfHit[v] == partner[q]) continue;
        const double limit = std::sqrt(out[v].squaredDistance) + std::max(reach, typical[q]);
        const std::vector<Candidate> c =
            candidatesNear(tree, surface, partOf, query.V.row(v).transpose(), out[v], limit);
        for (const Candidate& x : c)
            if (x.part == partner[q] && agree(v, x.hit.point) >= agree(v, out[v].point) - sameAgreement) {
                out[v] = x.hit;
                break;
            }
    }
    return out;
}

}  // namespace rt