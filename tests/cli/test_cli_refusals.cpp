// Issue 16 through rigtransfer-cli: a full disk, markers nearly on a line, a marker file made before the
// target or source turned, and the result check (--strict) give a non-zero exit naming the file, never
// "wrote" with a bad result.
#include <Eigen/Geometry>
#include <QTemporaryDir>
#include <QtTest>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/evaluation/target_maker.h"
#include "core/mesh/character_transform.h"
#include "tests/support/cli_runner.h"
#include "tests/support/shapes.h"

namespace {

using namespace rt;
using Run = rt::test::CliRun;

const QString kSamples = RT_SAMPLES_DIR;
const QString kMarkers = RT_TEST_DATA_DIR "/markers";

Run cli(const QStringList& args) { return rt::test::runCli(args); }

/// rigtransfer-cli under bash with `ulimit -f` (1024-byte blocks) and SIGXFSZ ignored: a write past the limit
/// fails with EFBIG, as on a full disk.
Run cliWithFileLimit(int kilobytes, const QStringList& args) {
    QString command = QString("trap '' XFSZ; ulimit -f %1; exec \"$0\" \"$@\"").arg(kilobytes);
    QProcess p;
    p.start("bash", QStringList{"-c", command, RT_CLI_PATH} + args);
    p.waitForFinished(300000);
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

QByteArray readAll(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

Eigen::Matrix4d turnY(double degrees) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return T;
}

int linesContaining(const QString& text, const QString& what) {
    int n = 0;
    for (const QString& line : text.split('\n')) n += line.contains(what);
    return n;
}

}  // namespace

class TestCliRefusals : public QObject {
    Q_OBJECT
private slots:
    void fullDiskWhileWritingObj();
    void nearlyCollinearMarkers();
    void markerFileMadeBeforeTheTurn();
    void resultCheckWarnsOrRefuses();
    void poorSuggestionFailsTheCheck();
};

void TestCliRefusals::fullDiskWhileWritingObj() {
    QTemporaryDir dir;
    const QString out = dir.filePath("out.obj"), mtl = dir.filePath("out.mtl");
    const QStringList transfer = {"transfer", "--baseline", "nearest", "--source", kSamples + "/m_naked.gltf", "--target",
                                  kSamples + "/f_dress.obj", "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", out};
    Run r = cli({"convert", kSamples + "/m_robe.obj", out});  // the previous out.obj
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QByteArray before = readAll(out), mtlBefore = readAll(mtl);
    QVERIFY(before.size() > 40 * 1024);
    r = cliWithFileLimit(20, transfer);  // the disk fills after 20 KB
    QVERIFY2(r.code == 2, qPrintable(QString::number(r.code) + r.out + r.err));
    QVERIFY2(r.err.contains(out + ": write failed"), qPrintable(r.err));
    QVERIFY(!r.out.contains("1 of 1 jobs succeeded"));
    QCOMPARE(readAll(out), before);
    QCOMPARE(readAll(mtl), mtlBefore);
    QCOMPARE(QDir(dir.path()).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot).size(), 2);
    r = cli(transfer);  // room again
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(readAll(out) != before);
}

void TestCliRefusals::nearlyCollinearMarkers() {
    // A two-bone cylinder onto itself with three pairs on one side line, the middle one 1e-4 of the length off.
    QTemporaryDir dir;
    Character source = test::twoBoneCylinder();
    const int a = 0, b = 6 * 16, c = 12 * 16;  // rings 0, 6, 12 at segment 0: (0.25, y, 0)
    for (Mesh& m : source.meshes) m.V(b, 0) += 2e-4;
    const QString s = dir.filePath("cylinder.glb"), t = dir.filePath("static.glb"), m = dir.filePath("line.json");
    saveCharacter(source, s.toStdString());
    saveCharacter(test::staticCopy(source), t.toStdString());
    MarkerSet markers;
    for (int v : {a, b, c}) {
        const Eigen::Vector3d p = source.meshes[0].V.row(v).transpose();
        markers.pairs.push_back({v, v, p, p, v == c ? "top" : ""});
    }
    saveMarkers(markers, m.toStdString());
    for (const char* baseline : {"nearest", "closest"}) {
        const Run r = cli({"transfer", "--baseline", baseline, "--source", s, "--target", t, "--markers", m, "-o",
                           dir.filePath("out.glb")});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(m + ": all 3 marker pairs lie near one line on the source (from pair 0 to pair 2 'top'"),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains("add a pair away from that line"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir.filePath("out.glb")));
    }
    markers.pairs.push_back({16 * 6 + 4, 16 * 6 + 4, source.meshes[0].V.row(16 * 6 + 4).transpose(),
                             source.meshes[0].V.row(16 * 6 + 4).transpose(), "side"});  // a pair away from the line
    saveMarkers(markers, m.toStdString());
    const Run r = cli({"transfer", "--baseline", "nearest", "--source", s, "--target", t, "--markers", m, "-o",
                       dir.filePath("out.glb")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
}

void TestCliRefusals::markerFileMadeBeforeTheTurn() {
    QTemporaryDir dir;
    const QString markers = kMarkers + "/m_naked_to_f_dress.json";
    const QString turnedTarget = dir.filePath("f_dress_turned.glb"), turnedSource = dir.filePath("m_naked_turned.glb");
    saveCharacter(transformCharacter(loadCharacter((kSamples + "/f_dress.obj").toStdString()), turnY(90)),
                  turnedTarget.toStdString());
    saveCharacter(transformCharacter(loadCharacter((kSamples + "/m_naked.gltf").toStdString()), turnY(90)),
                  turnedSource.toStdString());
    const struct { QString source, target, side; } cases[] = {
        {kSamples + "/m_naked.gltf", turnedTarget, "target"}, {turnedSource, kSamples + "/f_dress.obj", "source"}};
    for (const auto& c : cases) {
        const QString out = dir.filePath("out_" + c.side + ".glb");
        const QStringList args = {"transfer", "--baseline", "nearest", "--source", c.source, "--target", c.target,
                                  "--markers", markers, "-o", out};
        Run r = cli(args);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(markers + ": pair "), qPrintable(r.err));
        QVERIFY2(r.err.contains("its " + c.side + " position"), qPrintable(r.err));
        QVERIFY2(r.err.contains("--snap-markers"), qPrintable(r.err));
        QVERIFY(!QFile::exists(out));
        r = cli(args + QStringList{"--snap-markers"});  // today's nearest vertices, one summary line
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(linesContaining(r.err, "snapped"), 1);
        QCOMPARE(linesContaining(r.err, "using nearest vertex"), 0);
        QVERIFY(QFile::exists(out));
    }
}

void TestCliRefusals::resultCheckWarnsOrRefuses() {
    QTemporaryDir dir;
    const QStringList good = {"transfer", "--baseline", "--source", kSamples + "/m_naked.gltf", "--target",
                              kSamples + "/f_dress.obj", "--markers", kMarkers + "/m_naked_to_f_dress.json",
                              "-o", dir.filePath("good.glb"), "--strict"};
    Run r = cli(good);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(!r.err.contains("result check"), qPrintable(r.err));
    // A joint placed by hand far from the vertices it drives (a deliberately broken rig).
    const QString jobs = dir.filePath("jobs.json"), out = dir.filePath("broken.glb");
    QFile f(jobs);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(QString(R"([{"target": "%1", "markers": "%2", "output": "%3",
                         "jointPlacements": [{"joint": "hand_L", "position": [0, 0, 6]}]}])")
                .arg(kSamples + "/f_dress.obj", kMarkers + "/m_naked_to_f_dress.json", out)
                .toUtf8());
    f.close();
    const QStringList broken = {"transfer", "--baseline", "--source", kSamples + "/m_naked.gltf", "--jobs", jobs};
    r = cli(broken);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("warning: result check: 1 joint lies far outside the vertices they drive (worst: 'hand_L'"),
             qPrintable(r.err));
    QVERIFY2(r.out.contains("wrote " + out + " (check failed: "), qPrintable(r.out));
    QVERIFY2(r.out.contains("1 of 1 jobs succeeded, 1 of them failing the result check"), qPrintable(r.out));
    QVERIFY(QFile::remove(out));
    r = cli(broken + QStringList{"--strict"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(kSamples + "/f_dress.obj: the result fails its check (strict): 1 joint lies far outside"),
             qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
}

void TestCliRefusals::poorSuggestionFailsTheCheck() {
    // No --markers onto a shape no pose of the source reaches (m_naked onto the horse; until session 19 the set's
    // m_naked_combo_b, which the alignment as placed now fits): said as a failed result check, and refused with
    // --strict, naming the target.
    QTemporaryDir dir;
    const Character source = loadCharacter((kSamples + "/m_naked.gltf").toStdString());
    const QString target = kSamples + "/horse_celtic.obj", out = dir.filePath("horse.glb");
    const QStringList transfer = {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", target, "-o", out};
    Run r = cli(transfer);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("a poor fit"), qPrintable(r.err));
    QVERIFY2(r.out.contains("1 of 1 jobs succeeded, 1 of them failing the result check"), qPrintable(r.out));
    QVERIFY(QFile::remove(out));
    r = cli(transfer + QStringList{"--strict"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(target + ": the result fails its check (strict): the suggested marker pairs come from a poor fit"),
             qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
    // Without a poor fit (m_naked T-posed): no failure.
    const QString posed = dir.filePath("posed.obj");
    saveCharacter(test::staticCopy(reposeCharacter(source, tPoseTurns(source))), posed.toStdString());
    r = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", posed, "-o", out, "--strict"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(!r.err.contains("poor fit"), qPrintable(r.err));
}

QTEST_GUILESS_MAIN(TestCliRefusals)
#include "test_cli_refusals.moc"
