#include "core/correspondence/closest_point.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <iterator>
#include <limits>
#include <vector>

namespace rt {
namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;
}  // namespace

struct ClosestPointTree::Impl {
    std::vector<Triangle> triangles;
    std::vector<int> faceOf;  // triangle → mesh face
    std::vector<int> triangleOf;  // mesh face → triangle or -1
    Tree tree;
    TriMesh mesh;
};

ClosestPointTree::ClosestPointTree() : m_impl(std::make_unique<Impl>()) {}
ClosestPointTree::~ClosestPointTree() = default;
ClosestPointTree::ClosestPointTree(ClosestPointTree&&) noexcept = default;
ClosestPointTree& ClosestPointTree::operator=(ClosestPointTree&&) noexcept = default;

void ClosestPointTree::build(const TriMesh& mesh) {
    m_impl = std::make_unique<Impl>();
    m_impl->mesh = mesh;
    m_impl->triangles.reserve(mesh.faceCount());
    m_impl->triangleOf.assign(mesh.faceCount(), -1);
    for (int f = 0; f < mesh.faceCount(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        // Zero-area faces make CGAL's projection degenerate; their neighbours cover the same points.
        if ((b - a).cross(c - a).squaredNorm() <= 0.0) continue;
        m_impl->triangles.emplace_back(Point(a.x(), a.y(), a.z()), Point(b.x(), b.y(), b.z()), Point(c.x(), c.y(), c.z()));
        m_impl->triangleOf[f] = static_cast<int>(m_impl->faceOf.size());
        m_impl->faceOf.push_back(f);
    }
    if (m_impl->triangles.empty()) return;
    m_impl->tree.insert(m_impl->triangles.begin(), m_impl->triangles.end());
    m_impl->tree.build();
    // The KD-tree behind unhinted queries is built lazily (on the first such query).
}

bool ClosestPointTree::isEmpty() const { return m_impl->triangles.empty(); }

ClosestPointTree::Hit ClosestPointTree::closest(const Eigen::Vector3d& p) const { return closest(p, -1); }

ClosestPointTree::Hit ClosestPointTree::closest(const Eigen::Vector3d& p, int hintFace) const {
    Hit hit;
    if (isEmpty()) {
        hit.squaredDistance = std::numeric_limits<double>::infinity();
        return hit;
    }
    const Point query(p.x(), p.y(), p.z());
    const int hintTri = hintFace >= 0 && hintFace < static_cast<int>(m_impl->triangleOf.size()) ? m_impl->triangleOf[hintFace] : -1;
    Tree::Point_and_primitive_id found;
    if (hintTri >= 0) {
        // The hint only bounds the search: any point of a primitive is a valid start.
        const Iterator it = m_impl->triangles.cbegin() + hintTri;
        found = m_impl->tree.closest_point_and_primitive(query, Tree::Point_and_primitive_id(it->vertex(0), it));
    } else {
        found = m_impl->tree.closest_point_and_primitive(query);
    }
    const auto& q = found.first;
    const auto& it = found.second;
    const int f = m_impl->faceOf[it - m_impl->triangles.cbegin()];
    const TriMesh& m = m_impl->mesh;
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    hit.point.face = f;
    hit.point.bary = closestBarycentric(a, b, c, Eigen::Vector3d(q.x(), q.y(), q.z()));
    hit.position = hit.point.bary[0] * a + hit.point.bary[1] * b + hit.point.bary[2] * c;
    hit.squaredDistance = (hit.position - p).squaredNorm();
    return hit;
}

ClosestPointTree::Hit ClosestPointTree::closestWithin(const Eigen::Vector3d& p, double maxDistance, int hintFace) const {
    Hit hit;
    hit.squaredDistance = std::numeric_limits<double>::infinity();
    if (isEmpty()) return hit;
    const Point query(p.x(), p.y(), p.z());
    // The search starts from the hint's distance: a hint face within range, else a sentinel point at
    // exactly maxDistance (returned unchanged when nothing is closer).
    const int hintTri = hintFace >= 0 && hintFace < static_cast<int>(m_impl->triangleOf.size()) ? m_impl->triangleOf[hintFace] : -1;
    Point start(p.x() + maxDistance, p.y(), p.z());
    Iterator startIt = m_impl->triangles.cbegin();
    bool sentinel = true;
    if (hintTri >= 0) {
        const Triangle& t = m_impl->triangles[hintTri];
        const auto toE = [](const Point& q) { return Eigen::Vector3d(q.x(), q.y(), q.z()); };
        const Eigen::Vector3d a = toE(t.vertex(0)), b = toE(t.vertex(1)), c = toE(t.vertex(2));
        const Eigen::Vector3d bc = closestBarycentric(a, b, c, p);
        const Eigen::Vector3d q = bc[0] * a + bc[1] * b + bc[2] * c;
        if ((q - p).norm() < maxDistance) {
            start = Point(q.x(), q.y(), q.z());
            startIt = m_impl->triangles.cbegin() + hintTri;
            sentinel = false;
        }
    }
    const auto found = m_impl->tree.closest_point_and_primitive(query, Tree::Point_and_primitive_id(start, startIt));
    if (sentinel && found.first == start) return hit;
    const int f = m_impl->faceOf[found.second - m_impl->triangles.cbegin()];
    const TriMesh& m = m_impl->mesh;
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    hit.point.face = f;
    hit.point.bary = closestBarycentric(a, b, c, p);
    hit.position = hit.point.bary[0] * a + hit.point.bary[1] * b + hit.point.bary[2] * c;
    hit.squaredDistance = (hit.position - p).squaredNorm();
    if (hit.squaredDistance > maxDistance * maxDistance) hit.squaredDistance = std::numeric_limits<double>::infinity();
    return hit;
}

std::vector<int> ClosestPointTree::facesNear(const Eigen::Vector3d& p, double radius) const {
    std::vector<int> out;
    if (isEmpty() || !(radius >= 0)) return out;
    const CGAL::Bbox_3 box(p.x() - radius, p.y() - radius, p.z() - radius, p.x() + radius, p.y() + radius, p.z() + radius);
    std::vector<Tree::Primitive_id> found;
    m_impl->tree.all_intersected_primitives(box, std::back_inserter(found));
    out.reserve(found.size());
    for (const auto& it : found) out.push_back(m_impl->faceOf[it - m_impl->triangles.cbegin()]);
    return out;
}

Eigen::Vector3d closestBarycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                   const Eigen::Vector3d& p) {
    // Ericson, Real-Time Collision Detection, 5.1.5: region tests, robust for skinny triangles.
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);
        return {1 - v, v, 0};
    }
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double w = d2 / (d2 - d6);
        return {1 - w, 0, w};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {0, 1 - w, w};
    }
    const double denom = va + vb + vc;
    if (!(denom > 0)) return {1, 0, 0};
    const double v = vb / denom, w = vc / denom;
    return {1 - v - w, v, w};
}

}  // namespace rt
