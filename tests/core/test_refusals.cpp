// Issue 16, "exit 0 with a bad result": inputs that cannot give a sound rig are refused (InputError naming the
// file and the reason) or fixed with a note, and a failed write never replaces the previous file.
#include <QtTest>

#include <Eigen/Geometry>
#include <csignal>
#include <filesystem>
#include <tuple>
#include <sys/resource.h>

#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/markers/marker_spread.h"
#include "core/pipeline/result_check.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/evaluation/target_maker.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

/// RLIMIT_FSIZE for the scope: a write past `bytes` fails with EFBIG (SIGXFSZ ignored), as on a full disk.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &m_old);
        m_oldHandler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit l = m_old;
        l.rlim_cur = bytes;
        setrlimit(RLIMIT_FSIZE, &l);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &m_old);
        std::signal(SIGXFSZ, m_oldHandler);
    }

private:
    rlimit m_old{};
    void (*m_oldHandler)(int) = nullptr;
};

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

/// FNV-1a over a weld's maps and faces: equal only for the same welded vertices in the same order.
quint64 weldFingerprint(const WeldedSurface& w) {
    quint64 h = 1469598103934665603ull;
    auto mix = [&](qint64 v) {
        for (int b = 0; b < 8; ++b) h = (h ^ ((v >> (8 * b)) & 0xff)) * 1099511628211ull;
    };
    for (int v : w.weldedOf) mix(v);
    for (int v : w.originalOf) mix(v);
    for (Eigen::Index i = 0; i < w.mesh.F.size(); ++i) mix(w.mesh.F.data()[i]);
    return h;
}

Eigen::Matrix3Xd columns(const std::vector<Eigen::Vector3d>& points) {
    Eigen::Matrix3Xd X(3, points.size());
    for (size_t i = 0; i < points.size(); ++i) X.col(i) = points[i];
    return X;
}

Eigen::Matrix4d turnY(double degrees) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
}

QByteArray readAll(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

}  // namespace

class TestRefusals : public QObject {
    Q_OBJECT
private slots:
    void fullDiskKeepsThePreviousObj_data();
    void fullDiskKeepsThePreviousObj();
    void nearlyCollinearMarkersAreRefused();
    void weldOfEverySampleIsUnchanged_data();
    void weldOfEverySampleIsUnchanged();
    void strayUnusedVertexIsDropped();
    void markersOffTheirMeshAreRefused();
    void resultCheckPassesTheSampleRigs();
    void resultCheckCatchesBrokenRigs();
};

void TestRefusals::fullDiskKeepsThePreviousObj_data() {
    QTest::addColumn<QString>("ext");
    for (const char* e : {".obj", ".glb", ".gltf", ".dae"}) QTest::newRow(e) << QString(e);
}

void TestRefusals::fullDiskKeepsThePreviousObj() {
    QFETCH(QString, ext);
    QTemporaryDir tmp;
    const Character big = loadCharacter(RT_SAMPLES_DIR "/m_robe.gltf");
    Character earlier = big;  // a different, earlier result
    for (Mesh& m : earlier.meshes) m.V *= 2;
    const QString out = tmp.filePath("out" + ext), mtl = tmp.filePath("out.mtl");
    saveCharacter(earlier, out.toStdString());
    const QByteArray before = readAll(out), mtlBefore = readAll(mtl);
    QVERIFY(before.size() > 0);
    QString message;
    {
        const FileSizeLimit limit(std::max<qint64>(4096, before.size() / 4));  // the disk fills during the write
        try {
            saveCharacter(big, out.toStdString());
        } catch (const InputError& e) {
            message = e.what();
        }
    }
    QVERIFY2(!message.isEmpty(), "a write cut short was reported as success");
    if (ext == ".obj")  // (the other writers' messages name the staging file: issue 16, "messages that name the file")
        QVERIFY2(message.startsWith(out + ":"), qPrintable("names the -o path, not the staging file: " + message));
    QCOMPARE(readAll(out), before);
    if (ext == ".obj") QCOMPARE(readAll(mtl), mtlBefore);
    QCOMPARE(QDir(tmp.path()).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot).size(),
             ext == ".obj" ? 2 : 1);  // no staging folder left
    saveCharacter(big, out.toStdString());  // with room again the same call succeeds
    QVERIFY(readAll(out) != before);
}

void TestRefusals::nearlyCollinearMarkersAreRefused() {
    // Every committed marker file spreads well (both sides): the least is 0.387 (m_naked's own markers),
    // 7.7x kMinMarkerSpread.
    double least = 1;
    for (const auto& entry : std::filesystem::directory_iterator(kMarkers)) {
        if (entry.path().extension() != ".json") continue;
        const MarkerSet m = loadMarkers(entry.path().string());
        QVERIFY2(m.size() >= 3, entry.path().c_str());
        checkMarkerSpread(m, entry.path().string());  // throws if refused
        for (const bool source : {true, false}) {
            std::vector<Eigen::Vector3d> p;
            for (const MarkerPair& pair : m.pairs) p.push_back(source ? pair.sourcePosition : pair.targetPosition);
            least = std::min(least, measureMarkerSpread(columns(p)).acrossLine);
        }
    }
    QVERIFY2(least > 0.38, qPrintable(QString::number(least)));

    // Three pairs 1e-4 off a line (issue 16: the rig 47 % off, no warning), a thin spread just below the
    // threshold and one just above.
    const Eigen::Vector3d a(0, 0, 0), b(0, 1, 0), c(0, 2, 0);
    const TriMesh none;
    for (const auto& [offset, refused] : std::vector<std::pair<double, bool>>{{1e-4, true}, {0.04, true}, {0.07, false}}) {
        MarkerSet m;
        const std::vector<Eigen::Vector3d> p = {a, b + Eigen::Vector3d(offset * 2, 0, 0), c};
        for (int i = 0; i < 3; ++i) m.pairs.push_back({-1, -1, p[i], 3 * p[i] + Eigen::Vector3d(1, 2, 3), i == 2 ? "toe" : ""});
        QString message;
        try {
            checkMarkerSpread(m, "m.json");
        } catch (const InputError& e) {
            message = e.what();
        }
        QCOMPARE(!message.isEmpty(), refused);
        if (refused) {
            QVERIFY2(message.startsWith("m.json: all 3 marker pairs lie near one line on the source (from pair 0 to "
                                        "pair 2 'toe';"), qPrintable(message));
            QVERIFY2(message.endsWith("add a pair away from that line"), qPrintable(message));
        }
        // The alignment itself (baseline, app) refuses the same sets, where only 1e-6 was refused before.
        bool alignmentRefused = false;
        try {
            markerSimilarity(none, none, m);
        } catch (const InputError& e) {
            alignmentRefused = QString(e.what()).contains("near one line");
        }
        QCOMPARE(alignmentRefused, refused);
    }
    MarkerSet same;
    for (int i = 0; i < 4; ++i) same.pairs.push_back({-1, -1, Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(i, 0, i * i), ""});
    QVERIFY_THROWS_EXCEPTION(InputError, checkMarkerSpread(same, "m.json"));

    // On a thin surface (a bar 40 long, radius 0.5: σ2/σ1 about 0.02) pairs cannot spread further across than
    // it does: pairs on its rim at both ends and the middle (σ2/σ1 0.03) pass against the bar's own spread,
    // and are refused without the surfaces. A sample's surface keeps the full threshold.
    const TriMesh bar = test::cylinder(0.5, 40.0, 16, 40);
    const double need = requiredMarkerSpread(bar);
    qInfo("the bar needs %.4f", need);
    QVERIFY(need < 0.5 * kMinMarkerSpread && need > 0.001);
    MarkerSet rim;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, 20, 0.5), Eigen::Vector3d(-0.5, 40, 0),
                                     Eigen::Vector3d(0, 40, -0.5)})
        rim.pairs.push_back({-1, -1, p, p, ""});
    const double across = measureMarkerSpread(columns({rim.pairs[0].sourcePosition, rim.pairs[1].sourcePosition,
                                                       rim.pairs[2].sourcePosition, rim.pairs[3].sourcePosition}))
                              .acrossLine;
    QVERIFY2(across > need && across < kMinMarkerSpread, qPrintable(QString::number(across)));
    QVERIFY_THROWS_EXCEPTION(InputError, checkMarkerSpread(rim, "m.json"));
    checkMarkerSpread(rim, "m.json", &bar, &bar);  // throws if refused
    QVERIFY_THROWS_EXCEPTION(InputError, markerSimilarity(none, none, rim));
    QVERIFY(markerSimilarity(bar, bar, rim).allFinite());
    // A surface that is nearly a line still asks for kLeastMarkerSpread: pairs exactly on its axis are refused.
    const TriMesh wire = test::cylinder(1e-4, 40.0, 8, 40);
    QCOMPARE(requiredMarkerSpread(wire), kLeastMarkerSpread);
    MarkerSet onAxis;
    for (double y : {0.0, 13.0, 40.0}) onAxis.pairs.push_back({-1, -1, Eigen::Vector3d(0, y, 0), Eigen::Vector3d(0, y, 0), ""});
    QVERIFY_THROWS_EXCEPTION(InputError, checkMarkerSpread(onAxis, "m.json", &wire, &wire));
    for (const char* sample : {"m_naked.gltf", "horse_celtic.gltf"})
        QCOMPARE(requiredMarkerSpread(weldSurface(loadCharacter(kSamples + "/" + sample)).mesh), kMinMarkerSpread);
}

void TestRefusals::weldOfEverySampleIsUnchanged_data() {
    // Welded vertex and face counts and fingerprints of the weld by 1e-7 x bounding-box diagonal (before
    // issue 16): marker files index these surfaces.
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("vertices");
    QTest::addColumn<int>("faces");
    QTest::addColumn<quint64>("fingerprint");
    const struct { const char* name; int v, f; quint64 h; } rows[] = {
        {"f_armor_dress", 475, 918, 0x2de03f17bfe9bc6aull}, {"f_dress", 470, 924, 0xb4242b8f40e36aceull},
        {"horse_celtic", 843, 1682, 0x886e92a0a4762e18ull}, {"horse_tessalian", 843, 1682, 0xdf9a834c841e4cb4ull},
        {"m_hero_tunic", 449, 868, 0x1255d0c858c960f1ull},  {"m_naked", 430, 830, 0x5a4c30b066bab984ull},
        {"m_pants", 435, 860, 0xc4213ce4e9d6dc92ull},       {"m_robe", 413, 816, 0xe482613b46285fa0ull}};
    for (const auto& r : rows)
        for (const char* ext : {".gltf", ".obj"})
            QTest::newRow((std::string(r.name) + ext).c_str()) << QString(r.name) + ext << r.v << r.f << r.h;
}

void TestRefusals::weldOfEverySampleIsUnchanged() {
    QFETCH(QString, file);
    QFETCH(int, vertices);
    QFETCH(int, faces);
    QFETCH(quint64, fingerprint);
    const WeldedSurface w = weldSurface(loadCharacter(kSamples + "/" + file.toStdString()));
    QCOMPARE(w.mesh.vertexCount(), vertices);
    QCOMPARE(w.mesh.faceCount(), faces);
    QCOMPARE(weldFingerprint(w), fingerprint);
    // Every file of resources/samples is in the table.
    int listed = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kSamples))
        listed += entry.path().extension() == ".gltf" || entry.path().extension() == ".obj";
    QCOMPARE(listed, 16);
}

void TestRefusals::strayUnusedVertexIsDropped() {
    // f_dress.obj with one vertex no face uses, far away (issue 16: 471 welded vertices became 183).
    QTemporaryDir tmp;
    const QString stray = tmp.filePath("stray.obj");
    QByteArray text = readAll(QString::fromStdString(kSamples + "/f_dress.obj"));
    QVERIFY(text.size() > 0);
    const int afterLastVertex = text.indexOf('\n', text.lastIndexOf("\nv ") + 1);
    QVERIFY(afterLastVertex > 0);
    text.insert(afterLastVertex, "\nv 1e5 1e5 1e5");  // after the last vertex: no face uses it
    QFile out(stray);
    QVERIFY(out.open(QIODevice::WriteOnly));
    out.write(text);
    out.close();
    const Character clean = loadCharacter(kSamples + "/f_dress.obj"), dirty = loadCharacter(stray.toStdString());
    QCOMPARE(dirty.vertexCount(), clean.vertexCount() + 1);
    const WeldedSurface wc = weldSurface(clean), wd = weldSurface(dirty);
    QCOMPARE(wd.mesh.vertexCount(), wc.mesh.vertexCount());
    QCOMPARE(wd.mesh.F.rows(), wc.mesh.F.rows());
    QVERIFY(wd.mesh.F == wc.mesh.F);
    QVERIFY(wd.mesh.V == wc.mesh.V);
    QCOMPARE(std::count(wd.weldedOf.begin(), wd.weldedOf.end(), -1), 1L);

    // The transfer onto it is the transfer onto the clean target, and the stray vertex gets weights too.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(source).mesh, wc.mesh);
    TransferParams params;
    params.nearestCopyBaseline = true;
    const TransferResult rc = transferRig(source, clean, markers, params), rd = transferRig(source, dirty, markers, params);
    for (int j = 0; j < rc.character.skeleton.jointCount(); ++j)
        QVERIFY((rc.character.skeleton.joints[j].globalBind - rd.character.skeleton.joints[j].globalBind).norm() < 1e-12);
    const ResultCheck check = checkResult(rd.character, dirty);
    QVERIFY2(check.ok(), check.ok() ? "" : check.failures.front().c_str());
}

void TestRefusals::markersOffTheirMeshAreRefused() {
    // A target turned 90 degrees, and a source under a turned root node, with the marker file made before.
    const std::string file = kMarkers + "/m_naked_to_f_dress.json";
    const Character source = loadCharacter(kSamples + "/m_naked.gltf"), target = loadCharacter(kSamples + "/f_dress.obj");
    const TriMesh s = weldSurface(source).mesh, t = weldSurface(target).mesh;
    const TriMesh turnedT = weldSurface(transformCharacter(target, turnY(90))).mesh;
    const TriMesh turnedS = weldSurface(transformCharacter(source, turnY(90))).mesh;
    std::vector<std::string> warnings;
    QCOMPARE(loadMarkers(file, s, t, &warnings).size(), 23);  // as made: accepted, no warning
    QVERIFY(warnings.empty());
    for (const auto& [src, dst, side] : {std::tuple{&turnedS, &t, "source"}, std::tuple{&s, &turnedT, "target"}}) {
        QString message;
        try {
            loadMarkers(file, *src, *dst, &warnings);
        } catch (const InputError& e) {
            message = e.what();
        }
        const QRegularExpression expected("^" + QRegularExpression::escape(QString::fromStdString(file)) +
                                          ": pair [0-9]+ '[a-z_LR]+': its " + side + " position");
        QVERIFY2(expected.match(message).hasMatch(), qPrintable(message));
        QVERIFY2(message.contains("--snap-markers"), qPrintable(message));
        // How far they lie (kFarMarkerFraction's margin): most pairs far beyond 1 % of the diagonal.
        MarkerSet m = loadMarkers(file);
        int far = 0;
        const TriMesh& moved = side == std::string("source") ? *src : *dst;
        const double diag = boundingBoxDiagonal(moved.V);
        for (const MarkerPair& p : m.pairs) {
            const Eigen::Vector3d q = side == std::string("source") ? p.sourcePosition : p.targetPosition;
            double nearest = 1e300;
            for (int v = 0; v < moved.vertexCount(); ++v) nearest = std::min(nearest, (moved.V.row(v).transpose() - q).norm());
            far += nearest > kFarMarkerFraction * diag;
        }
        QVERIFY2(far >= 18, qPrintable(QString::number(far)));
        // Asked to snap: today's nearest vertices, one summary line.
        warnings.clear();
        QCOMPARE(loadMarkers(file, *src, *dst, &warnings, nullptr, true).size(), 23);
        QCOMPARE(int(warnings.size()), 1);
        QVERIFY2(QString::fromStdString(warnings[0]).contains(QString("snapped %1 marker positions").arg(far).left(8)),
                 warnings[0].c_str());
    }
}

void TestRefusals::resultCheckPassesTheSampleRigs() {
    // The artists' rigs are sound: each checked against its own mesh.
    for (const char* name : {"m_naked", "f_dress", "m_robe", "f_armor_dress", "m_hero_tunic", "m_pants", "horse_celtic",
                             "horse_tessalian"}) {
        const Character rig = loadCharacter(kSamples + "/" + name + ".gltf");
        const ResultCheck c = checkResult(rig, rig);
        QVERIFY2(c.ok(), qPrintable(QString(name) + ": " + (c.ok() ? QString() : QString::fromStdString(c.failures.front()))));
    }
}

void TestRefusals::resultCheckCatchesBrokenRigs() {
    const Character good = loadCharacter(kSamples + "/m_naked.gltf");
    const Character target = test::staticCopy(good);
    QVERIFY(checkResult(good, target).ok());
    const int hand = good.skeleton.find("hand_L");
    QVERIFY(hand >= 0);

    // A joint far from what it drives, bind pose kept: the left hand's weights moved to its parent, and the
    // right foot's vertices given to the left hand.
    const int parent = good.skeleton.joints[hand].parent, foot = good.skeleton.find("foot_R");
    QVERIFY(parent >= 0 && foot >= 0);
    Character moved = good;
    for (Mesh& m : moved.meshes)
        for (auto& list : m.skin.weights) {
            bool onFoot = false;
            for (Influence& w : list) {
                if (w.joint == hand) w.joint = parent;
                onFoot = onFoot || (w.joint == foot && w.weight >= 0.5);
            }
            if (onFoot) list = {Influence{hand, 1.0}};
        }
    Character unbound = good;  // the inverse bind matrix no longer matches: the bind pose moves the mesh
    unbound.skeleton.joints[hand].inverseBind.topRightCorner<3, 1>() += Eigen::Vector3d(0.3, 0, 0);
    Character halfWeights = good;  // weights no longer sum to 1
    for (auto& list : halfWeights.meshes[0].skin.weights)
        for (Influence& w : list) w.weight *= 0.5;
    const struct { const Character* rig; const char* expected; } cases[] = {
        {&moved, "far outside the vertices they drive"},
        {&unbound, "the bind pose does not reproduce the target"},
        {&halfWeights, "do not sum to 1"}};
    for (const auto& c : cases) {
        const ResultCheck r = checkResult(*c.rig, target);
        QVERIFY2(!r.ok(), c.expected);
        const bool named = std::any_of(r.failures.begin(), r.failures.end(),
                                       [&](const std::string& f) { return QString::fromStdString(f).contains(c.expected); });
        QVERIFY2(named, r.failures.front().c_str());
    }
    Character fewer = good;
    fewer.meshes[0].V.conservativeResize(fewer.meshes[0].V.rows() - 1, 3);
    QVERIFY(!checkResult(fewer, target).ok());
}

QTEST_GUILESS_MAIN(TestRefusals)
#include "test_refusals.moc"
