#include "core/mesh/mesh_parts.h"

#include <algorithm>
#include <array>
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
};

/// Joins the faces of one position edge (uses [first, last), sorted by `third`) by the rule of the header.
void joinAcrossEdge(const std::vector<EdgeUse>& uses, size_t first, size_t last, UnionFind& faces) {
    if (last - first == 2) {
        // A seam, or the rim of a double-sided sheet (coincident, opposite winding); the same face twice
        // (a layer lying on a sheet) joins nothing.
        const EdgeUse &x = uses[first], &y = uses[first + 1];
        if (x.third != y.third || x.forward != y.forward) faces.join(x.face, y.face);
        return;
    }
    size_t split = first + 1;
    while (split < last && uses[split].third == uses[first].third) ++split;
    if (split == last) return;  // one class: coincident faces only
    for (size_t i = split + 1; i < last; ++i)
        if (uses[i].third != uses[split].third) return;  // three or more classes: faces meet along a rim
    // Two classes of coincident faces: pair each face with the opposite-running faces of the other class.
    std::vector<std::array<size_t, 2>> pairs;
    std::vector<int> partners(last - first, 0);
    for (size_t i = first; i < split; ++i)
        for (size_t j = split; j < last; ++j)
            if (uses[i].forward != uses[j].forward) {
                pairs.push_back({i, j});
                ++partners[i - first], ++partners[j - first];
            }
    if (std::any_of(partners.begin(), partners.end(), [](int n) { return n != 1; })) return;  // ambiguous
    for (const auto& p : pairs) faces.join(uses[p[0]].face, uses[p[1]].face);
}

}  // namespace

MeshParts findMeshParts(const Eigen::MatrixX3i& F, const std::vector<int>& positionOf) {
    const int nf = static_cast<int>(std::max<Eigen::Index>(F.rows(), 0));
    const int nv = static_cast<int>(positionOf.size());
    UnionFind faces(std::max(nf, 1));

    // Faces sharing a vertex index.
    std::vector<int> firstFaceOf(nv, -1);
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            int& first = firstFaceOf[F(f, k)];
            if (first < 0) first = f;
            else faces.join(first, f);
        }

    // Faces sharing a manifold edge by position.
    std::vector<EdgeUse> uses;
    uses.reserve(3 * static_cast<size_t>(static_cast<unsigned>(nf)));
    for (int f = 0; f < nf; ++f) {
        const std::array<int, 3> p = {positionOf[F(f, 0)], positionOf[F(f, 1)], positionOf[F(f, 2)]};
        if (p[0] == p[1] || p[1] == p[2] || p[0] == p[2]) continue;  // degenerate by position
        for (int k = 0; k < 3; ++k) {
            const int u = p[k], v = p[(k + 1) % 3], w = p[(k + 2) % 3];
            uses.push_back({std::min(u, v), std::max(u, v), w, u < v, f});
        }
    }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
        return std::tie(x.a, x.b, x.third, x.face) < std::tie(y.a, y.b, y.third, y.face);
    });
    for (size_t first = 0; first < uses.size();) {
        size_t last = first + 1;
        while (last < uses.size() && uses[last].a == uses[first].a && uses[last].b == uses[first].b) ++last;
        joinAcrossEdge(uses, first, last, faces);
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
