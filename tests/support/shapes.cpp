#include "tests/support/shapes.h"

#include <cmath>

namespace rt::test {

TriMesh cylinder(double radius, double length, int segments, int rings) {
    TriMesh m;
    const int ringVerts = segments;
    m.V.resize((rings + 1) * ringVerts + 2, 3);
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double a = 2 * M_PI * s / segments;
            m.V.row(r * ringVerts + s) << radius * std::cos(a), length * r / rings, radius * std::sin(a);
        }
    const int bottom = (rings + 1) * ringVerts, top = bottom + 1;
    m.V.row(bottom) << 0, 0, 0;
    m.V.row(top) << 0, length, 0;
    std::vector<Eigen::Vector3i> f;
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const int a = r * ringVerts + s, b = r * ringVerts + (s + 1) % segments;
            const int c = a + ringVerts, d = b + ringVerts;
            f.emplace_back(a, c, b);
            f.emplace_back(b, c, d);
        }
    for (int s = 0; s < segments; ++s) {
        f.emplace_back(bottom, s, (s + 1) % segments);
        f.emplace_back(top, rings * ringVerts + (s + 1) % segments, rings * ringVerts + s);
    }
    m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
    for (size_t i = 0; i < f.size(); ++i) m.F.row(i) = f[i].transpose();
    return m;
}

TriMesh icosphere(double r, int subdivisions) {
    const double t = (1 + std::sqrt(5.0)) / 2;
    TriMesh m;
    m.V.resize(12, 3);
    m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1,
        -t, 0, 1;
    m.F.resize(20, 3);
    m.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4,
        2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
    for (int i = 0; i < subdivisions; ++i) m = subdivideMidpoint(m);
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) = r * m.V.row(i).normalized();
    return m;
}

Character twoBoneCylinder(int segments, int rings, double length) {
    Character ch;
    ch.sourcePath = "two_bone_cylinder";
    const TriMesh tm = cylinder(0.25, length, segments, rings);
    Mesh m;
    m.name = "cylinder";
    m.V = tm.V;
    m.F = tm.F;
    m.N = vertexNormals(tm);
    m.UV.resize(m.V.rows(), 2);
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.UV.row(i) << 0.5 + 0.5 * m.V(i, 0), m.V(i, 1) / length;
    Joint root{"root", -1};
    root.localBind.setIdentity();
    Joint tip{"tip", 0};
    tip.localBind.setIdentity();
    tip.localBind(1, 3) = length / 2;
    ch.skeleton.joints = {root, tip};
    ch.skeleton.updateGlobalsFromLocals();
    m.skin.weights.resize(m.V.rows());
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
        const double y = m.V(i, 1) / length;                            // 0..1
        const double w = std::clamp((y - 0.35) / 0.3, 0.0, 1.0);       // blend over the middle 30%
        if (w < 1) m.skin.weights[i].push_back({0, 1 - w});
        if (w > 0) m.skin.weights[i].push_back({1, w});
    }
    m.skin.normalize();
    ch.meshes.push_back(m);
    Animation bend;
    bend.name = "bend";
    bend.duration = 1.0;
    JointTrack t;
    t.joint = 1;
    for (int k = 0; k <= 10; ++k) {
        const double time = k / 10.0;
        t.rotation.push_back({time, Eigen::Quaterniond(Eigen::AngleAxisd(time * M_PI / 2, Eigen::Vector3d::UnitZ()))});
    }
    t.translation.push_back({0.0, Eigen::Vector3d(0, length / 2, 0)});
    bend.tracks.push_back(t);
    ch.animations.push_back(bend);
    return ch;
}

Character staticCopy(const Character& character) {
    Character out = staticCharacter(character);
    out.sourcePath = character.sourcePath + "(static)";
    return out;
}

}  // namespace rt::test
