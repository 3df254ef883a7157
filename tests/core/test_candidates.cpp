// Markers module: P-center marker candidates and the marker file format.
#include <QtTest>

#include <QTemporaryDir>
#include <fstream>
#include <set>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/candidates.h"
#include "core/markers/marker_io.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

TriMesh welded(const char* name) {
    return weldSurface(loadCharacter(std::string(RT_SAMPLES_DIR "/") + name + ".gltf")).mesh;
}

std::string markerPath(const char* name) { return std::string(RT_TEST_DATA_DIR "/markers/") + name; }

}  // namespace

class TestCandidates : public QObject {
    Q_OBJECT
private slots:
    void headsAreDistinctAndClustersValid_data();
    void headsAreDistinctAndClustersValid();
    void coverageDecreasesWithCount();
    void reproduciblePerSeed();
    void componentsGetHeadsByArea();
    void geodesicDiffersFromEuclidean();
    void rejectsBadParameters();
    void markerRoundTrip();
    void markerIndexFallback();
    void sampleMarkerFilesMatchTheSamples_data();
    void sampleMarkerFilesMatchTheSamples();
    void loadRejectsBadFiles_data();
    void loadRejectsBadFiles();
};

void TestCandidates::headsAreDistinctAndClustersValid_data() {
    QTest::addColumn<bool>("geodesic");
    QTest::newRow("geodesic") << true;
    QTest::newRow("euclidean") << false;
}

void TestCandidates::headsAreDistinctAndClustersValid() {
    QFETCH(bool, geodesic);
    const TriMesh m = welded("m_naked");
    CandidateParams p;
    p.count = 50;
    p.geodesic = geodesic;
    const CandidateResult r = computeCandidates(m, p);
    QCOMPARE(int(r.heads.size()), 50);
    QCOMPARE(int(std::set<int>(r.heads.begin(), r.heads.end()).size()), 50);
    QCOMPARE(int(r.clusterOf.size()), m.vertexCount());
    for (size_t h = 0; h < r.heads.size(); ++h) QCOMPARE(r.clusterOf[r.heads[h]], int(h));
    for (int c : r.clusterOf) QVERIFY(c >= 0 && c < 50);
    QVERIFY(r.coverageRadius > 0);
    // Each vertex is no farther (Euclidean) from its head than the radius (geodesic >= Euclidean).
    for (int v = 0; v < m.vertexCount(); ++v)
        QVERIFY((m.V.row(v) - m.V.row(r.heads[r.clusterOf[v]])).norm() <= r.coverageRadius * (1 + 1e-9));
}

void TestCandidates::coverageDecreasesWithCount() {
    const TriMesh m = welded("f_dress");
    double last = std::numeric_limits<double>::infinity();
    for (int k : {5, 10, 25, 50, 100}) {
        CandidateParams p;
        p.count = k;
        const double r = computeCandidates(m, p).coverageRadius;
        QVERIFY2(r < last, qPrintable(QString("k=%1 radius %2 last %3").arg(k).arg(r).arg(last)));
        last = r;
    }
    // Gonzalez is a 2-approximation: with k heads it covers within twice the optimal radius; a much
    // larger k always gives a radius below half of k=5's.
    CandidateParams p5, p100;
    p5.count = 5;
    p100.count = 100;
    QVERIFY(computeCandidates(m, p100).coverageRadius < 0.5 * computeCandidates(m, p5).coverageRadius);
}

void TestCandidates::reproduciblePerSeed() {
    const TriMesh m = welded("m_robe");
    CandidateParams a, b;
    a.seed = b.seed = 42;
    QCOMPARE(computeCandidates(m, a).heads, computeCandidates(m, b).heads);
    b.seed = 43;
    QVERIFY(computeCandidates(m, a).heads.front() != computeCandidates(m, b).heads.front());
}

void TestCandidates::componentsGetHeadsByArea() {
    // Two spheres: radius 1 and radius 0.5 (a quarter of the area), far apart.
    TriMesh a = test::icosphere(1.0, 3), b = test::icosphere(0.5, 3);
    TriMesh m;
    m.V.resize(a.vertexCount() + b.vertexCount(), 3);
    m.V << a.V, (b.V.rowwise() + Eigen::RowVector3d(5, 0, 0));
    m.F.resize(a.faceCount() + b.faceCount(), 3);
    m.F << a.F, (b.F.array() + a.vertexCount()).matrix();
    CandidateParams p;
    p.count = 20;
    const CandidateResult r = computeCandidates(m, p);
    int onSmall = 0;
    for (int h : r.heads) onSmall += h >= a.vertexCount();
    QCOMPARE(onSmall, 4);  // 20 × 0.25/1.25
    for (int v = 0; v < m.vertexCount(); ++v)
        QCOMPARE(r.heads[r.clusterOf[v]] >= a.vertexCount(), v >= a.vertexCount());
    // Fewer heads than components: the larger component gets the head.
    p.count = 1;
    QVERIFY(computeCandidates(m, p).heads.front() < a.vertexCount());
}

void TestCandidates::geodesicDiffersFromEuclidean() {
    // On the body the geodesic radius is at least the Euclidean one.
    const TriMesh m = welded("m_naked");
    CandidateParams g, e;
    g.count = e.count = 25;
    e.geodesic = false;
    QVERIFY(computeCandidates(m, g).coverageRadius >= computeCandidates(m, e).coverageRadius);
}

void TestCandidates::rejectsBadParameters() {
    CandidateParams p;
    p.count = 0;
    QVERIFY_THROWS_EXCEPTION(InputError, computeCandidates(welded("m_naked"), p));
    QVERIFY_THROWS_EXCEPTION(InputError, computeCandidates(TriMesh{}, {}));
}

void TestCandidates::markerRoundTrip() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("m.json").toStdString();
    MarkerSet set;
    for (int i = 0; i < 4; ++i) {
        MarkerPair p;
        p.source = i;
        p.target = 10 + i;
        p.sourcePosition = Eigen::Vector3d(i, 0.5, -1.0 / 3);
        p.targetPosition = Eigen::Vector3d(0.1, i, 1e-17);
        p.name = i == 2 ? "" : "pair" + std::to_string(i);
        set.pairs.push_back(p);
    }
    MarkerFileInfo info;
    info.source = "a.gltf";
    info.target = "b.gltf";
    saveMarkers(set, path, info);
    MarkerFileInfo back;
    const MarkerSet loaded = loadMarkers(path, &back);
    QCOMPARE(back.source, info.source);
    QCOMPARE(back.target, info.target);
    QCOMPARE(loaded.size(), set.size());
    for (int i = 0; i < set.size(); ++i) {
        QCOMPARE(loaded.pairs[i].source, set.pairs[i].source);
        QCOMPARE(loaded.pairs[i].target, set.pairs[i].target);
        QCOMPARE(loaded.pairs[i].name, set.pairs[i].name);
        QVERIFY(loaded.pairs[i].sourcePosition == set.pairs[i].sourcePosition);  // exact: JSON keeps doubles
        QVERIFY(loaded.pairs[i].targetPosition == set.pairs[i].targetPosition);
    }
}

void TestCandidates::markerIndexFallback() {
    const TriMesh s = welded("m_naked"), t = welded("f_dress");
    MarkerSet set = loadMarkers(markerPath("m_naked_to_f_dress.json"));
    const MarkerSet original = set;
    set.pairs[0].source = 3;                   // wrong index, right position
    set.pairs[1].target = t.vertexCount() + 7;  // out of range
    QTemporaryDir dir;
    const std::string path = dir.filePath("moved.json").toStdString();
    saveMarkers(set, path);
    std::vector<std::string> warnings;
    const MarkerSet fixed = loadMarkers(path, s, t, &warnings);
    QCOMPARE(int(warnings.size()), 2);
    QVERIFY(QString::fromStdString(warnings[0]).contains("moved.json"));
    QVERIFY(QString::fromStdString(warnings[1]).contains("out of range"));
    QCOMPARE(fixed.pairs[0].source, original.pairs[0].source);
    QCOMPARE(fixed.pairs[1].target, original.pairs[1].target);
    for (int i = 2; i < fixed.size(); ++i) {
        QCOMPARE(fixed.pairs[i].source, original.pairs[i].source);
        QCOMPARE(fixed.pairs[i].target, original.pairs[i].target);
    }
}

void TestCandidates::sampleMarkerFilesMatchTheSamples_data() {
    QTest::addColumn<QString>("target");
    QTest::newRow("m_naked") << "m_naked";
    QTest::newRow("f_dress") << "f_dress";
    QTest::newRow("m_robe") << "m_robe";
}

void TestCandidates::sampleMarkerFilesMatchTheSamples() {
    QFETCH(QString, target);
    const TriMesh s = welded("m_naked"), t = welded(qPrintable(target));
    std::vector<std::string> warnings;
    const MarkerSet m = loadMarkers(markerPath(qPrintable("m_naked_to_" + target + ".json")), s, t, &warnings);
    QVERIFY(warnings.empty());
    QVERIFY(m.size() >= 20);
    std::set<std::string> names;
    for (const MarkerPair& p : m.pairs) names.insert(p.name);
    for (const char* n : {"head_top", "fingertip_L", "fingertip_R", "elbow_L", "shoulder_R", "chest", "back", "hip_L",
                          "knee_R", "toe_L", "heel_R", "hand_L"})
        QVERIFY2(names.count(n), n);
    // Left-side markers are at +X, right-side at -X, on both meshes.
    for (const MarkerPair& p : m.pairs) {
        if (p.name.size() < 2) continue;
        const std::string tail = p.name.substr(p.name.size() - 2);
        if (tail == "_L") QVERIFY(p.sourcePosition.x() > 0 && p.targetPosition.x() > 0);
        if (tail == "_R") QVERIFY(p.sourcePosition.x() < 0 && p.targetPosition.x() < 0);
    }
}

void TestCandidates::loadRejectsBadFiles_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("expected");
    QTest::newRow("missing") << "does_not_exist.json" << "cannot open";
    QTest::newRow("empty") << "empty.json" << "not a valid JSON";
    QTest::newRow("truncated") << "truncated.json" << "not a valid JSON";
    QTest::newRow("array") << "array.json" << "not a marker file";
    QTest::newRow("wrong format") << "wrong_format.json" << "not a marker file";
    QTest::newRow("format not a string") << "format_number.json" << "not a marker file";
    QTest::newRow("future version") << "future_version.json" << "unsupported marker file version 99";
    QTest::newRow("no pairs") << "no_pairs.json" << "no \"pairs\"";
    QTest::newRow("bad position") << "bad_position.json" << "pair 0 sourcePosition";
    QTest::newRow("bad index") << "bad_index.json" << "pair 0 source";
}

void TestCandidates::loadRejectsBadFiles() {
    QFETCH(QString, file);
    QFETCH(QString, expected);
    const std::string path = markerPath(qPrintable("bad/" + file));
    try {
        loadMarkers(path);
        QFAIL("no InputError");
    } catch (const InputError& e) {
        QCOMPARE(QString::fromStdString(e.path()), QString::fromStdString(path));
        QVERIFY2(QString(e.what()).contains(expected), e.what());
        QVERIFY(QString(e.what()).contains(file));
    }
}

QTEST_GUILESS_MAIN(TestCandidates)
#include "test_candidates.moc"
