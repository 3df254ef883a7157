#include "core/mesh/mesh_parts.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>

namespace rt {

namespace {

class UnionFind {
public:
    explicit UnionFind(int n) : m_parent(n) { std::iota(m_parent.begin(), m_parent.end(), 0); }
    int find(int a) {
        while (m_parent[a] != a) a = m_parent[a] = m_parent[m_parent[a]];
        return a;
    }
    void join(int a, int b) {
        a = find(a), b = find(b);
        if (a != b) m_parent[std::max(a, b)] = std::min(a, b);
    }

private:
    std::vector<int> m_parent;
};

/// One face's use of an edge by position: ends a < b, the face's third position, its direction.
struct EdgeUse {
    int a, b, third;
    bool forward;  ///< the face runs a → b
    int face;
    double angle = 0;  ///< of the third position around the edge (a → b as axis)
};

/// Joins the faces of one position edge (uses [first, last)) by the rule of the header.
void joinAcrossEdge(std::vector<EdgeUse>& uses, size_t first, size_t last, const Eigen::MatrixX3d& P,
                    UnionFind& faces) {
    if (last - first == 2) {
        // A seam, or the rim of a double-sided sheet (coincident, opposite winding); the same face twice
        // (a layer lying on a sheet) joins nothing.
        const EdgeUse &x = uses[first], &y = uses[first + 1];
        if (x.third != y.third || x.forward != y.forward) faces.join(x.face, y.face);
        return;
    }
    // Three or more faces: sort them around the edge. A face running a → b faces towards increasing
    // angle (its normal is ∝ axis × its direction from the edge). The wedge between a face facing back
    // and the next face facing on is inside one solid: those two are joined.
    const Eigen::Vector3d pa = P.row(uses[first].a).transpose(),
                          axis = (P.row(uses[first].b).transpose() - pa).normalized();
    Eigen::Index k;
    axis.cwiseAbs().minCoeff(&k);
    const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::Unit(k)).normalized(), v = axis.cross(u);
    for (size_t i = first; i < last; ++i) {
        const Eigen::Vector3d w = P.row(uses[i].third).transpose() - pa;
        const Eigen::Vector3d across = w - w.dot(axis) * axis;
        if (!(across.norm() > 1e-9 * w.norm())) return;  // a sliver along the edge: no direction to sort by
        uses[i].angle = std::atan2(across.dot(v), across.dot(u));
    }
    // Coincident faces (equal angle) facing on come before those facing back: touching solids leave an
    // empty wedge between their coincident faces. Two coincident faces facing the same way (a layer lying
    // on a surface) cannot be told apart: nothing is joined.
    std::sort(uses.begin() + first, uses.begin() + last, [](const EdgeUse& x, const EdgeUse& y) {
        return x.angle != y.angle ? x.angle < y.angle : x.forward > y.forward;
    });
    for (size_t i = first + 1; i < last; ++i)
        if (uses[i].angle == uses[i - 1].angle && uses[i].forward == uses[i - 1].forward) return;
    for (size_t i = first; i < last; ++i) {
        const EdgeUse& x = uses[i];
        const EdgeUse& y = uses[i + 1 < last ? i + 1 : first];
        if (!x.forward && y.forward) faces.join(x.face, y.face);
    }
}

}  // namespace

MeshParts findMeshParts(const Eigen::MatrixX3i& F, const std::vector<int>& positionOf, const Eigen::MatrixX3d& P) {
    const int nf = static_cast<int>(std::max<Eigen::Index>(F.rows(), 0));
    const int nv = static_cast<int>(positionOf.size());
    UnionFind faces(std::max(nf, 1));

    // Faces sharing a vertex index.
    std::vector<int> firstFaceOf(nv, -1);
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            int& first = firstFaceOf[F(f, k)];
            if (first < 0)
                first = f;
            else
                faces.join(first, f);
        }

    // Faces sharing a manifold edge by position.
    std::vector<EdgeUse> uses;
    uses.reserve(3 * static_cast<size_t>(static_cast<unsigned>(nf)));
    for (int f = 0; f < nf; ++f) {
        const std::array<int, 3> p = {positionOf[F(f, 0)], positionOf[F(f, 1)], positionOf[F(f, 2)]};
        if (p[0] == p[1] || p[1] == p[2] || p[0] == p[2]) continue;  // degenerate by position
        for (int k = 0; k < 3; ++k) {
            const int u = p[k], v = p[(k + 1) % 3], w = p[(k + 2) % 3];
            uses.push_back({std::min(u, v), std::max(u, v), w, u < v, f, 0.0});
        }
    }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
        return std::tie(x.a, x.b, x.third, x.face) < std::tie(y.a, y.b, y.third, y.face);
    });
    for (size_t first = 0; first < uses.size();) {
        size_t last = first + 1;
        while (last < uses.size() && uses[last].a == uses[first].a && uses[last].b == uses[first].b) ++last;
        joinAcrossEdge(uses, first, last, P, faces);
        first = last;
    }

    MeshParts out;
    out.partOfFace.assign(nf, -1);
    std::vector<int> label(std::max(nf, 1), -1);
    for (int f = 0; f < nf; ++f) {
        int& l = label[faces.find(f)];
        if (l < 0) l = out.count++;
        out.partOfFace[f] = l;
    }
    out.partOfVertex.assign(nv, -1);
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) out.partOfVertex[F(f, k)] = out.partOfFace[f];
    return out;
}

}  // namespace rt
