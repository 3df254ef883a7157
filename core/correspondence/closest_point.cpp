#include "core/correspondence/closest_point.h"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <vector>

namespace rt {

// A bounding-volume hierarchy over the triangles (binary, median split on the longest axis of the centroids,
// up to kLeafSize triangles a leaf), traversed nearer child first with the squared distance to each box as
// the bound. It replaced CGAL's AABB_tree here (2-3x fewer cycles per query: Ericson's closest point on the
// triangle instead of a projection through a constructed plane, and no KD-tree search for a start point).
// The answer is the exact closest point; among triangles at exactly the same distance the lowest face index
// wins, so hints and traversal order never change it.
namespace {

constexpr int kLeafSize = 4;

struct Box {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
    void add(const Eigen::Vector3d& p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    void add(const Box& b) {
        lo = lo.cwiseMin(b.lo);
        hi = hi.cwiseMax(b.hi);
    }
    double squaredDistance(const Eigen::Vector3d& p) const {
        return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
    }
    bool meets(const Box& b) const { return (lo.array() <= b.hi.array()).all() && (b.lo.array() <= hi.array()).all(); }
};

struct Node {
    Box box;
    int first = 0;  ///< leaf: first triangle (tree order); inner: index of the left child (right = left + 1)
    int count = 0;  ///< leaf: triangle count; inner: 0
};

}  // namespace

struct ClosestPointTree::Impl {
    std::vector<std::array<Eigen::Vector3d, 3>> corners;  // per triangle, tree order
    std::vector<int> faceOf;                              // triangle (tree order) → mesh face
    std::vector<int> triangleOf;                          // mesh face → triangle or -1
    std::vector<Node> nodes;

    void build(std::vector<Box>& boxes, std::vector<Eigen::Vector3d>& centres);
    Hit nearest(const Eigen::Vector3d& p, double bound2, int hintTri) const;
};

void ClosestPointTree::Impl::build(std::vector<Box>& boxes, std::vector<Eigen::Vector3d>& centres) {
    const int n = static_cast<int>(faceOf.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    nodes.clear();
    nodes.reserve(2 * (n / kLeafSize + 1));
    nodes.emplace_back();
    struct Task {
        int node, begin, end;
    };
    std::vector<Task> stack{{0, 0, n}};
    while (!stack.empty()) {
        const Task t = stack.back();
        stack.pop_back();
        if (t.end - t.begin <= kLeafSize) {
            Box box;
            for (int i = t.begin; i < t.end; ++i) box.add(boxes[order[i]]);
            nodes[t.node].box = box;
            nodes[t.node].first = t.begin;
            nodes[t.node].count = t.end - t.begin;
            continue;
        }
        Box cbox;  // of the centres: the split axis (inner boxes are summed up from the leaves below)
        for (int i = t.begin; i < t.end; ++i) cbox.add(centres[order[i]]);
        int axis = 0;
        (cbox.hi - cbox.lo).maxCoeff(&axis);
        const int mid = (t.begin + t.end) / 2;
        // Ties broken by index: the same tree on every run.
        std::nth_element(order.begin() + t.begin, order.begin() + mid, order.begin() + t.end, [&](int a, int b) {
            return centres[a][axis] < centres[b][axis] || (centres[a][axis] == centres[b][axis] && a < b);
        });
        const int left = static_cast<int>(nodes.size());
        nodes.emplace_back();
        nodes.emplace_back();
        nodes[t.node].first = left;
        nodes[t.node].count = 0;
        stack.push_back({left + 1, mid, t.end});
        stack.push_back({left, t.begin, mid});
    }
    // Children come after their parent in `nodes`: backwards, every inner node sees finished children.
    for (int i = static_cast<int>(nodes.size()) - 1; i >= 0; --i)
        if (nodes[i].count == 0) {
            nodes[i].box = nodes[nodes[i].first].box;
            nodes[i].box.add(nodes[nodes[i].first + 1].box);
        }
    // Triangles in tree order (a leaf's triangles lie together in memory).
    std::vector<std::array<Eigen::Vector3d, 3>> c(n);
    std::vector<int> f(n);
    for (int i = 0; i < n; ++i) {
        c[i] = corners[order[i]];
        f[i] = faceOf[order[i]];
    }
    corners = std::move(c);
    faceOf = std::move(f);
    for (int i = 0; i < n; ++i) triangleOf[faceOf[i]] = i;
}

ClosestPointTree::Hit ClosestPointTree::Impl::nearest(const Eigen::Vector3d& p, double bound2, int hintTri) const {
    Hit hit;
    hit.squaredDistance = std::numeric_limits<double>::infinity();
    double best = bound2;
    int bestTri = -1;
    Eigen::Vector3d bestBary = Eigen::Vector3d::Zero();
    const auto test = [&](int tri) {
        const auto& t = corners[tri];
        const Eigen::Vector3d b = closestBarycentric(t[0], t[1], t[2], p);
        const double d = (b[0] * t[0] + b[1] * t[1] + b[2] * t[2] - p).squaredNorm();
        // Exactly equal distances go to the lowest face index: the answer does not depend on the hint or
        // the traversal order.
        if (d < best || (d == best && (bestTri < 0 || faceOf[tri] < faceOf[bestTri]))) {
            best = d;
            bestTri = tri;
            bestBary = b;
        }
    };
    if (hintTri >= 0) test(hintTri);
    int stack[128];
    int top = 0;
    if (nodes[0].box.squaredDistance(p) <= best) stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes[stack[--top]];
        if (node.box.squaredDistance(p) > best) continue;
        if (node.count > 0) {
            for (int i = node.first; i < node.first + node.count; ++i)
                if (i != hintTri) test(i);
            continue;
        }
        const int l = node.first, r = node.first + 1;
        const double dl = nodes[l].box.squaredDistance(p), dr = nodes[r].box.squaredDistance(p);
        // The nearer child is searched first (pushed last).
        if (dl <= dr) {
            if (dr <= best) stack[top++] = r;
            if (dl <= best) stack[top++] = l;
        } else {
            if (dl <= best) stack[top++] = l;
            if (dr <= best) stack[top++] = r;
        }
    }
    if (bestTri < 0) return hit;
    const auto& t = corners[bestTri];
    hit.point.face = faceOf[bestTri];
    hit.point.bary = bestBary;
    hit.position = bestBary[0] * t[0] + bestBary[1] * t[1] + bestBary[2] * t[2];
    hit.squaredDistance = (hit.position - p).squaredNorm();
    return hit;
}

ClosestPointTree::ClosestPointTree() : m_impl(std::make_unique<Impl>()) {}
ClosestPointTree::~ClosestPointTree() = default;
ClosestPointTree::ClosestPointTree(ClosestPointTree&&) noexcept = default;
ClosestPointTree& ClosestPointTree::operator=(ClosestPointTree&&) noexcept = default;

void ClosestPointTree::build(const TriMesh& mesh) {
    m_impl = std::make_unique<Impl>();
    Impl& im = *m_impl;
    im.triangleOf.assign(mesh.faceCount(), -1);
    im.corners.reserve(mesh.faceCount());
    im.faceOf.reserve(mesh.faceCount());
    std::vector<Box> boxes;
    std::vector<Eigen::Vector3d> centres;
    boxes.reserve(mesh.faceCount());
    centres.reserve(mesh.faceCount());
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        // Zero-area faces have no proper closest point of their own; their neighbours cover the same points.
        if ((b - a).cross(c - a).squaredNorm() <= 0.0) continue;
        im.corners.push_back({a, b, c});
        im.faceOf.push_back(f);
        Box box;
        box.add(a);
        box.add(b);
        box.add(c);
        boxes.push_back(box);
        centres.push_back((a + b + c) / 3.0);
    }
    if (im.faceOf.empty()) return;
    im.build(boxes, centres);
}

bool ClosestPointTree::isEmpty() const { return m_impl->faceOf.empty(); }

ClosestPointTree::Hit ClosestPointTree::closest(const Eigen::Vector3d& p) const { return closest(p, -1); }

ClosestPointTree::Hit ClosestPointTree::closest(const Eigen::Vector3d& p, int hintFace) const {
    if (isEmpty()) {
        Hit hit;
        hit.squaredDistance = std::numeric_limits<double>::infinity();
        return hit;
    }
    const int hintTri = hintFace >= 0 && hintFace < static_cast<int>(m_impl->triangleOf.size()) ? m_impl->triangleOf[hintFace] : -1;
    Hit hit = m_impl->nearest(p, std::numeric_limits<double>::infinity(), hintTri);
    if (!hit.point.isValid()) {  // only for a non-finite query: some face all the same (callers index it)
        hit.point.face = m_impl->faceOf[0];
        const auto& c = m_impl->corners[0];
        hit.position = (c[0] + c[1] + c[2]) / 3.0;  // SurfacePoint's default barycentrics
    }
    return hit;
}

std::vector<ClosestPointTree::Hit> ClosestPointTree::closestAll(const Eigen::MatrixX3d& points) const {
    const int n = static_cast<int>(points.rows());
    std::vector<Hit> out(n);
    // In runs of kRun points, each hinted by the previous one's face (neighbouring rows are usually near one
    // another): a tighter start bound. The hint never changes an answer, only the work.
    constexpr int kRun = 32;
    const int runs = (n + kRun - 1) / kRun;
#pragma omp parallel for schedule(static) if (n > 256)
    for (int r = 0; r < runs; ++r) {
        int hint = -1;
        for (int i = r * kRun; i < std::min(n, (r + 1) * kRun); ++i) {
            out[i] = closest(points.row(i).transpose(), hint);
            hint = out[i].point.face;
        }
    }
    return out;
}

ClosestPointTree::Hit ClosestPointTree::closestWithin(const Eigen::Vector3d& p, double maxDistance, int hintFace) const {
    if (isEmpty() || !(maxDistance >= 0)) {
        Hit hit;
        hit.squaredDistance = std::numeric_limits<double>::infinity();
        return hit;
    }
    const int hintTri = hintFace >= 0 && hintFace < static_cast<int>(m_impl->triangleOf.size()) ? m_impl->triangleOf[hintFace] : -1;
    return m_impl->nearest(p, maxDistance * maxDistance, hintTri);
}

std::vector<int> ClosestPointTree::facesNear(const Eigen::Vector3d& p, double radius) const {
    std::vector<int> out;
    if (isEmpty() || !(radius >= 0)) return out;
    Box query;
    query.add(p - Eigen::Vector3d::Constant(radius));
    query.add(p + Eigen::Vector3d::Constant(radius));
    const Impl& im = *m_impl;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const Node& node = im.nodes[stack.back()];
        stack.pop_back();
        if (!node.box.meets(query)) continue;
        if (node.count == 0) {
            stack.push_back(node.first + 1);
            stack.push_back(node.first);
            continue;
        }
        for (int i = node.first; i < node.first + node.count; ++i) {
            Box b;
            for (const auto& c : im.corners[i]) b.add(c);
            if (b.meets(query)) out.push_back(im.faceOf[i]);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

Eigen::Vector3d closestBarycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                   const Eigen::Vector3d& p) {
    // Ericson, Real-Time Collision Detection, 5.1.5: region tests in his order, robust for skinny triangles.
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a, bp = p - b, cp = p - c;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap), d3 = ab.dot(bp), d4 = ac.dot(bp), d5 = ab.dot(cp), d6 = ac.dot(cp);
    const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    // The point at `t` from corner `from` to corner `to`.
    const auto onEdge = [](double t, int from, int to) {
        Eigen::Vector3d bary = Eigen::Vector3d::Zero();
        bary[from] = 1 - t;
        bary[to] = t;
        return bary;
    };
    if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
    if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return onEdge(d1 / (d1 - d3), 0, 1);
    if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return onEdge(d2 / (d2 - d6), 0, 2);
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return onEdge((d4 - d3) / ((d4 - d3) + (d5 - d6)), 1, 2);
    const double denom = va + vb + vc;
    if (!(denom > 0)) return {1, 0, 0};
    const double v = vb / denom, w = vc / denom;
    return {1 - v - w, v, w};
}

}  // namespace rt
