#include "core/mesh/subdivide_character.h"

#include <algorithm>
#include <map>
#include <utility>

namespace rt {

namespace {

/// Writes the weighted average of vertices `from` (weights `w`) of `in` as vertex `v` of `out`.
class Interpolator {
public:
    Interpolator(const Mesh& in, Mesh& out, int vertices) : m_in(in), m_out(out) {
        out.V.resize(vertices, 3);
        if (in.N.rows() == in.V.rows()) out.N.resize(vertices, 3);
        if (in.UV.rows() == in.V.rows()) out.UV.resize(vertices, 2);
        if (!in.skin.isEmpty()) out.skin.weights.assign(vertices, {});
    }

    void set(int v, const int* from, int count) {
        const double w = 1.0 / count;
        Eigen::RowVector3d p = Eigen::RowVector3d::Zero(), n = Eigen::RowVector3d::Zero();
        Eigen::RowVector2d uv = Eigen::RowVector2d::Zero();
        std::map<int, double> weights;
        for (int i = 0; i < count; ++i) {
            p += w * m_in.V.row(from[i]);
            if (m_out.N.rows()) n += w * m_in.N.row(from[i]);
            if (m_out.UV.rows()) uv += w * m_in.UV.row(from[i]);
            if (!m_out.skin.isEmpty())
                for (const Influence& inf : m_in.skin.weights[from[i]]) weights[inf.joint] += w * inf.weight;
        }
        m_out.V.row(v) = p;
        if (m_out.N.rows()) m_out.N.row(v) = n.norm() > 0 ? Eigen::RowVector3d(n.normalized()) : n;
        if (m_out.UV.rows()) m_out.UV.row(v) = uv;
        if (!m_out.skin.isEmpty()) {
            auto& list = m_out.skin.weights[v];
            for (const auto& [joint, weight] : weights) list.push_back({joint, weight});
            std::stable_sort(list.begin(), list.end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
        }
    }

    /// The unchanged original vertices.
    void copyOriginals() {
        const int n = m_in.vertexCount();
        m_out.V.topRows(n) = m_in.V;
        if (m_out.N.rows()) m_out.N.topRows(n) = m_in.N;
        if (m_out.UV.rows()) m_out.UV.topRows(n) = m_in.UV;
        if (!m_out.skin.isEmpty()) std::copy(m_in.skin.weights.begin(), m_in.skin.weights.end(), m_out.skin.weights.begin());
    }

private:
    const Mesh& m_in;
    Mesh& m_out;
};

Mesh withoutVertexData(const Mesh& in) {
    Mesh out;
    out.name = in.name;
    out.material = in.material;
    return out;
}

Mesh midpointOnce(const Mesh& in) {
    std::vector<std::pair<int, int>> parents;
    const int n = in.vertexCount();
    Mesh out = withoutVertexData(in);
    out.F = subdivideMidpoint(TriMesh{in.V, in.F}, &parents).F;
    Interpolator interp(in, out, n + static_cast<int>(parents.size()));
    interp.copyOriginals();
    for (size_t i = 0; i < parents.size(); ++i) {
        const int from[2] = {parents[i].first, parents[i].second};
        interp.set(n + static_cast<int>(i), from, 2);
    }
    return out;
}

Mesh centroidOnce(const Mesh& in) {
    const int n = in.vertexCount();
    Mesh out = withoutVertexData(in);
    out.F.resize(3 * in.faceCount(), 3);
    Interpolator interp(in, out, n + in.faceCount());
    interp.copyOriginals();
    for (int f = 0; f < in.faceCount(); ++f) {
        const int a = in.F(f, 0), b = in.F(f, 1), c = in.F(f, 2), d = n + f;
        const int from[3] = {a, b, c};
        interp.set(d, from, 3);
        out.F.row(3 * f) << a, b, d;
        out.F.row(3 * f + 1) << b, c, d;
        out.F.row(3 * f + 2) << c, a, d;
    }
    return out;
}

}  // namespace

Mesh subdivideMesh(const Mesh& mesh, int midpointLevels, int centroidSplits) {
    Mesh m = mesh;
    for (int i = 0; i < midpointLevels; ++i) m = midpointOnce(m);
    for (int i = 0; i < centroidSplits; ++i) m = centroidOnce(m);
    return m;
}

Character subdivideCharacter(const Character& character, int midpointLevels, int centroidSplits) {
    Character out = character;
    for (Mesh& m : out.meshes) m = subdivideMesh(m, midpointLevels, centroidSplits);
    return out;
}

}  // namespace rt
