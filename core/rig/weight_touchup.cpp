#include "core/rig/weight_touchup.h"

#include <algorithm>
#include <map>
#include <queue>
#include <set>

namespace rt {

namespace {

/// replaceStrayWeights: a patch is stray when smaller than this share of the patches it meets together. 0.05 /
/// 0.1 / 0.25 / 0.5 / 1 all free the fingers of BCN_Epileptic.X with the forearms twisted 40° (max 52 -> 3.1 %);
/// from 0.25 on a patch of five vertices on m_hero_tunic with suggested pairs is replaced too, its mean 0.179 ->
/// 0.185 % (docs/quality.md, session 21).
constexpr double kStrayPatchShare = 0.1;

void normalizeOne(std::vector<Influence>& list) {
    list.erase(std::remove_if(list.begin(), list.end(), [](const Influence& i) { return !(i.weight > 0); }), list.end());
    double sum = 0;
    for (const auto& i : list) sum += i.weight;
    if (sum > 0)
        for (auto& i : list) i.weight /= sum;
    std::sort(list.begin(), list.end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
}

std::map<int, double> asMap(const std::vector<Influence>& list) {
    std::map<int, double> m;
    for (const auto& i : list) m[i.joint] += i.weight;
    return m;
}

std::vector<Influence> asList(const std::map<int, double>& m) {
    std::vector<Influence> list;
    for (const auto& [j, w] : m)
        if (w > 0) list.push_back({j, w});
    return list;
}

/// Sets `joint`'s weight to `w` (0..1); the others share 1 − w in their old proportions.
void setJointWeight(std::vector<Influence>& list, int joint, double w) {
    std::map<int, double> m = asMap(list);
    m.erase(joint);
    double others = 0;
    for (const auto& [j, x] : m) others += x;
    if (others > 0)
        for (auto& [j, x] : m) x *= (1.0 - w) / others;
    else
        w = 1.0;  // nothing else to take the rest
    m[joint] = w;
    list = asList(m);
    normalizeOne(list);
}

double weightOf(const std::vector<Influence>& list, int joint) {
    double w = 0;
    for (const auto& i : list)
        if (i.joint == joint) w += i.weight;
    return w;
}

}  // namespace

void normalizeWeights(VertexWeights& W, const std::vector<int>& vertices) {
    if (vertices.empty())
        for (auto& list : W) normalizeOne(list);
    else
        for (int v : vertices)
            if (v >= 0 && v < static_cast<int>(W.size())) normalizeOne(W[v]);
}

void smoothWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const std::vector<double>& amount,
                   int joint) {
    const VertexWeights old = W;  // one Jacobi pass: every vertex reads the weights from before it
    for (size_t v = 0; v < W.size(); ++v) {
        const double a = std::clamp(amount[v], 0.0, 1.0);
        if (a <= 0 || neighbours[v].empty()) continue;
        if (joint >= 0) {
            double mean = 0;
            for (int u : neighbours[v]) mean += weightOf(old[u], joint);
            mean /= neighbours[v].size();
            const double w = weightOf(old[v], joint);
            setJointWeight(W[v], joint, std::clamp((1 - a) * w + a * mean, 0.0, 1.0));
            continue;
        }
        std::map<int, double> m;
        for (const auto& [j, x] : asMap(old[v])) m[j] += (1 - a) * x;
        for (int u : neighbours[v])
            for (const auto& i : old[u]) m[i.joint] += a * i.weight / neighbours[v].size();
        W[v] = asList(m);
        normalizeOne(W[v]);
    }
}

void paintWeight(VertexWeights& W, const std::vector<double>& amount, int joint, double delta) {
    for (size_t v = 0; v < W.size(); ++v) {
        if (amount[v] <= 0) continue;
        const double w = weightOf(W[v], joint);
        setJointWeight(W[v], joint, std::clamp(w + amount[v] * delta, 0.0, 1.0));
    }
}

void mirrorWeights(VertexWeights& W, const std::vector<int>& mirrorOf, const std::vector<int>& jointMirror,
                   const std::vector<char>& receive) {
    const VertexWeights old = W;
    for (size_t v = 0; v < W.size(); ++v) {
        const int m = mirrorOf[v];
        if (!receive[v] || m < 0 || m >= static_cast<int>(old.size())) continue;
        std::map<int, double> out;
        for (const auto& i : old[m]) {
            const int j = i.joint >= 0 && i.joint < static_cast<int>(jointMirror.size()) ? jointMirror[i.joint] : i.joint;
            out[j] += i.weight;
        }
        W[v] = asList(out);
        normalizeOne(W[v]);
    }
}

namespace {

/// Bones between every two joints (breadth first over the tree from each).
std::vector<std::vector<int>> boneHops(const Skeleton& skeleton) {
    const int J = skeleton.jointCount();
    std::vector<std::vector<int>> adjacent(J);
    for (int j = 0; j < J; ++j)
        if (skeleton.joints[j].parent >= 0) adjacent[j].push_back(skeleton.joints[j].parent), adjacent[skeleton.joints[j].parent].push_back(j);
    std::vector<std::vector<int>> hops(J, std::vector<int>(J, J + 1));
    for (int s = 0; s < J; ++s) {
        std::queue<int> open;
        open.push(s);
        hops[s][s] = 0;
        while (!open.empty()) {
            const int a = open.front();
            open.pop();
            for (int b : adjacent[a])
                if (hops[s][b] > hops[s][a] + 1) hops[s][b] = hops[s][a] + 1, open.push(b);
        }
    }
    return hops;
}

/// Whether joints a and b lie at least `minHops` bones apart on two branches (neither above the other).
bool isFar(const Skeleton& skeleton, const std::vector<std::vector<int>>& hops, int minHops, int a, int b) {
    if (hops[a][b] < minHops) return false;
    for (int j = skeleton.joints[b].parent; j >= 0; j = skeleton.joints[j].parent)
        if (j == a) return false;
    for (int j = skeleton.joints[a].parent; j >= 0; j = skeleton.joints[j].parent)
        if (j == b) return false;
    return true;
}

/// replaceStrayWeights' patches: vertices joined across each edge whose two largest-weight joints (`dom`) lie
/// fewer than `minHops` bones apart or one above the other (a tail's tip folded onto its root is a line an
/// artist's weights can jump along; two branches are not). Per vertex, 1 when its patch meets the rest of the
/// surface only across larger jumps and is smaller than kStrayPatchShare of the patches it meets together.
std::vector<char> strayPatches(const std::vector<int>& dom, const std::vector<std::vector<int>>& neighbours, const Skeleton& skeleton,
                               const std::vector<std::vector<int>>& hops, int minHops) {
    const size_t n = std::min(dom.size(), neighbours.size());
    const auto inMesh = [&](int u) { return u >= 0 && static_cast<size_t>(u) < n && dom[u] >= 0; };
    std::vector<int> patch(n, -1), size;
    for (size_t s = 0; s < n; ++s) {
        if (dom[s] < 0 || patch[s] >= 0) continue;
        const int id = static_cast<int>(size.size());
        size.push_back(0);
        std::queue<size_t> open;
        open.push(s);
        patch[s] = id;
        while (!open.empty()) {
            const size_t v = open.front();
            open.pop();
            ++size[id];
            for (int u : neighbours[v]) {
                if (!inMesh(u) || patch[u] >= 0) continue;
                if (!isFar(skeleton, hops, minHops, dom[v], dom[u])) patch[u] = id, open.push(u);
            }
        }
    }
    std::vector<std::set<int>> meets(size.size());
    for (size_t v = 0; v < n; ++v)
        for (int u : neighbours[v])
            if (patch[v] >= 0 && inMesh(u) && patch[u] != patch[v]) meets[patch[v]].insert(patch[u]);
    std::vector<char> stray(n, 0);
    for (size_t v = 0; v < n; ++v) {
        if (patch[v] < 0) continue;
        double around = 0;
        for (int q : meets[patch[v]]) around += size[q];
        stray[v] = around > 0 && size[patch[v]] < kStrayPatchShare * around;
    }
    return stray;
}

}  // namespace

int replaceStrayWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const Skeleton& skeleton,
                        int minHops) {
    const int J = skeleton.jointCount();
    if (minHops <= 0 || J == 0) return 0;
    const std::vector<std::vector<int>> hops = boneHops(skeleton);
    const size_t n = std::min(W.size(), neighbours.size());
    std::vector<int> dom(W.size());
    for (size_t v = 0; v < W.size(); ++v) dom[v] = dominantJoint(W[v], J);
    // A vertex far from every neighbour, or a patch of them.
    std::vector<char> stray = strayPatches(dom, neighbours, skeleton, hops, minHops);
    for (size_t v = 0; v < n; ++v) {
        if (dom[v] < 0) continue;
        int nearest = J + 1, counted = 0;
        for (int u : neighbours[v])
            if (dom[u] >= 0) nearest = std::min(nearest, hops[dom[v]][dom[u]]), ++counted;
        if (counted > 0 && nearest >= minHops) stray[v] = 1;
    }
    // From a patch's edge inwards: each round, a stray vertex beside settled ones takes their mean weights.
    std::vector<char> touched(n, 0);
    for (bool changed = true; changed;) {
        changed = false;
        const VertexWeights before = W;
        const std::vector<char> wasStray = stray;
        for (size_t v = 0; v < n; ++v) {
            if (!wasStray[v]) continue;
            std::map<int, double> mean;
            for (int u : neighbours[v])
                if (u >= 0 && static_cast<size_t>(u) < n && !wasStray[u])
                    for (const Influence& i : before[u]) mean[i.joint] += i.weight;
            if (mean.empty()) continue;
            W[v] = asList(mean);
            normalizeOne(W[v]);
            stray[v] = 0;
            touched[v] = 1;
            changed = true;
        }
    }
    // Then, within two edges of a replaced vertex, a share on one of those vertices' former joints that lies far
    // from the vertex's own joint and from every neighbour's (the thigh's in a finger blended with the patch
    // that was) is dropped.
    std::set<int> former;
    std::vector<char> near(n, 0);
    for (size_t v = 0; v < n; ++v)
        if (touched[v]) former.insert(dom[v]), near[v] = 1;
    for (int ring = 0; ring < 2; ++ring) {
        const std::vector<char> was = near;
        for (size_t v = 0; v < n; ++v)
            if (was[v])
                for (int u : neighbours[v])
                    if (u >= 0 && static_cast<size_t>(u) < n) near[u] = 1;
    }
    for (size_t v = 0; v < n; ++v) dom[v] = dominantJoint(W[v], J);
    const VertexWeights settled = W;
    for (size_t v = 0; v < n; ++v) {
        if (!near[v] || dom[v] < 0) continue;
        const auto far = [&](const Influence& i) {
            if (!former.count(i.joint) || !isFar(skeleton, hops, minHops, i.joint, dom[v])) return false;
            for (int u : neighbours[v])
                if (u >= 0 && static_cast<size_t>(u) < n && dom[u] >= 0 && !isFar(skeleton, hops, minHops, i.joint, dom[u])) return false;
            return true;
        };
        std::vector<Influence> kept = settled[v];
        kept.erase(std::remove_if(kept.begin(), kept.end(), far), kept.end());
        if (kept.size() == settled[v].size() || kept.empty()) continue;
        W[v] = kept;
        normalizeOne(W[v]);
        touched[v] = 1;
    }
    return static_cast<int>(std::count(touched.begin(), touched.end(), 1));
}

std::vector<double> brushFalloff(const TriMesh& mesh, const Eigen::Vector3d& center, double radius) {
    std::vector<double> a(mesh.vertexCount(), 0.0);
    if (radius <= 0) return a;
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const double d2 = (mesh.V.row(v).transpose() - center).squaredNorm() / (radius * radius);
        if (d2 < 1) a[v] = (1 - d2) * (1 - d2);
    }
    return a;
}

}  // namespace rt
