#include "core/markers/limb_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/correspondence/closest_point.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/joint_symmetry.h"

namespace rt {
namespace {

/// The 13 axes through a cube's centre and its faces, edges and corners (one of each ± pair).
std::vector<Eigen::Vector3d> cubeAxes() {
    std::vector<Eigen::Vector3d> axes;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                const Eigen::Vector3d a(x, y, z);
                // One of each pair: the first non-zero coordinate positive.
                const double lead = x != 0 ? x : y != 0 ? y : z;
                if (lead > 0) axes.push_back(a.normalized());
            }
    return axes;
}

/// The cost of a pose for the samples of one segment: each sample's robust residual to the target surface
/// (1 where the normals disagree).
struct SegmentCost {
    const Eigen::MatrixX3d& sourceN;
    const Eigen::Matrix4d& alignment;
    const TriMesh& target;
    const ClosestPointTree& tree;
    const Eigen::MatrixX3d& targetN;
    double sigma, cosMax;

    double operator()(const ArticulatedPose& pose, const std::vector<int>& samples) const {
        const Eigen::Matrix3d A = alignment.block<3, 3>(0, 0);
        const Eigen::Vector3d t = alignment.block<3, 1>(0, 3);
        double sum = 0;
        for (int v : samples) {
            const Eigen::Vector3d y = A * pose.pose(v, nullptr) + t;
            const Eigen::Vector3d n = (A * pose.blendedRotation(v) * sourceN.row(v).transpose()).normalized();
            const ClosestPointTree::Hit hit = tree.closest(y);
            if (!hit.point.isValid()) {
                sum += 1;
                continue;
            }
            Eigen::Vector3d nt = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k) nt += hit.point.bary[k] * targetN.row(target.F(hit.point.face, k)).transpose();
            if (nt.norm() <= 0 || nt.normalized().dot(n) < cosMax) {
                sum += 1;
                continue;
            }
            const double r = (y - hit.position).norm() / sigma;
            sum += std::min(1.0, r * r);
        }
        return samples.empty() ? 0.0 : sum / samples.size();
    }
};

/// Every k-th of `list`, at most `count`.
std::vector<int> strided(const std::vector<int>& list, int count) {
    if (static_cast<int>(list.size()) <= count) return list;
    std::vector<int> kept;
    const double step = static_cast<double>(list.size()) / count;
    for (int i = 0; i < count; ++i) kept.push_back(list[static_cast<size_t>(i * step)]);
    return kept;
}

/// The same of 0 … n−1.
std::vector<int> strided(int n, int count) {
    if (n <= count) {
        std::vector<int> all(n);
        std::iota(all.begin(), all.end(), 0);
        return all;
    }
    std::vector<int> kept;
    const double step = static_cast<double>(n) / count;
    for (int i = 0; i < count; ++i) kept.push_back(static_cast<int>(i * step));
    return kept;
}

/// The target side of the score: target samples, each explained by its nearest posed source sample.
struct CoverCost {
    std::vector<Eigen::Vector3d> targets;
    double sigma = 1;

    /// Per target sample, its squared distance to the nearest of `points`.
    std::vector<double> nearest(const std::vector<Eigen::Vector3d>& points) const {
        std::vector<double> d(targets.size(), 1e300);
        for (size_t t = 0; t < targets.size(); ++t)
            for (const Eigen::Vector3d& p : points) d[t] = std::min(d[t], (targets[t] - p).squaredNorm());
        return d;
    }
    /// Per target sample min(1, (d/σ)²), d to the nearest of `moving` or of the samples that do not move
    /// (`still`: their squared distances).
    std::vector<double> costs(const std::vector<double>& still, const std::vector<Eigen::Vector3d>& moving) const {
        std::vector<double> c = nearest(moving);
        for (size_t t = 0; t < targets.size(); ++t) c[t] = std::min(1.0, std::min(still[t], c[t]) / (sigma * sigma));
        return c;
    }
    /// What the target loses: Σ of the rises of `costs` over `before` (what it gains is not counted: the
    /// parts a segment would newly explain may be its children's to reach).
    double loss(const std::vector<double>& still, const std::vector<Eigen::Vector3d>& moving, const std::vector<double>& before) const {
        const std::vector<double> c = costs(still, moving);
        double total = 0;
        for (size_t t = 0; t < targets.size(); ++t) total += std::max(0.0, c[t] - before[t]);
        return total;
    }
};

/// The search, joint by joint (parents first): candidate turns scored by the joint's own segment on the
/// target (SegmentCost) and by the target it leaves unexplained (CoverCost).
class LimbSearch {
public:
    LimbSearch(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
               const Eigen::Matrix4d& alignment, const TriMesh& target, const ClosestPointTree& targetTree,
               const Eigen::MatrixX3d& targetN, const LimbSearchParams& params, const JointSymmetry* symmetry,
               const std::vector<int>* pinned, bool symmetricTarget)
        : m_sk(sk), m_symmetricTarget(symmetricTarget),
          m_symmetry(symmetry && symmetry->found && params.mirrorProposals ? symmetry : nullptr), m_params(params),
          m_sourceN(vertexNormals(source)),
          m_diag(std::max(boundingBoxDiagonal(target.V), 1e-12)),
          m_cost{m_sourceN, alignment, target, targetTree, targetN, params.robustScale * m_diag,
                 std::cos(params.maxNormalAngle * M_PI / 180.0)},
          m_pose(sk, source, weights, false), m_A(alignment.block<3, 3>(0, 0)), m_t(alignment.block<3, 1>(0, 3)) {
        const int J = sk.jointCount();
        m_mass.assign(J, 0.0);
        m_dominant.assign(source.vertexCount(), -1);
        m_segments.assign(J, {});
        for (int v = 0; v < source.vertexCount(); ++v) {
            double w = 0;
            for (const Influence& inf : weights[v]) {
                if (inf.joint < 0 || inf.joint >= J) continue;
                m_mass[inf.joint] += inf.weight;
                m_total += inf.weight;
                if (inf.weight > w) m_dominant[v] = inf.joint, w = inf.weight;
            }
        }
        groupLightChains();
        // A pinned vertex holds its dominant joint and every joint above it.
        m_pinned.assign(J, 0);
        if (pinned)
            for (int v : *pinned)
                for (int j = v >= 0 && v < source.vertexCount() ? m_dominant[v] : -1; j >= 0 && !m_pinned[j]; j = sk.joints[j].parent)
                    m_pinned[j] = 1;
        for (int v = 0; v < source.vertexCount(); ++v)
            if (m_dominant[v] >= 0) m_segments[m_group[m_dominant[v]]].push_back(v);
        for (auto& list : m_segments) list = strided(list, params.samples);
        m_cover.sigma = params.robustScale * m_diag;
        for (int v : strided(target.vertexCount(), params.coverSamples)) m_cover.targets.push_back(target.V.row(v).transpose());
        m_sourceSamples = strided(source.vertexCount(), 2 * params.coverSamples);
        m_perSample = static_cast<double>(m_cover.targets.size()) / std::max<size_t>(1, m_sourceSamples.size());
        m_turns.assign(J, Eigen::Matrix3d::Identity());
        m_logLengths.assign(J, 0.0);
    }

    LimbSearchResult run() {
        LimbSearchResult out;
        std::vector<char> turned(m_sk.jointCount(), 0);
        for (int pass = 0; pass < m_params.passes; ++pass)
            for (int j = 0; j < m_sk.jointCount(); ++j)
                if (searched(j) && searchJoint(j, nullptr)) turned[j] = 1;
        if (m_symmetry) {
            const Eigen::Vector3d n = m_symmetry->normal.normalized();
            const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() - 2.0 * n * n.transpose();
            for (int j = 0; j < m_sk.jointCount(); ++j) {
                const int m = m_symmetry->mirror[j];
                if (m == j || m < 0 || !searched(j) || !turned[m]) continue;
                const Eigen::Matrix3d proposal = S * m_turns[m] * S;  // a turn in bind space, mirrored
                if (Eigen::AngleAxisd(proposal * m_turns[j].transpose()).angle() * 180.0 / M_PI <= m_params.refineAngle) continue;
                if (searchJoint(j, &proposal)) turned[j] = 1;
            }
        }
        if (m_params.parentCarries) carryOffSegments(turned);
        if (m_symmetry && m_symmetricTarget) symmetrize(turned);
        for (int j = 0; j < m_sk.jointCount(); ++j)
            if (turned[j]) out.turned.push_back(j);
        m_pose.set(m_turns, m_logLengths);
        out.turns = m_turns;
        out.motion = m_pose.motion();
        out.skinning = m_pose.skinning();
        return out;
    }

private:
    /// A source and a target both symmetric about the rig's plane stand in mirror poses. Each limb (the mirror
    /// pairs of joints below one pair, the one on the plane normal's side and its mirror) is tried with either
    /// side's turns mirrored onto the other; that is kept when it lies both sides' segments nearer the target
    /// than the turns the greedy search left.
    void symmetrize(std::vector<char>& turned) {
        const Eigen::Vector3d n = m_symmetry->normal.normalized();
        const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() - 2.0 * n * n.transpose();
        const auto paired = [&](int j) { return j >= 0 && m_symmetry->mirror[j] >= 0 && m_symmetry->mirror[j] != j; };
        // By the limb's top joint: (the joint on the normal's side, its mirror). Each joint's own side (tried: the
        // top joint's for the whole limb, for a hand that crosses the plane; worse on the suggest set, docs/quality.md).
        std::map<int, std::vector<std::pair<int, int>>> limbs;
        for (int j = 0; j < m_sk.jointCount(); ++j) {
            if (!paired(j) || n.dot(m_sk.joints[j].globalBind.block<3, 1>(0, 3) - m_symmetry->point) <= 0) continue;
            int top = j;
            while (paired(m_sk.joints[top].parent)) top = m_sk.joints[top].parent;
            limbs[top].emplace_back(j, m_symmetry->mirror[j]);
        }
        for (const auto& [top, pairs] : limbs) {
            bool any = false;
            for (const auto& [a, b] : pairs) any = any || turned[a] || turned[b];
            if (!any) continue;
            const auto cost = [&](const std::vector<Eigen::Matrix3d>& turns) {
                m_pose.set(turns, m_logLengths);
                double total = 0;
                for (const auto& [a, b] : pairs)
                    for (int k : {a, b}) total += m_cost(m_pose, m_segments[k]) * static_cast<double>(m_segments[k].size());
                return total;
            };
            std::vector<Eigen::Matrix3d> first = m_turns, second = m_turns;
            for (const auto& [a, b] : pairs) {
                first[b] = S * m_turns[a] * S;
                second[a] = S * m_turns[b] * S;
            }
            const double now = cost(m_turns), c1 = cost(first), c2 = cost(second);
            if (std::min(c1, c2) >= now) continue;
            m_turns = c1 <= c2 ? first : second;
            for (const auto& [a, b] : pairs)
                for (int k : {a, b}) turned[k] = Eigen::AngleAxisd(m_turns[k]).angle() > 1e-9;
        }
    }

    /// LimbSearchParams::parentCarries. A joint is a rider of the nearest searched joint above it when it is
    /// not searched itself (a ponytail, an eye, a jaw: each too light).
    void carryOffSegments(std::vector<char>& turned) {
        const int J = m_sk.jointCount();
        std::vector<std::vector<int>> carried(J);  // per searched joint: its riders, then its searched children
        for (int d = 0; d < J; ++d) {
            if (searched(d) || m_group[d] != d || m_segments[d].empty()) continue;
            int a = m_sk.joints[d].parent;
            while (a >= 0 && !searched(m_group[a])) a = m_sk.joints[a].parent;
            if (a >= 0) carried[m_group[a]].push_back(d);
        }
        for (int c = 0; c < J; ++c) {
            const int p = m_sk.joints[c].parent;
            if (p >= 0 && searched(c) && m_group[c] == c && searched(p) && m_group[p] == p) carried[p].push_back(c);
        }
        for (int p = 0; p < J; ++p) {
            if (!searched(p) || m_group[p] != p || carried[p].empty()) continue;
            m_pose.set(m_turns, m_logLengths);
            const double ownBefore = m_cost(m_pose, m_segments[p]);
            if (ownBefore >= m_params.minCost && turned[p]) continue;  // off itself, and the pass turned it
            std::vector<int> off;
            for (int d : carried[p])
                if (m_cost(m_pose, m_segments[d]) >= m_params.minCost) off.push_back(d);
            if (off.empty()) continue;
            const Eigen::Matrix3d was = m_turns[p];
            if (!searchJoint(p, nullptr, off)) continue;
            m_pose.set(m_turns, m_logLengths);
            if (m_cost(m_pose, m_segments[p]) >= std::max(ownBefore, m_params.minCost)) {  // the carrier must not lie farther off
                m_turns[p] = was;
                continue;
            }
            turned[p] = 1;
            for (int c : carried[p])  // the searched children, those that lay on the target too: p's turn moved them
                if (searched(c) && searchJoint(c, nullptr)) turned[c] = 1;
        }
    }

    Eigen::Vector3d posed(int v) const { return m_A * m_pose.pose(v, nullptr) + m_t; }

    bool searched(int j) const {
        return m_sk.joints[j].parent >= 0 && !m_pinned[j] && (m_mass[j] >= m_params.minMass * m_total || m_chainTop[j]) &&
               !m_segments[j].empty();
    }

    /// m_group: per joint, the joint whose search moves its vertices; itself, or the top of the light chain
    /// it belongs to (LimbSearchParams::lightChains). Joints come parents first.
    void groupLightChains() {
        const int J = m_sk.jointCount();
        const double least = m_params.minMass * m_total;
        std::vector<double> subtree = m_mass;
        std::vector<char> allLight(J, 1);
        for (int j = J - 1; j >= 0; --j) {
            if (m_mass[j] >= least) allLight[j] = 0;
            const int p = m_sk.joints[j].parent;
            if (p < 0) continue;
            subtree[p] += subtree[j];
            if (!allLight[j]) allLight[p] = 0;
        }
        m_group.resize(J);
        m_chainTop.assign(J, 0);
        for (int j = 0; j < J; ++j) {
            const int p = m_sk.joints[j].parent;
            m_group[j] = j;
            if (p >= 0 && (m_chainTop[p] || m_group[p] != p)) {
                m_group[j] = m_group[p];
            } else if (m_params.lightChains && p >= 0 && allLight[j] && !allLight[p] && subtree[j] >= least) {
                m_chainTop[j] = 1;
            }
        }
    }

    /// Tries the turns of joint j (the fixed set about its turn, or else `proposal` and the refinement about
    /// it); keeps the best when it pays (LimbSearchParams::minGain, maxCost).
    bool searchJoint(int j, const Eigen::Matrix3d* proposal, const std::vector<int>& carried = {}) {
        // Scored on its own segment and the carried joints' (carryOffSegments), which move with it.
        m_scored = m_segments[j];
        std::vector<char> moves(m_sk.jointCount(), 0);
        moves[j] = 1;
        for (int c : carried) {
            m_scored.insert(m_scored.end(), m_segments[c].begin(), m_segments[c].end());
            moves[c] = 1;
        }
        m_pose.set(m_turns, m_logLengths);
        const double before = m_cost(m_pose, m_scored);
        if (before < m_params.minCost) return false;
        // The joint's own segment moves with the turn; every other sample counts where it is now, its
        // children's too (they are searched next: a clavicle must not turn so that the arm it carries lies
        // better).
        m_moving.clear();
        std::vector<Eigen::Vector3d> stillPoints;
        for (int v : m_sourceSamples) {
            if (m_dominant[v] >= 0 && moves[m_group[m_dominant[v]]]) m_moving.push_back(v);
            else stillPoints.push_back(posed(v));
        }
        m_still = m_cover.nearest(stillPoints);
        m_coverBefore = m_cover.costs(m_still, movedPoints());
        // The target's loss counted per own-segment sample: the segment's share of the target.
        m_segmentTargets = std::max(1.0, m_perSample * static_cast<double>(m_moving.size()));
        Candidate best{m_turns[j], before, before};
        if (proposal) {
            tryTurn(j, *proposal, Eigen::AngleAxisd(*proposal * m_turns[j].transpose()).angle(), best);
            if (best.score >= before) return false;
        } else {
            tryTurns(j, m_turns[j], m_params.angles, best);
        }
        int level = 0;
        for (; level < m_params.refineLevels && m_params.refineAngle > 0; ++level)
            tryTurns(j, best.turn, {std::ldexp(m_params.refineAngle, -level)}, best);
        // A turn that pays but lies just off the target may be the grid's coarseness (polishLevels).
        for (int more = 0; more < m_params.polishLevels && m_params.refineAngle > 0 && best.own > m_params.maxCost &&
                           best.score <= (1.0 - m_params.minGain) * before;
             ++more, ++level)
            tryTurns(j, best.turn, {std::ldexp(m_params.refineAngle, -level)}, best);
        if (best.score > (1.0 - m_params.minGain) * before || best.own > m_params.maxCost) return false;
        m_turns[j] = best.turn;
        return true;
    }

    struct Candidate {
        Eigen::Matrix3d turn;
        double score, own;
    };

    /// Turns `from` about each axis by ± each angle; `best` keeps the lowest score.
    void tryTurns(int j, const Eigen::Matrix3d& from, const std::vector<double>& angles, Candidate& best) {
        for (const Eigen::Vector3d& axis : m_axes)
            for (double a : angles)
                for (double sign : {1.0, -1.0})
                    tryTurn(j, Eigen::AngleAxisd(sign * a * M_PI / 180.0, axis).toRotationMatrix() * from, a * M_PI / 180.0, best);
    }

    /// Joint j at `turn` (`radians` from where the search of it started); `best` keeps the lowest score.
    void tryTurn(int j, const Eigen::Matrix3d& turn, double radians, Candidate& best) {
        std::vector<Eigen::Matrix3d> turns = m_turns;
        turns[j] = turn;
        m_pose.set(turns, m_logLengths);
        const double own = m_cost(m_pose, m_scored);
        if (own >= best.score) return;  // the cover term below only adds to a turn that fits
        const double score = own + m_cover.loss(m_still, movedPoints(), m_coverBefore) / m_segmentTargets + m_params.anglePenalty * radians;
        if (score < best.score) best = {turn, score, own};
    }

    std::vector<Eigen::Vector3d> movedPoints() const {
        std::vector<Eigen::Vector3d> pts;
        for (int v : m_moving) pts.push_back(posed(v));
        return pts;
    }

    const Skeleton& m_sk;
    const bool m_symmetricTarget;
    const JointSymmetry* m_symmetry;
    const LimbSearchParams& m_params;
    const Eigen::MatrixX3d m_sourceN;
    const double m_diag;
    const SegmentCost m_cost;
    ArticulatedPose m_pose;
    const Eigen::Matrix3d m_A;
    const Eigen::Vector3d m_t;
    const std::vector<Eigen::Vector3d> m_axes = cubeAxes();
    std::vector<double> m_mass;
    double m_total = 0;
    std::vector<int> m_dominant;
    std::vector<int> m_group;                  // per joint, the joint whose search moves it (groupLightChains)
    std::vector<char> m_chainTop;              // per joint, 1 at the top of a light chain
    std::vector<char> m_pinned;                // per joint, 1 when a pinned vertex lies in its subtree
    std::vector<std::vector<int>> m_segments;  // per joint, its own segment's samples (a light chain's: all of them)
    CoverCost m_cover;
    std::vector<int> m_sourceSamples;
    double m_perSample = 1;
    std::vector<Eigen::Matrix3d> m_turns;
    std::vector<double> m_logLengths;
    // The joint being searched: its moving samples, the others' squared distances, the cover before.
    std::vector<int> m_moving;
    std::vector<int> m_scored;  // the samples the joint being searched is scored on
    std::vector<double> m_still;
    std::vector<double> m_coverBefore;
    double m_segmentTargets = 1;
};

}  // namespace

LimbSearchResult searchLimbTurns(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                                 const Eigen::Matrix4d& alignment, const TriMesh& target, const ClosestPointTree& targetTree,
                                 const Eigen::MatrixX3d& targetN, const LimbSearchParams& params,
                                 const JointSymmetry* symmetry, const std::vector<int>* pinned, bool symmetricTarget) {
    const int J = sk.jointCount();
    if (!params.enabled || J == 0 || source.vertexCount() == 0 || targetTree.isEmpty()) {
        LimbSearchResult out;
        out.turns.assign(J, Eigen::Matrix3d::Identity());
        out.motion.assign(J, Eigen::Matrix4d::Identity());
        out.skinning = out.motion;
        return out;
    }
    return LimbSearch(sk, source, weights, alignment, target, targetTree, targetN, params, symmetry, pinned, symmetricTarget)
        .run();
}

TriMesh poseBySkinning(const TriMesh& source, const std::vector<std::vector<Influence>>& weights, const Matrix4dList& skinning) {
    TriMesh out = source;
    const int J = static_cast<int>(skinning.size());
    for (int v = 0; v < source.vertexCount(); ++v) {
        const Eigen::Vector4d h(source.V(v, 0), source.V(v, 1), source.V(v, 2), 1.0);
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        double sum = 0;
        for (const Influence& inf : weights[v]) {
            if (inf.joint < 0 || inf.joint >= J || inf.weight <= 0) continue;
            x += inf.weight * (skinning[inf.joint] * h).head<3>();
            sum += inf.weight;
        }
        if (sum > 0) out.V.row(v) = (x / sum).transpose();
    }
    return out;
}

Skeleton poseSkeleton(const Skeleton& sk, const Matrix4dList& motion) {
    Skeleton out = sk;
    for (int j = 0; j < sk.jointCount(); ++j) out.joints[j].globalBind = motion[j] * sk.joints[j].globalBind;
    out.updateLocalsFromGlobals();
    return out;
}

}  // namespace rt
