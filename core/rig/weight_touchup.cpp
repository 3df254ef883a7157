#include "core/rig/weight_touchup.h"

#include <algorithm>
#include <map>
#include <queue>

namespace rt {

namespace {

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

int replaceStrayWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const Skeleton& skeleton,
                        int minHops) {
    const int J = skeleton.jointCount();
    if (minHops <= 0 || J == 0) return 0;
    // Bones between every two joints (breadth first over the tree from each).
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
    std::vector<int> dom(W.size());
    for (size_t v = 0; v < W.size(); ++v) dom[v] = dominantJoint(W[v], J);
    std::vector<char> stray(W.size(), 0);
    for (size_t v = 0; v < W.size() && v < neighbours.size(); ++v) {
        if (dom[v] < 0) continue;
        int nearest = J + 1, counted = 0;
        for (int u : neighbours[v])
            if (dom[u] >= 0) nearest = std::min(nearest, hops[dom[v]][dom[u]]), ++counted;
        stray[v] = counted > 0 && nearest >= minHops;
    }
    int replaced = 0;
    const VertexWeights before = W;
    for (size_t v = 0; v < W.size(); ++v) {
        if (!stray[v]) continue;
        std::map<int, double> mean;
        for (int u : neighbours[v])
            if (!stray[u])
                for (const Influence& i : before[u]) mean[i.joint] += i.weight;
        if (mean.empty()) continue;
        W[v] = asList(mean);
        normalizeOne(W[v]);
        ++replaced;
    }
    return replaced;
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
