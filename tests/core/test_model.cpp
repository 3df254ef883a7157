// The character model: skinning, skeleton bookkeeping, welding, on known shapes and the samples.
#include <QtTest>

#include <map>
#include <random>

#include "core/io/character_io.h"
#include "core/mesh/point_grid.h"
#include "core/mesh/subdivide_character.h"
#include "core/mesh/skinning.h"
#include "tests/support/shapes.h"

using namespace rt;

class TestModel : public QObject {
    Q_OBJECT
private slots:
    void pointGridFindsTheNearestPoint();
    void bindPoseReproducesRestPositions_data();
    void bindPoseReproducesRestPositions();
    void twoBoneBendMovesTipOnly();
    void sampleInterpolatesBetweenKeys();
    void localsAndGlobalsAgree();
    void limitInfluencesKeepsLargestAndNormalises();
    void weldJoinsSeamVertices();
    void subdivideQuadruplesFaces();
    void subdivideCharacterInterpolatesTheRig();
    void insideMidpointIsTheMiddleOfTheChord();
};

void TestModel::bindPoseReproducesRestPositions_data() {
    QTest::addColumn<QString>("file");
    for (const char* f : {"m_naked.gltf", "f_dress.gltf", "m_robe.gltf", "horse_celtic.gltf"})
        QTest::newRow(f) << QString(RT_SAMPLES_DIR "/") + f;
    QTest::newRow("BCN_Epileptic.X") << "/usr/share/assimp/models/X/BCN_Epileptic.X";
    QTest::newRow("animation_with_skeleton.fbx") << "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
    QTest::newRow("simple_skin.gltf") << "/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf";
}

void TestModel::bindPoseReproducesRestPositions() {
    QFETCH(QString, file);
    const Character ch = loadCharacter(file.toStdString());
    QVERIFY(ch.isRigged());
    const double diag = ch.bounds().diagonal().norm();
    const auto posed = poseCharacter(ch, -1, 0.0);
    for (size_t m = 0; m < ch.meshes.size(); ++m) {
        const double err = (posed[m] - ch.meshes[m].V).rowwise().norm().maxCoeff();
        QVERIFY2(err <= 1e-5 * diag, qPrintable(QString("mesh %1: max error %2, diagonal %3").arg(m).arg(err).arg(diag)));
    }
}

void TestModel::twoBoneBendMovesTipOnly() {
    const Character ch = test::twoBoneCylinder();
    const auto bent = poseCharacter(ch, 0, 1.0);  // tip rotated 90° about Z around (0, 1, 0)
    const Mesh& m = ch.meshes[0];
    int checkedTop = 0, checkedBottom = 0;
    for (int v = 0; v < m.vertexCount(); ++v) {
        const Eigen::Vector3d rest = m.V.row(v).transpose();
        const Eigen::Vector3d now = bent[0].row(v).transpose();
        if (rest.y() < 0.6) {  // fully on "root": unmoved
            QVERIFY((now - rest).norm() < 1e-12);
            ++checkedBottom;
        } else if (rest.y() > 1.4) {  // fully on "tip": rotated about the joint at y=1
            const Eigen::Vector3d rel = rest - Eigen::Vector3d(0, 1, 0);
            const Eigen::Vector3d expected = Eigen::Vector3d(0, 1, 0) + Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * rel;
            QVERIFY((now - expected).norm() < 1e-9);
            ++checkedTop;
        }
    }
    QVERIFY(checkedTop > 10);
    QVERIFY(checkedBottom > 10);
}

void TestModel::sampleInterpolatesBetweenKeys() {
    const Character ch = test::twoBoneCylinder();
    const auto local = sampleLocalPose(ch.skeleton, ch.animations[0], 0.25);
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(local[1].block<3, 3>(0, 0)));
    QCOMPARE(qRound(aa.angle() * 180 / M_PI * 1000), qRound(22.5 * 1000));
    // Before the first key and after the last, the pose holds.
    const auto after = sampleLocalPose(ch.skeleton, ch.animations[0], 5.0);
    QVERIFY(after[1].isApprox(sampleLocalPose(ch.skeleton, ch.animations[0], 1.0)[1]));
}

void TestModel::localsAndGlobalsAgree() {
    Character ch = loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf");
    Skeleton sk = ch.skeleton;
    sk.updateGlobalsFromLocals();
    for (int j = 0; j < sk.jointCount(); ++j) {
        QVERIFY(sk.joints[j].parent < j);
        QVERIFY((sk.joints[j].globalBind - ch.skeleton.joints[j].globalBind).norm() < 1e-9);
        QVERIFY((sk.joints[j].globalBind * sk.joints[j].inverseBind - Eigen::Matrix4d::Identity()).norm() < 1e-9);
    }
    QCOMPARE(sk.find("hip"), 0);
    QCOMPARE(sk.find("no such joint"), -1);
}

void TestModel::limitInfluencesKeepsLargestAndNormalises() {
    Skin s;
    s.weights = {{{0, 0.1}, {1, 0.4}, {2, 0.2}, {3, 0.3}}, {}};
    s.limitInfluences(2);
    QCOMPARE(int(s.weights[0].size()), 2);
    QCOMPARE(s.weights[0][0].joint, 1);
    QCOMPARE(s.weights[0][1].joint, 3);
    QVERIFY(std::abs(s.weights[0][0].weight - 0.4 / 0.7) < 1e-12);
    QVERIFY(s.weights[1].empty());
    QCOMPARE(s.maxInfluenceCount(), 2);
}

void TestModel::weldJoinsSeamVertices() {
    // Two triangles sharing an edge but stored with split (duplicated) vertices, as at a UV seam.
    Character ch;
    Mesh m;
    m.V.resize(6, 3);
    m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
    m.F.resize(2, 3);
    m.F << 0, 1, 2, 3, 4, 5;
    ch.meshes.push_back(m);
    const WeldedSurface s = weldSurface(ch);
    QCOMPARE(s.mesh.vertexCount(), 4);
    QCOMPARE(s.mesh.faceCount(), 2);
    QCOMPARE(s.welded(0, 1), s.welded(0, 3));
    QCOMPARE(s.welded(0, 2), s.welded(0, 5));
    for (int v = 0; v < 6; ++v) QVERIFY((s.mesh.V.row(s.welded(0, v)) - m.V.row(v)).norm() == 0);
    // The samples: welding makes a closed-ish body with fewer vertices and every face kept.
    const Character naked = loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf");
    const WeldedSurface ns = weldSurface(naked);
    QVERIFY(ns.mesh.vertexCount() < naked.vertexCount());
    QCOMPARE(ns.mesh.faceCount() + ns.droppedFaces, naked.faceCount());
}

void TestModel::subdivideQuadruplesFaces() {
    const TriMesh c = test::cylinder(1, 1, 8, 2);
    const TriMesh s = subdivideMidpoint(c);
    QCOMPARE(s.faceCount(), 4 * c.faceCount());
    // Euler characteristic is preserved (closed cylinder = sphere: V - E + F = 2).
    const int e = (3 * s.faceCount()) / 2;
    QCOMPARE(s.vertexCount() - e + s.faceCount(), 2);
    QVERIFY(std::abs(faceAreas(s).sum() - faceAreas(c).sum()) < 1e-9);
}

// Issue 13's detailed pairs: the same surface, the original vertices first and unchanged, every new vertex
// the average of its parents (position, normal direction, weights summing to 1), skeleton and clips kept.
void TestModel::subdivideCharacterInterpolatesTheRig() {
    const Character ch = loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf");
    const Character fine = subdivideCharacter(ch, 1, 1);
    QCOMPARE(fine.skeleton.jointCount(), ch.skeleton.jointCount());
    QCOMPARE(fine.animations.size(), ch.animations.size());
    QCOMPARE(fine.meshes.size(), ch.meshes.size());
    for (size_t m = 0; m < ch.meshes.size(); ++m) {
        const Mesh &a = ch.meshes[m], &b = fine.meshes[m];
        QCOMPARE(b.faceCount(), 12 * a.faceCount());
        QVERIFY(b.V.topRows(a.vertexCount()) == a.V);
        QVERIFY(std::abs(faceAreas(TriMesh{b.V, b.F}).sum() - faceAreas(TriMesh{a.V, a.F}).sum()) < 1e-9 * faceAreas(TriMesh{a.V, a.F}).sum());
        QCOMPARE(static_cast<int>(b.skin.weights.size()), b.vertexCount());
        for (int v = 0; v < b.vertexCount(); ++v) {
            double sum = 0;
            for (const Influence& inf : b.skin.weights[v]) sum += inf.weight;
            QVERIFY2(std::abs(sum - 1) < 1e-9, qPrintable(QString("vertex %1: weights sum to %2").arg(v).arg(sum)));
            if (b.N.rows()) QVERIFY(std::abs(b.N.row(v).norm() - 1) < 1e-9 || b.N.row(v).norm() == 0);
        }
    }
    // One midpoint level alone: vertex n + i is the midpoint of the edge subdivideMidpoint reports.
    const Mesh& a = ch.meshes[0];
    std::vector<std::pair<int, int>> parents;
    subdivideMidpoint(TriMesh{a.V, a.F}, &parents);
    const Mesh half = subdivideMesh(a, 1);
    for (size_t i = 0; i < parents.size(); i += 17) {
        const auto [p, q] = parents[i];
        const int v = a.vertexCount() + static_cast<int>(i);
        QVERIFY((half.V.row(v) - 0.5 * (a.V.row(p) + a.V.row(q))).norm() < 1e-12);
        std::map<int, double> expected;
        for (const Influence& inf : a.skin.weights[p]) expected[inf.joint] += 0.5 * inf.weight;
        for (const Influence& inf : a.skin.weights[q]) expected[inf.joint] += 0.5 * inf.weight;
        QCOMPARE(half.skin.weights[v].size(), expected.size());
        for (const Influence& inf : half.skin.weights[v]) QVERIFY(std::abs(inf.weight - expected[inf.joint]) < 1e-12);
    }
}

QTEST_GUILESS_MAIN(TestModel)
void TestModel::insideMidpointIsTheMiddleOfTheChord() {
    // A cylinder of radius 0.5 along +Y (y 0..4). A ray along -Z from the front passes through it: the point
    // is the middle of the chord, on the axis plane z = 0, at the ray's x and y.
    const TriMesh c = test::cylinder(0.5, 4, 64, 8);
    const auto mid = insideMidpoint(c, Eigen::Vector3d(0.2, 1.3, 5), Eigen::Vector3d(0, 0, -2));
    QVERIFY(mid);
    QVERIFY(std::abs(mid->z()) < 1e-3);  // the polygon is symmetric about z = 0 (64 segments)
    QVERIFY(std::abs(mid->x() - 0.2) < 1e-12 && std::abs(mid->y() - 1.3) < 1e-12);
    // Through a vertex ring and exactly through vertices (edges shared by triangles): counted once.
    const auto ring = insideMidpoint(c, Eigen::Vector3d(0, 2, 5), Eigen::Vector3d(0, 0, -1));
    QVERIFY(ring && std::abs(ring->z()) < 1e-3 && std::abs(ring->y() - 2) < 1e-12);
    // Along the axis from below: entry at the bottom cap, exit at the top: the middle is y = 2.
    const auto axis = insideMidpoint(c, Eigen::Vector3d(0.1, -3, 0.05), Eigen::Vector3d(0, 1, 0));
    QVERIFY(axis && std::abs(axis->y() - 2) < 1e-9);
    // From inside: the one hit ahead.
    const auto inside = insideMidpoint(c, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0));
    QVERIFY(inside && std::abs(inside->x() - 0.5) < 0.01);
    // Two legs on one ray: the first one's middle (not between the legs, not the far leg).
    const auto shifted = [](TriMesh m, const Eigen::Vector3d& by) {
        m.V.rowwise() += by.transpose();
        return m;
    };
    const auto merged = [](const TriMesh& a, const TriMesh& b) {
        TriMesh m;
        m.V.resize(a.vertexCount() + b.vertexCount(), 3);
        m.V << a.V, b.V;
        m.F.resize(a.faceCount() + b.faceCount(), 3);
        m.F << a.F, (b.F.array() + a.vertexCount()).matrix();
        return m;
    };
    const TriMesh legs = merged(c, shifted(c, Eigen::Vector3d(0, 0, -3)));
    const auto first = insideMidpoint(legs, Eigen::Vector3d(0.1, 1, 5), Eigen::Vector3d(0, 0, -1));
    QVERIFY(first && std::abs(first->z()) < 1e-3);
    // A leg (radius 0.5) inside a robe (radius 1.5, centred 0.6 behind it): the leg's middle, not the
    // middle of the gap between cloth and skin nor of the robe.
    const TriMesh robe = merged(shifted(test::cylinder(1.5, 4, 64, 8), Eigen::Vector3d(0, 0, -0.6)), c);
    const auto leg = insideMidpoint(robe, Eigen::Vector3d(0.1, 1.5, 5), Eigen::Vector3d(0, 0, -1));
    QVERIFY(leg && std::abs(leg->z()) < 1e-3);
    // Inward-facing triangles (inconsistent with a solid): the first hit and the next one.
    TriMesh flipped = c;
    flipped.F.col(1).swap(flipped.F.col(2));
    const auto back = insideMidpoint(flipped, Eigen::Vector3d(0.2, 1.3, 5), Eigen::Vector3d(0, 0, -2));
    QVERIFY(back && std::abs(back->z()) < 1e-3);
    // Missing it, or a bad ray: nothing.
    QVERIFY(!insideMidpoint(c, Eigen::Vector3d(2, 1, 5), Eigen::Vector3d(0, 0, -1)));
    QVERIFY(!insideMidpoint(c, Eigen::Vector3d(0, 1, 5), Eigen::Vector3d(0, 0, 0)));
    QVERIFY(!insideMidpoint(c, Eigen::Vector3d(0, 1, 5), Eigen::Vector3d(0, 0, std::nan(""))));
    QVERIFY(!insideMidpoint(TriMesh{}, Eigen::Vector3d(0, 1, 5), Eigen::Vector3d(0, 0, -1)));
}

void TestModel::pointGridFindsTheNearestPoint() {
    // Against brute force, at three scales: the grid's answer is the nearest point within the radius, or -1.
    std::mt19937 rng(7);
    for (double scale : {0.01, 1.0, 100.0}) {
        std::uniform_real_distribution<double> u(-scale, scale);
        std::vector<Eigen::Vector3d> points(500);
        for (auto& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
        PointGrid grid;
        grid.build(points, 0.05 * scale);
        int found = 0;
        for (int q = 0; q < 300; ++q) {
            const Eigen::Vector3d x(1.3 * u(rng), 1.3 * u(rng), 1.3 * u(rng));
            const double radius = 0.3 * scale;
            int best = -1;
            double bd = radius * radius;
            for (int i = 0; i < static_cast<int>(points.size()); ++i)
                if ((points[i] - x).squaredNorm() < bd) bd = (points[i] - x).squaredNorm(), best = i;
            QCOMPARE(grid.nearest(x, radius), best);
            found += best >= 0;
        }
        QVERIFY(found > 100 && found < 300);  // both kinds of answer were tested
    }
    // Points spread far apart for their cell (a box of 10^18 cells): the grid takes larger cells and still
    // answers the nearest point; with no points, -1.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> spread(300);
    for (auto& p : spread) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
    spread.push_back(Eigen::Vector3d(1e4, 1e4, 1e4));
    PointGrid grid;
    grid.build(spread, 1e-2);
    for (int q = 0; q < 100; ++q) {
        const Eigen::Vector3d x(u(rng), u(rng), u(rng));
        int best = -1;
        double bd = 0.25;
        for (int i = 0; i < static_cast<int>(spread.size()); ++i)
            if ((spread[i] - x).squaredNorm() < bd) bd = (spread[i] - x).squaredNorm(), best = i;
        QCOMPARE(grid.nearest(x, 0.5), best);
    }
    QCOMPARE(grid.nearest(Eigen::Vector3d(1e4, 1e4, 1e4 + 0.1), 0.5), 300);
    const std::vector<Eigen::Vector3d> none;
    grid.build(none, 1.0);
    QCOMPARE(grid.nearest(Eigen::Vector3d::Zero(), 10.0), -1);
}

#include "test_model.moc"
