// Parts of a character (core/mesh/mesh_parts.h) and the weld inside parts, on known shapes and the samples.
#include <QtTest>
#include <map>
#include <tuple>

#include "core/io/character_io.h"
#include "core/mesh/mesh_parts.h"

using namespace rt;

namespace {

/// Axis-aligned box [lo, hi] with 12 outward triangles and 24 vertices (one per square corner, as
/// flat-shaded exports store it) or, `smooth`, its 8 corners; each square split along the same diagonal as
/// the coincident square of a neighbouring box (so touching boxes have coincident faces of opposite winding).
Mesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool smooth = false) {
    Mesh m;
    m.V.resize(24, 3);
    m.F.resize(12, 3);
    int v = 0, f = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int a = (axis + 1) % 3, b = (axis + 2) % 3;
            for (int k = 0; k < 4; ++k) {
                Eigen::Vector3d p;
                p[axis] = side ? hi[axis] : lo[axis];
                p[a] = (k == 1 || k == 2) ? hi[a] : lo[a];
                p[b] = (k >= 2) ? hi[b] : lo[b];
                m.V.row(v + k) = p.transpose();
            }
            // (a, b, axis) is right-handed: corners 0,1,2,3 run counter-clockwise seen from +axis.
            if (side)
                m.F.row(f++) << v, v + 1, v + 2, m.F.row(f++) << v, v + 2, v + 3;
            else
                m.F.row(f++) << v, v + 2, v + 1, m.F.row(f++) << v, v + 3, v + 2;
            v += 4;
        }
    if (!smooth) return m;
    Mesh c;
    c.V.resize(8, 3);
    c.F = m.F;
    for (int i = 0; i < 24; ++i) {
        const int corner = (m.V(i, 0) == hi[0]) + 2 * (m.V(i, 1) == hi[1]) + 4 * (m.V(i, 2) == hi[2]);
        c.V.row(corner) = m.V.row(i);
        for (int f = 0; f < 12; ++f)
            for (int k = 0; k < 3; ++k)
                if (m.F(f, k) == i) c.F(f, k) = corner;
    }
    return c;
}

Mesh joined(const Mesh& a, const Mesh& b) {
    Mesh m = a;
    m.V.conservativeResize(a.V.rows() + b.V.rows(), 3);
    m.V.bottomRows(b.V.rows()) = b.V;
    m.F.conservativeResize(a.F.rows() + b.F.rows(), 3);
    m.F.bottomRows(b.F.rows()) = b.F.array() + static_cast<int>(a.V.rows());
    return m;
}

Character characterOf(std::vector<Mesh> meshes) {
    Character ch;
    ch.meshes = std::move(meshes);
    return ch;
}

/// Number of distinct positions among all vertices (a pure position weld of exact duplicates).
int distinctPositions(const Character& ch) {
    std::map<std::tuple<double, double, double>, int> seen;
    for (const auto& m : ch.meshes)
        for (int v = 0; v < m.vertexCount(); ++v) seen.emplace(std::make_tuple(m.V(v, 0), m.V(v, 1), m.V(v, 2)), 0);
    return static_cast<int>(seen.size());
}

}  // namespace

class TestMeshParts : public QObject {
    Q_OBJECT
private slots:
    void partsOfSmallSoups_data();
    void partsOfSmallSoups();
    void touchingBoxesStayApart();
    void boxSplitAtItsSeamsIsOnePart();
    void doubleSidedSheetIsOnePart();
    void samplesWeldAsBefore_data();
    void samplesWeldAsBefore();
};

void TestMeshParts::partsOfSmallSoups_data() {
    QTest::addColumn<QString>("V");  // x y z; ...
    QTest::addColumn<QString>("F");  // a b c; ...
    QTest::addColumn<int>("parts");
    const QString quad = "0 0 0; 1 0 0; 0 1 0; 1 1 0";
    QTest::newRow("shared edge by index") << quad << "0 1 2; 1 3 2" << 1;
    QTest::newRow("seam: shared edge by position") << quad + "; 1 0 0; 0 1 0"
                                                   << "0 1 2; 4 3 5" << 1;
    QTest::newRow("shared vertex position only") << quad + "; 1 0 0; 2 0 0; 2 1 0"
                                                 << "0 1 2; 4 5 6" << 2;
    QTest::newRow("shared vertex index only") << quad + "; 2 0 0; 2 1 0"
                                              << "0 1 2; 1 4 5" << 1;
    // A fin standing on a seam (a rim touching a surface): three faces by position on one edge. Around
    // the edge the sheet's two faces enclose the wedge below (both face away from it) and join; the fin,
    // either way round, joins neither.
    const QString fin = quad + "; 1 0 0; 0 1 0; 1 0 0; 0 1 0; 0 0 1";
    QTest::newRow("fin on a seam") << fin << "0 1 2; 4 3 5; 6 8 7" << 2;
    QTest::newRow("fin on a seam, turned") << fin << "0 1 2; 4 3 5; 6 7 8" << 2;
    // Two coincident sheets with the same winding (a layer lying on a body): the edge pairing is ambiguous.
    QTest::newRow("coincident layer") << quad + "; 0 0 0; 1 0 0; 0 1 0; 1 1 0"
                                      << "0 1 2; 1 3 2; 4 5 6; 5 7 6" << 2;
    QTest::newRow("degenerate by position joins by index") << quad + "; 5 5 5; 5 5 5"
                                                           << "0 1 2; 1 3 2; 3 4 5" << 1;
}

void TestMeshParts::partsOfSmallSoups() {
    QFETCH(QString, V);
    QFETCH(QString, F);
    QFETCH(int, parts);
    // Positions are given exactly, so equal text is the weld.
    std::map<QString, int> posId;
    std::vector<int> positionOf;
    for (const QString& p : V.split(';'))
        positionOf.push_back(posId.emplace(p.simplified(), static_cast<int>(posId.size())).first->second);
    Eigen::MatrixX3d P(static_cast<Eigen::Index>(posId.size()), 3);
    for (const auto& [text, id] : posId) {
        const QStringList c = text.split(' ');
        P.row(id) << c[0].toDouble(), c[1].toDouble(), c[2].toDouble();
    }
    const QStringList faces = F.split(';');
    Eigen::MatrixX3i T(faces.size(), 3);
    for (int f = 0; f < faces.size(); ++f) {
        const QStringList c = faces[f].simplified().split(' ');
        for (int k = 0; k < 3; ++k) T(f, k) = c[k].toInt();
    }
    const MeshParts mp = findMeshParts(T, positionOf, P);
    QCOMPARE(mp.count, parts);
    QCOMPARE(mp.partOfFace.size(), size_t(faces.size()));
    QCOMPARE(mp.partOfFace[0], 0);
    for (int f = 0; f < faces.size(); ++f)
        for (int k = 0; k < 3; ++k) QCOMPARE(mp.partOfVertex[T(f, k)], mp.partOfFace[f]);
}

void TestMeshParts::touchingBoxesStayApart() {
    // Two smooth-shaded boxes stacked face to face (a box character's forearm and hand), in one mesh and as
    // two meshes: the contact square's edges have four faces, its diagonal two coincident caps of opposite
    // winding each side. Two parts; the 4 contact corners stay apart in the weld.
    const Mesh lower = box({0, 0, 0}, {1, 1, 1}, true), upper = box({0, 1, 0}, {1, 2, 1}, true);
    for (const Character& ch : {characterOf({lower, upper}), characterOf({joined(lower, upper)})}) {
        const WeldedSurface s = weldSurface(ch);
        QCOMPARE(s.partCount, 2);
        QCOMPARE(s.mesh.vertexCount(), 16);  // a position weld gives 12 (the 4 contact corners shared)
        QCOMPARE(s.keptApart, 4);
        QCOMPARE(s.mesh.faceCount(), 24);
        QCOMPARE(s.droppedFaces, 0);
        for (int v = 0; v < ch.vertexCount(); ++v) QCOMPARE(s.partOf[s.weldedOf[v]], v < 8 ? 0 : 1);
        for (int w = 0; w < s.mesh.vertexCount(); ++w) QCOMPARE(s.weldedOf[s.originalOf[w]], w);
    }
    // Flat-shaded, each square has its own vertices: a box is joined across its hard edges (two faces
    // each), and its contact cap to its own sides around the four-face edges of the contact (the wedge
    // inside the box), not to the other box's cap (coincident, opposite winding: the wedge between is empty).
    for (const Character& ch : {characterOf({box({0, 0, 0}, {1, 1, 1}), box({0, 1, 0}, {1, 2, 1})}),
                                characterOf({box({0, 1, 0}, {1, 2, 1}), box({0, 0, 0}, {1, 1, 1})})}) {
        const WeldedSurface s = weldSurface(ch);
        QCOMPARE(s.partCount, 2);
        QCOMPARE(s.mesh.vertexCount(), 16);
        QCOMPARE(s.keptApart, 4);
        for (int v = 0; v < ch.vertexCount(); ++v) QCOMPARE(s.partOf[s.weldedOf[v]], v / 24);
    }
    // Shifted apart by a hair more than the weld tolerance (1e-5 of the median edge, 1 here), the boxes are
    // two parts that never touched.
    Mesh apart = upper;
    apart.V.col(1).array() += 2e-5;
    const WeldedSurface s = weldSurface(characterOf({lower, apart}));
    QCOMPARE(s.partCount, 2);
    QCOMPARE(s.keptApart, 0);
    QCOMPARE(s.mesh.vertexCount(), 16);
}

void TestMeshParts::boxSplitAtItsSeamsIsOnePart() {
    // A flat-shaded box is one part (its 12 hard edges are seams by position, two faces each) and welds
    // into its 8 corners; split into two meshes (faces 0..5 and 6..11), still one part.
    const Mesh b = box({0, 0, 0}, {2, 1, 1});
    Mesh first = b, second = b;
    first.F = b.F.topRows(6);
    second.F = b.F.bottomRows(6);
    for (const Character& ch : {characterOf({b}), characterOf({first, second})}) {
        const WeldedSurface s = weldSurface(ch);
        QCOMPARE(s.partCount, 1);
        QCOMPARE(s.keptApart, 0);
        QCOMPARE(s.mesh.vertexCount(), 8);
    }
}

void TestMeshParts::doubleSidedSheetIsOnePart() {
    // A square sheet of two triangles, with a UV seam along its diagonal (split vertices), and the same
    // sheet turned over as its back (own vertices, opposite winding): interior edges have four faces in two
    // coincident classes, the rim two faces. One part, welded into the sheet's 4 corners.
    Mesh m;
    m.V.resize(12, 3);
    m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0,  // front, seam on 0-2
        0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0;     // back
    m.F.resize(4, 3);
    m.F << 0, 1, 2, 3, 4, 5, 6, 8, 7, 9, 11, 10;
    const WeldedSurface s = weldSurface(characterOf({m}));
    QCOMPARE(s.partCount, 1);
    QCOMPARE(s.mesh.vertexCount(), 4);
    QCOMPARE(s.mesh.faceCount(), 4);
}

void TestMeshParts::samplesWeldAsBefore_data() {
    QTest::addColumn<QString>("file");
    for (const char* f : {"m_naked.gltf", "f_dress.gltf", "m_robe.gltf", "horse_celtic.gltf", "m_naked.obj",
                          "f_dress.obj", "m_robe.obj", "horse_celtic.obj"})
        QTest::newRow(f) << QString(RT_SAMPLES_DIR "/") + f;
}

void TestMeshParts::samplesWeldAsBefore() {
    // Single-part (or never touching) characters weld purely by position, as before parts existed: their
    // marker files keep their indices.
    QFETCH(QString, file);
    const Character ch = loadCharacter(file.toStdString());
    const WeldedSurface s = weldSurface(ch);
    qInfo("%s: %d vertices, welded %d, %d parts, %d kept apart", qPrintable(file.section('/', -1)), ch.vertexCount(),
          s.mesh.vertexCount(), s.partCount, s.keptApart);
    QCOMPARE(s.keptApart, 0);
    QCOMPARE(s.mesh.vertexCount(), distinctPositions(ch));
    QCOMPARE(s.mesh.faceCount() + s.droppedFaces, ch.faceCount());
}

QTEST_GUILESS_MAIN(TestMeshParts)
#include "test_mesh_parts.moc"
