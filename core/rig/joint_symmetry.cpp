#include "core/rig/joint_symmetry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/correspondence/closest_point.h"

namespace rt {

namespace {

struct Plane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    // The same expression as JointSymmetry::reflect (findWeightSymmetry's vertex mirrors depend on it).
    Eigen::Vector3d reflect(const Eigen::Vector3d& x) const { return x - 2 * (x - point).dot(normal) * normal; }
};

/// A matched subtree: joints matched in it (2 per pair, 1 on the plane) and the sum of error / tolerance.
struct Score {
    int matched = 0;
    double error = 0.0;
    Score& operator+=(const Score& o) {
        matched += o.matched;
        error += o.error;
        return *this;
    }
};

bool isBetter(const Score& a, const Score& b) {
    return a.matched != b.matched ? a.matched > b.matched : a.error < b.error;
}

/// One plane's pairing of the hierarchy: mirror per joint (-1: unmatched) and its totals.
struct Match {
    std::vector<int> mirror;
    int pairs = 0, onPlane = 0, matched = 0;
    double error = 0.0;        // sum over the matched joints of error / candidate tolerance
    double meanError = 0.0;    // of the matched joints, absolute
    double medianError = 0.0;  // of the matched joints, absolute
};

// Most pairs first (a plane through a flat skeleton has every joint on it and no pair), then most matched.
bool isBetter(const Match& a, const Match& b) {
    if (a.pairs != b.pairs) return a.pairs > b.pairs;
    if (a.matched != b.matched) return a.matched > b.matched;
    return a.error < b.error;
}

/// The mirror plane of a set of pairs: normal along their mean left − right difference (every pair oriented
/// like the first), through the mean of their midpoints. (This is the plane findWeightSymmetry always used.)
bool fitPlane(const std::vector<Eigen::Vector3d>& pos, const std::vector<int>& mirror, Plane& out) {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
    int pairs = 0;
    for (int j = 0; j < static_cast<int>(mirror.size()); ++j) {
        if (mirror[j] < 0 || mirror[j] == j) continue;
        const Eigen::Vector3d& a = pos[j];
        const Eigen::Vector3d& b = pos[mirror[j]];
        Eigen::Vector3d d = a - b;
        if (pairs > 0 && d.dot(axis) < 0) d = -d;
        axis += d;
        mid += 0.5 * (a + b);
        ++pairs;
    }
    if (pairs == 0 || !(axis.norm() > 0)) return false;
    out.normal = axis.normalized();
    out.point = mid / pairs;
    return true;
}

/// Matches the joint hierarchy under one mirror plane after another (memoised per plane).
class HierarchyMatcher {
public:
    HierarchyMatcher(const Skeleton& sk, const JointSymmetryParams& params) : m_params(params) {
        const int n = sk.jointCount();
        m_pos.resize(n);
        m_children.resize(n);
        m_bone.assign(n, 0.0);
        m_reference.assign(n, 0.0);
        Eigen::AlignedBox3d box;
        for (int j = 0; j < n; ++j) {
            m_pos[j] = sk.joints[j].globalBind.block<3, 1>(0, 3);
            box.extend(m_pos[j]);
        }
        for (int j = 0; j < n; ++j) {
            const int p = sk.joints[j].parent;
            if (p < 0 || p >= n) {
                m_roots.push_back(j);
                continue;
            }
            m_children[p].push_back(j);
            m_bone[j] = (m_pos[j] - m_pos[p]).norm();
            m_reference[j] = std::max(m_reference[j], m_bone[j]);
            m_reference[p] = std::max(m_reference[p], m_bone[j]);
        }
        m_depth.assign(n, 0);
        for (int j = 0; j < n; ++j) m_depth[j] = sk.depth(j);
        m_size = n > 0 ? box.diagonal().norm() : 0.0;
        // Typical spacing: the median distance from a joint to its nearest other one (coincident ones aside).
        std::vector<double> nearest;
        for (int a = 0; a < n; ++a) {
            double d = std::numeric_limits<double>::infinity();
            for (int b = 0; b < n; ++b) {
                const double ab = (m_pos[a] - m_pos[b]).norm();
                if (b != a && ab > params.minTolerance * m_size) d = std::min(d, ab);
            }
            if (std::isfinite(d)) nearest.push_back(d);
        }
        if (!nearest.empty()) {
            std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
            m_spacing = nearest[nearest.size() / 2];
        }
    }

    int jointCount() const { return static_cast<int>(m_pos.size()); }
    const std::vector<Eigen::Vector3d>& positions() const { return m_pos; }

    /// Candidate planes: between two joints of equal depth and similar bone length, near-duplicates dropped.
    std::vector<Plane> hypotheses() const {
        std::vector<Plane> out;
        const double slack = m_params.minTolerance * m_size;
        const double cosSame = std::cos(2.0 * M_PI / 180.0);
        // Shallow joints first (hips, clavicles: a skeleton's first pairs), at most kMaxPlanes planes.
        std::vector<int> order(jointCount());
        for (int j = 0; j < jointCount(); ++j) order[j] = j;
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return m_depth[a] < m_depth[b]; });
        const size_t kMaxPlanes = 400;
        for (size_t i = 0; i < order.size() && out.size() < kMaxPlanes; ++i)
            for (size_t k = i + 1; k < order.size() && out.size() < kMaxPlanes; ++k) {
                const int a = order[i], b = order[k];
                if (m_depth[a] != m_depth[b]) break;
                const Eigen::Vector3d d = m_pos[a] - m_pos[b];
                if (d.norm() <= slack) continue;  // coincident: no direction
                if (std::abs(m_bone[a] - m_bone[b]) > 0.25 * std::max(m_bone[a], m_bone[b]) + slack) continue;
                Plane p{d.normalized(), 0.5 * (m_pos[a] + m_pos[b])};
                const bool seen = std::any_of(out.begin(), out.end(), [&](const Plane& q) {
                    return std::abs(q.normal.dot(p.normal)) > cosSame &&
                           std::abs((p.point - q.point).dot(q.normal)) < slack;
                });
                if (!seen) out.push_back(p);
            }
        return out;
    }

    Match match(const Plane& plane) {
        m_plane = plane;
        m_memo.clear();
        Match out;
        out.mirror.assign(jointCount(), -1);
        matchChildren(m_roots, m_roots, true, &out.mirror);
        std::vector<double> errors;
        for (int j = 0; j < jointCount(); ++j) {
            const int m = out.mirror[j];
            if (m < 0) continue;
            ++out.matched;
            if (m == j) ++out.onPlane;
            if (m > j) ++out.pairs;
            out.error += error(j, m) / candidateTolerance(j, m);
            errors.push_back(error(j, m));
        }
        if (!errors.empty()) {
            for (double e : errors) out.meanError += e / errors.size();
            std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
            out.medianError = errors[errors.size() / 2];
        }
        return out;
    }

    /// Matches from now on need an error of at most `cap` + minBoneTolerance × reference length too
    /// (infinity: the candidate tolerance alone).
    void setCap(double cap) { m_cap = cap; }
    double size() const { return m_size; }
    double spacing() const { return m_spacing; }

private:
    double error(int a, int b) const { return (m_plane.reflect(m_pos[a]) - m_pos[b]).norm(); }
    double candidateTolerance(int a, int b) const {
        // The size term keeps zero-length bones and coincident helper joints matchable (and > 0).
        return m_params.boneTolerance * std::max(m_reference[a], m_reference[b]) +
               std::max(m_params.sizeTolerance * m_size, 1e-12);
    }
    double tolerance(int a, int b) const {
        return std::min(candidateTolerance(a, b),
                        m_cap + m_params.minBoneTolerance * std::max(m_reference[a], m_reference[b]));
    }

    /// `a` paired with `b` (`a == b`: on the plane) and the best matching of their children.
    Score subtree(int a, int b) {
        const long long key = static_cast<long long>(a) * jointCount() + b;
        const auto it = m_memo.find(key);
        if (it != m_memo.end()) return it->second;
        Score s{a == b ? 1 : 2, error(a, b) / tolerance(a, b)};
        s += matchChildren(m_children[a], m_children[b], a == b, nullptr);
        m_memo.emplace(key, s);
        return s;
    }

    /// Pairs `ca` with `cb` (`self`: the same list under a joint on the plane, where a joint may also be its
    /// own mirror) greedily, best matched subtree first; with `mirror`, writes the chosen pairs and recurses.
    /// (Children of a pair that find no partner are unpaired with all below them: one side's props.)
    Score matchChildren(const std::vector<int>& ca, const std::vector<int>& cb, bool self, std::vector<int>* mirror) {
        struct Candidate {
            int a, b;
            Score score;
        };
        std::vector<Candidate> candidates;
        for (size_t i = 0; i < ca.size(); ++i)
            for (size_t k = self ? i : 0; k < cb.size(); ++k) {
                const int a = ca[i], b = cb[k];
                if (error(a, b) <= tolerance(a, b)) candidates.push_back({a, b, subtree(a, b)});
            }
        // Greedy: the best candidate whose joints are both still free, then the next (ties: list order).
        std::stable_sort(candidates.begin(), candidates.end(),
                         [](const Candidate& x, const Candidate& y) { return isBetter(x.score, y.score); });
        Score total;
        std::vector<int> used;
        const auto isUsed = [&](int j) { return std::find(used.begin(), used.end(), j) != used.end(); };
        for (const Candidate& c : candidates) {
            if (isUsed(c.a) || isUsed(c.b)) continue;
            used.push_back(c.a);
            used.push_back(c.b);
            total += c.score;
            if (mirror) assign(c.a, c.b, *mirror);
        }
        // A joint off the plane without a mirror among its siblings (a root at the file's origin, a helper
        // placed at an odd spot) is unpaired, but what hangs below it may still be symmetric about the plane.
        if (self)
            for (int a : ca)
                if (!isUsed(a)) total += below(a, mirror);
        return total;
    }

    /// The children of the unpaired `a` matched among themselves, as under a joint on the plane.
    Score below(int a, std::vector<int>* mirror) {
        if (mirror) return matchChildren(m_children[a], m_children[a], true, mirror);
        const long long key = static_cast<long long>(jointCount()) * jointCount() + a;
        const auto it = m_memo.find(key);
        if (it != m_memo.end()) return it->second;
        const Score s = matchChildren(m_children[a], m_children[a], true, nullptr);
        m_memo.emplace(key, s);
        return s;
    }

    void assign(int a, int b, std::vector<int>& mirror) {
        mirror[a] = b;
        mirror[b] = a;
        matchChildren(m_children[a], m_children[b], a == b, &mirror);
    }

    const JointSymmetryParams& m_params;
    std::vector<Eigen::Vector3d> m_pos;
    std::vector<std::vector<int>> m_children;
    std::vector<int> m_roots, m_depth;
    std::vector<double> m_bone;       // length of the bone to the parent (0 for roots)
    std::vector<double> m_reference;  // longest bone at the joint (to its parent or a child)
    double m_size = 0.0;
    double m_spacing = 0.0;  // median nearest-neighbour distance of the joints
    double m_cap = std::numeric_limits<double>::infinity();
    Plane m_plane;
    std::unordered_map<long long, Score> m_memo;
};

/// Refits the plane to the pairs and matches again, with the tolerance tightened to the spread of the matched
/// joints, until the pairs settle.
std::pair<Plane, Match> refine(HierarchyMatcher& matcher, const JointSymmetryParams& params, Plane plane, Match match) {
    double cap = std::numeric_limits<double>::infinity();
    for (int round = 0; round < 12; ++round) {
        Plane next;
        if (!fitPlane(matcher.positions(), match.mirror, next)) break;
        const double nextCap = std::max(params.noiseFactor * match.medianError, params.minTolerance * matcher.size());
        matcher.setCap(nextCap);
        Match again = matcher.match(next);
        // Settled when the pairs and the tolerance stay (a tolerance still shrinking may drop a pair yet).
        const bool settled = again.mirror == match.mirror && std::abs(nextCap - cap) <= 0.01 * nextCap;
        plane = next;
        match = std::move(again);
        cap = nextCap;
        if (settled) break;
    }
    matcher.setCap(std::numeric_limits<double>::infinity());
    return {plane, match};
}

double surfaceMirrorFraction(const TriMesh& surface, const Plane& plane, double tolerance) {
    if (surface.vertexCount() == 0 || surface.faceCount() == 0) return 0.0;
    ClosestPointTree tree;
    tree.build(surface);
    if (tree.isEmpty()) return 0.0;
    const double tol = tolerance * std::max(boundingBoxDiagonal(surface.V), 1e-12);
    const int stride = std::max(1, (surface.vertexCount() + 1999) / 2000);
    int found = 0, tested = 0;
    for (int v = 0; v < surface.vertexCount(); v += stride, ++tested)
        found += tree.closestWithin(plane.reflect(surface.V.row(v).transpose()), tol).point.isValid();
    return tested > 0 ? static_cast<double>(found) / tested : 0.0;
}

}  // namespace

JointSymmetry findJointSymmetry(const Skeleton& skeleton, const TriMesh* surface, const JointSymmetryParams& params) {
    JointSymmetry out;
    const int n = skeleton.jointCount();
    out.mirror.resize(n);
    for (int j = 0; j < n; ++j) out.mirror[j] = j;
    if (n < 2) return out;

    HierarchyMatcher matcher(skeleton, params);
    std::vector<std::pair<Plane, Match>> tried;
    for (const Plane& p : matcher.hypotheses()) tried.emplace_back(p, matcher.match(p));
    std::sort(tried.begin(), tried.end(), [](const auto& a, const auto& b) { return isBetter(a.second, b.second); });
    // The best few are refined (a hypothesis from a prop pair is off; its refit from the limbs is not).
    const size_t kRefined = 8;
    if (tried.size() > kRefined) tried.resize(kRefined);
    for (auto& t : tried) t = refine(matcher, params, t.first, t.second);
    std::stable_sort(tried.begin(), tried.end(),
                     [](const auto& a, const auto& b) { return isBetter(a.second, b.second); });

    for (const auto& [plane, match] : tried) {
        if (match.pairs < 1 || match.matched < params.minMatchedFraction * n) continue;
        if (match.error > params.maxMeanError * match.matched) continue;
        if (match.meanError > params.maxSpacingError * matcher.spacing()) continue;
        double surfaceFraction = 0.0;
        if (surface) {
            surfaceFraction = surfaceMirrorFraction(*surface, plane, params.surfaceTolerance);
            if (surfaceFraction < params.minSurfaceFraction) continue;
        }
        out.found = true;
        out.normal = plane.normal;
        out.point = plane.point;
        out.pairs = match.pairs;
        out.onPlane = match.onPlane;
        out.meanError = match.error / match.matched;
        out.surfaceFraction = surfaceFraction;
        out.matched.assign(n, 0);
        for (int j = 0; j < n; ++j) {
            out.mirror[j] = match.mirror[j] >= 0 ? match.mirror[j] : j;
            out.matched[j] = match.mirror[j] >= 0;
        }
        break;
    }
    return out;
}

}  // namespace rt
