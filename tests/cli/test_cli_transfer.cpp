// rigtransfer-cli transfer / evaluate as a user runs them: exit codes, batch behaviour, tables.
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/evaluation/target_maker.h"
#include "tests/support/cli_runner.h"
#include "tests/support/shapes.h"

namespace {

using namespace rt;
using Run = rt::test::CliRun;

Run cli(const QStringList& args) { return rt::test::runCli(args); }

const QString kSamples = RT_SAMPLES_DIR;
const QString kMarkers = RT_TEST_DATA_DIR "/markers";

/// `evaluate --json` of one result: its row, or an empty object if evaluate failed.
QJsonObject evaluated(const QString& result, const QString& reference, const QString& clip = {}) {
    QStringList args = {"evaluate", "--result", result, "--reference", reference, "--json"};
    if (!clip.isEmpty()) args << "--clip" << clip;
    const Run e = cli(args);
    const QJsonArray a = QJsonDocument::fromJson(e.out.toUtf8()).array();
    return e.code == 0 && a.size() == 1 ? a[0].toObject() : QJsonObject();
}

/// A number of that row, or -1 if missing (so a failed evaluate cannot pass a bound).
double numberOr(const QJsonValue& v) { return v.isDouble() ? v.toDouble() : -1.0; }

/// A job list for `transfer --jobs`.
bool writeJobs(const QString& path, const QString& json) {
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(json.toUtf8()) == json.toUtf8().size();
}

}  // namespace

class TestCliTransfer : public QObject {
    Q_OBJECT
private slots:
    void transferWritesGlbAndEvaluates();
    void poseFitIsReportedAndCanBeTurnedOff();
    void positionOnlyMarkersAreQuiet();
    void batchWithBadJobFailsButWritesOthers();
    void jobListFile();
    void usageAndInputErrors();
    void suggestedMarkersWithoutMarkerFile();
};

void TestCliTransfer::transferWritesGlbAndEvaluates() {
    QTemporaryDir dir;
    const QString out = dir.filePath("f_dress.glb"), base = dir.filePath("f_dress_base.dae");
    Run r = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
                 kMarkers + "/m_naked_to_f_dress.json", "-o", out, "--max-influences", "4"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    for (const char* stage : {"correspondence", "skeleton", "skin", "export"}) QVERIFY2(r.out.contains(stage), stage);
    QVERIFY(r.out.contains("1 of 1 jobs succeeded"));
    QVERIFY(QFileInfo(out).size() > 10000);
    r = cli({"transfer", "--baseline", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
             "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", base});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("baseline"));
    // The nearest-copy baseline: onto the source's own OBJ it gives the source's rig back (to the float
    // precision of the written file: 1e-6 of the diagonal).
    const QString nearest = dir.filePath("m_naked_nearest.glb");
    r = cli({"transfer", "--baseline", "nearest", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/m_naked.obj",
             "--markers", kMarkers + "/m_naked_to_m_naked.json", "-o", nearest});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("(nearest-copy baseline)"));
    const QJsonObject self = evaluated(nearest, kSamples + "/m_naked.gltf");
    QVERIFY(numberOr(self["jointMaxPct"]) >= 0 && numberOr(self["jointMaxPct"]) < 1e-4);
    QVERIFY(numberOr(self["weightL1"]) >= 0 && numberOr(self["weightL1"]) < 1e-6);
    QVERIFY(numberOr(self["deformMaxPct"]) >= 0 && numberOr(self["deformMaxPct"]) < 1e-4);
    r = cli({"transfer", "--baseline=nearest", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
             "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", nearest});
    QVERIFY2(r.code == 0 && r.out.contains("(nearest-copy baseline)"), qPrintable(r.err));
    r = cli({"transfer", "--baseline", "farthest", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
             "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", nearest});
    QCOMPARE(r.code, 64);
    QVERIFY(r.err.contains("farthest"));
    r = cli({"inspect", out});
    QVERIFY(r.out.contains("joints:    46"));
    QVERIFY(r.out.contains("influences max 4"));
    r = cli({"evaluate", "--result", out, "--baseline", base, "--reference", kSamples + "/f_dress.gltf"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("joint mean") && r.out.contains("deform max") && r.out.contains("(baseline)"));
    r = cli({"evaluate", "--result", out, "--reference", kSamples + "/f_dress.gltf", "--clip", "walk", "--json"});
    QCOMPARE(r.code, 0);
    const QJsonArray rows = QJsonDocument::fromJson(r.out.toUtf8()).array();
    QCOMPARE(rows.size(), 1);
    const QJsonObject e = rows[0].toObject();
    QCOMPARE(e["clips"].toInt(), 1);
    QVERIFY(e["deformMeanPct"].toDouble() > 0 && e["deformMeanPct"].toDouble() < 2.0);
    QVERIFY(e["weightL1"].toDouble() < 0.5);
    // Every joint's error is in the JSON; its max is the table's joint max.
    const QJsonObject joints = e["jointErrorPct"].toObject();
    QCOMPARE(joints.size(), 46);
    double worst = 0;
    for (const auto& v : joints) worst = std::max(worst, v.toDouble());
    QVERIFY(worst > 0);  // (a missing or non-numeric entry reads as 0)
    QVERIFY(std::abs(worst - e["jointMaxPct"].toDouble()) < 1e-9);
    r = cli({"evaluate", "--result", out, "--reference", kSamples + "/f_dress.gltf", "--joints", "3"});
    QCOMPARE(r.code, 0);
    // Three lines per result: the 3 worst joints (each with its %), the joint mean over the joints with
    // weights, the 3 regions with the most weight error.
    const QStringList lines = r.out.split('\n', Qt::SkipEmptyParts);
    QVERIFY2(lines.size() >= 3, qPrintable(r.out));
    const QString worstJoints = lines[lines.size() - 3], weighted = lines[lines.size() - 2], worstRegions = lines.last();
    QVERIFY2(worstJoints.startsWith("worst joints of ") && worstJoints.count('%') == 3, qPrintable(r.out));
    QVERIFY2(weighted.startsWith("joint mean over the joints with weights") && weighted.endsWith('%'), qPrintable(r.out));
    QVERIFY2(worstRegions.startsWith("weight L1 by region") && worstRegions.count('(') == 4, qPrintable(r.out));
    QCOMPARE(cli({"evaluate", "--result", out, "--reference", kSamples + "/f_dress.gltf", "--joints", "many"}).code, 64);
    // --vertices 2: the two worst vertices, each with its reference weights and one line per result (here
    // the result and the baseline); the first line's error is the table's deform max, the next is no larger.
    r = cli({"evaluate", "--result", out, "--baseline", base, "--reference", kSamples + "/f_dress.gltf", "--clip", "walk",
             "--vertices", "2"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    {
        const QStringList all = r.out.split('\n', Qt::SkipEmptyParts);
        const int at = all.indexOf(QRegularExpression("^worst vertices of .*"));
        QVERIFY2(at >= 0 && all.size() == at + 7, qPrintable(r.out));
        const QRegularExpression pct("^\\s+([0-9.]+)% walk: ");
        const auto errorOf = [&](int line) {
            const auto m = pct.match(all[line]);
            return m.hasMatch() ? m.captured(1).toDouble() : -1.0;
        };
        QVERIFY2(all[at + 3].endsWith("(baseline))") && all[at + 1].contains(QRegularExpression("\\) \\w+ [0-9.]+")),
                 qPrintable(r.out));
        const QJsonObject walk = evaluated(out, kSamples + "/f_dress.gltf", "walk");
        QVERIFY2(std::abs(errorOf(at + 2) - numberOr(walk["deformMaxPct"])) < 1e-3, qPrintable(r.out));
        QVERIFY(errorOf(at + 5) >= 0 && errorOf(at + 5) <= errorOf(at + 2));
    }
    QCOMPARE(cli({"evaluate", "--result", out, "--reference", kSamples + "/f_dress.gltf", "--vertices", "0"}).code, 64);
    // --skin-stiffness 0: one fit for skeleton and skin, as before the skin had its own (docs/quality.md).
    const QString oneFit = dir.filePath("f_dress_one_fit.glb");
    r = cli({"transfer", "--quiet", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
             kMarkers + "/m_naked_to_f_dress.json", "-o", oneFit, "--skin-stiffness", "0"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto l1 = [&](const QString& file) { return numberOr(evaluated(file, kSamples + "/f_dress.gltf")["weightL1"]); };
    const double twoFits = l1(out), single = l1(oneFit);
    QVERIFY2(twoFits > 0 && single > 0, "evaluate printed both weight errors");
    QVERIFY2(twoFits <= 0.2 && single > twoFits + 0.01, qPrintable(QString("%1 %2").arg(twoFits).arg(single)));
    // --marker-pull 0: the robe's knees stay where the surface puts them (further from the artist's).
    const auto knee = [&](const QString& pull) {  // leg_L's error in %, or -1
        const QString file = dir.filePath("robe_pull_" + pull + ".glb");
        const Run t = cli({"transfer", "--quiet", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/m_robe.obj",
                           "--markers", kMarkers + "/m_naked_to_m_robe.json", "-o", file, "--marker-pull", pull});
        if (t.code != 0) return -1.0;
        return numberOr(evaluated(file, kSamples + "/m_robe.gltf")["jointErrorPct"].toObject()["leg_L"]);
    };
    const double pulled = knee("1"), kept = knee("0");
    QVERIFY2(pulled > 0 && kept > pulled + 0.02, qPrintable(QString("%1 %2").arg(pulled).arg(kept)));
    r = cli({"evaluate", "--result", out, "--reference", kSamples + "/f_dress.gltf", "--clip", "moonwalk"});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.contains("moonwalk"));
}

void TestCliTransfer::poseFitIsReportedAndCanBeTurnedOff() {
    // m_naked with its arms raised 45° by its own rig (the known answer): the progress lists the turns, and
    // without the pose fit the rig is further from the reference.
    QTemporaryDir dir;
    const Character source = loadCharacter((kSamples + "/m_naked.gltf").toStdString());
    const Character reference = reposeCharacter(source, {{"arm_L", Eigen::Vector3d::UnitZ(), 45}, {"arm_R", Eigen::Vector3d::UnitZ(), -45}});
    const std::string ref = dir.filePath("raised.gltf").toStdString(), obj = dir.filePath("raised.obj").toStdString();
    saveCharacter(reference, ref);
    saveCharacter(test::staticCopy(reference), obj);
    const TriMesh src = weldSurface(source).mesh;
    const MarkerSet self = loadMarkers((kMarkers + "/m_naked_to_m_naked.json").toStdString(), src, src);
    const QString markers = dir.filePath("markers.json");
    saveMarkers(moveMarkerTargets(self, weldSurface(loadCharacter(obj)).mesh), markers.toStdString());
    const QStringList job = {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", QString::fromStdString(obj),
                             "--markers", markers};
    const Run posed = cli(job + QStringList{"-o", dir.filePath("posed.glb")});
    QCOMPARE(posed.code, 0);
    QVERIFY2(posed.out.contains("posed the source by its skeleton") && posed.out.contains("arm_L 4"), qPrintable(posed.out));
    const Run unposed = cli(job + QStringList{"-o", dir.filePath("unposed.glb"), "--no-pose-fit"});
    QCOMPARE(unposed.code, 0);
    QVERIFY(!unposed.out.contains("posed the source"));
    const double a = numberOr(evaluated(dir.filePath("posed.glb"), QString::fromStdString(ref))["deformMeanPct"]);
    const double b = numberOr(evaluated(dir.filePath("unposed.glb"), QString::fromStdString(ref))["deformMeanPct"]);
    QVERIFY2(a > 0 && a < 0.5 && b > 4 * a, qPrintable(QString("posed %1 %, unposed %2 %").arg(a).arg(b)));
}

void TestCliTransfer::positionOnlyMarkersAreQuiet() {
    // The documented position-only form (index -1) prints nothing; one marker that had to move to reach its
    // vertex gives one summary line (issue 14).
    QTemporaryDir dir;
    const TriMesh src = weldSurface(loadCharacter((kSamples + "/m_naked.gltf").toStdString())).mesh;
    const TriMesh dst = weldSurface(loadCharacter((kSamples + "/f_dress.obj").toStdString())).mesh;
    MarkerSet m = loadMarkers((kMarkers + "/m_naked_to_f_dress.json").toStdString(), src, dst);
    for (MarkerPair& p : m.pairs) p.source = p.target = -1;
    const QString quiet = dir.filePath("positions.json");
    saveMarkers(m, quiet.toStdString());
    m.pairs[0].targetPosition.y() += 0.005 * boundingBoxDiagonal(dst.V);
    const QString moved = dir.filePath("moved.json");
    saveMarkers(m, moved.toStdString());
    const QStringList job = {"transfer", "--quiet", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
                             "-o", dir.filePath("out.glb"), "--markers"};
    const Run a = cli(job + QStringList{quiet});
    QCOMPARE(a.code, 0);
    QVERIFY2(!a.err.contains("warning"), qPrintable(a.err));
    const Run b = cli(job + QStringList{moved});
    QCOMPARE(b.code, 0);
    QCOMPARE(b.err.count("warning"), 1);
    QVERIFY2(b.err.contains("1 position-only marker moved"), qPrintable(b.err));
}

void TestCliTransfer::batchWithBadJobFailsButWritesOthers() {
    QTemporaryDir dir;
    const QString a = dir.filePath("dress.glb"), b = dir.filePath("missing.glb"), c = dir.filePath("robe.dae");
    const Run r = cli({"transfer", "--source", kSamples + "/m_naked.gltf",                                  //
                       "--target", kSamples + "/f_dress.obj", "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", a,  //
                       "--target", dir.filePath("nope.obj"), "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", b,   //
                       "--target", kSamples + "/m_robe.obj", "--markers", kMarkers + "/m_naked_to_m_robe.json", "-o", c});
    QCOMPARE(r.code, 2);
    QVERIFY(QFileInfo::exists(a));
    QVERIFY(!QFileInfo::exists(b));
    QVERIFY(QFileInfo::exists(c));
    QVERIFY(r.out.contains("2 of 3 jobs succeeded"));
    QVERIFY2(r.err.contains("nope.obj"), qPrintable(r.err));
    QVERIFY(r.out.contains("[3/3]"));
}

void TestCliTransfer::jobListFile() {
    QTemporaryDir dir;
    const QString jobs = dir.filePath("jobs.json");
    QVERIFY(writeJobs(jobs, QString(R"({"jobs": [
        {"target": "%1/m_robe.obj", "markers": "%2/m_naked_to_m_robe.json", "output": "%3/robe.glb"},
        {"target": "%1/f_dress.obj", "markers": "%2/bad/truncated.json", "output": "%3/dress.glb"}]})")
                                .arg(kSamples, kMarkers, dir.path())));
    const Run r = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--jobs", jobs, "--quiet"});
    QCOMPARE(r.code, 2);
    QVERIFY(QFileInfo::exists(dir.filePath("robe.glb")));
    QVERIFY(!QFileInfo::exists(dir.filePath("dress.glb")));
    QVERIFY(r.out.contains("1 of 2 jobs succeeded"));

    // A job with a joint placed by hand: the exported rig has the joint there.
    const QString placed = dir.filePath("placed.json");
    QVERIFY(writeJobs(placed, QString(R"([{"target": "%1/m_robe.obj", "markers": "%2/m_naked_to_m_robe.json", "output": "%3/robe_knee.glb",
        "jointPlacements": [{"joint": "leg_L", "position": [0.3, 1.0, -0.05]}]}])")
                                  .arg(kSamples, kMarkers, dir.path())));
    QCOMPARE(cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--jobs", placed, "--quiet"}).code, 0);
    const Run info = cli({"inspect", "--json", dir.filePath("robe_knee.glb")});
    QCOMPARE(info.code, 0);
    QJsonArray kneeAt;
    for (const auto& j : QJsonDocument::fromJson(info.out.toUtf8()).object()["joints"].toArray())
        if (j.toObject()["name"].toString() == "leg_L") kneeAt = j.toObject()["position"].toArray();
    QCOMPARE(kneeAt.size(), 3);  // (missing: 0 entries)
    const double placedAt[3] = {0.3, 1.0, -0.05};
    for (int k = 0; k < 3; ++k) QVERIFY2(std::abs(numberOr(kneeAt[k]) - placedAt[k]) < 1e-5, qPrintable(QString::number(k)));
    const QString bad = dir.filePath("bad_placement.json"), unknown = dir.filePath("unknown_joint.json");
    QVERIFY(writeJobs(bad, QString(R"([{"target": "%1/m_robe.obj", "markers": "%2/m_naked_to_m_robe.json", "output": "%3/x.glb",
        "jointPlacements": [{"joint": "leg_L", "position": [0.3]}]}])")
                               .arg(kSamples, kMarkers, dir.path())));
    QVERIFY(writeJobs(unknown, QString(R"([{"target": "%1/m_robe.obj", "markers": "%2/m_naked_to_m_robe.json", "output": "%3/y.glb",
        "jointPlacements": [{"joint": "kneee_L", "position": [0.3, 1.0, -0.05]}]}])")
                                   .arg(kSamples, kMarkers, dir.path())));
    const Run unknownRun = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--jobs", unknown});
    QCOMPARE(unknownRun.code, 2);
    QVERIFY2(unknownRun.err.contains("m_naked.gltf: has no joint named 'kneee_L'"), qPrintable(unknownRun.err));
    QVERIFY(!QFileInfo::exists(dir.filePath("y.glb")));
    const Run badRun = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--jobs", bad, "--quiet"});
    QCOMPARE(badRun.code, 2);
    QVERIFY2(badRun.err.contains("bad_placement.json") && badRun.err.contains("needs a position of 3 numbers"), qPrintable(badRun.err));
}

void TestCliTransfer::usageAndInputErrors() {
    QCOMPARE(cli({"transfer"}).code, 64);
    // No --markers: suggested pairs (issue 18), so a missing source is an input error naming it.
    const Run noFile = cli({"transfer", "--source", "a.gltf", "--target", "b.obj", "-o", "c.glb"});
    QCOMPARE(noFile.code, 2);
    QVERIFY2(noFile.err.contains("a.gltf"), qPrintable(noFile.err));
    QCOMPARE(cli({"transfer", "--source", "a.gltf", "--target", "b.obj", "--target", "d.obj", "--markers", "m.json", "-o",
                  "c.glb", "-o", "e.glb"}).code,
             64);  // --markers for one target of two
    QCOMPARE(cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
                  kMarkers + "/m_naked_to_f_dress.json", "-o", "x.glb", "--max-influences", "9"})
                 .code,
             64);
    QCOMPARE(cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
                  kMarkers + "/m_naked_to_f_dress.json", "-o", "x.glb", "--skin-stiffness", "-1"})
                 .code,
             64);
    for (const char* pull : {"1.5", "-0.1", "nan", "strong"})
        QCOMPARE(cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
                      kMarkers + "/m_naked_to_f_dress.json", "-o", "x.glb", "--marker-pull", pull})
                     .code,
                 64);
    // --param: unknown names list the known ones; values must be non-negative numbers.
    const QStringList pair = {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
                              "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", "x.glb"};
    const Run unknown = cli(pair + QStringList{"--param", "prefit.wobble=1"});
    QCOMPARE(unknown.code, 64);
    QVERIFY2(unknown.err.contains("prefit.bindPrior"), qPrintable(unknown.err));
    QVERIFY2(unknown.err.contains("suggest.searchedPrior"), qPrintable(unknown.err));
    QVERIFY2(unknown.err.contains("skeleton.tangentialTranslation"), qPrintable(unknown.err));
    for (const char* bad : {"prefit.bindPrior=abc", "skeleton.tangentialTranslation=-0.1", "prefit.bindPrior=-1", "prefit.bindPrior", "prefit.bindPrior="})
        QCOMPARE(cli(pair + QStringList{"--param", bad}).code, 64);
    // The suggestion's (used without --markers) are checked with --markers too.
    const Run unknownSuggest = cli(pair + QStringList{"--param", "suggest.wobble=1"});
    QCOMPARE(unknownSuggest.code, 64);
    QVERIFY2(unknownSuggest.err.contains("suggest.searchedPrior"), qPrintable(unknownSuggest.err));
    for (const char* name : {"suggest.symmetricSearch", "suggest.candidateMargin", "suggest.finalistMargin", "suggest.scaleFromArea"})
        QVERIFY2(unknownSuggest.err.contains(name), qPrintable(unknownSuggest.err));
    for (const char* bad :
         {"suggest.searchedPrior=-1", "suggest.searchedPrior", "suggest.laterDeadZone=x", "suggest.symmetricSearch=on",
          "suggest.finalistMargin=-2", "suggest.scaleFromArea=yes"})
        QCOMPARE(cli(pair + QStringList{"--param", bad}).code, 64);
    // Switches take 0 (off) or another number (on): both names are known (suggest.* is only read without --markers).
    QTemporaryDir switches;
    for (const char* off : {"suggest.symmetricSearch=0", "suggest.scaleFromArea=0", "suggest.finalistMargin=1", "prefit.refitAfterZones=0",
                            "skeleton.tangentialTranslation=0", "prefit.hiddenChainTop=0"}) {
        const Run r = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "--markers",
                           kMarkers + "/m_naked_to_f_dress.json", "-o", switches.filePath("x.glb"), "--quiet", "--param", off});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }
    // ... and counts whole numbers of a sane size, said by name.
    for (const char* bad : {"skin.smoothingIterations=1e20", "prefit.maxSamples=2.5", "skin.strayHops=2.5"}) {
        const Run r = cli(pair + QStringList{"--param", bad});
        QCOMPARE(r.code, 64);
        QVERIFY2(r.err.contains("whole number") && r.err.contains(QString(bad).section('=', 0, 0)), qPrintable(r.err));
    }
    const Run solver = cli({"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
                            "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", "x.glb", "--solver", "simplex"});
    QCOMPARE(solver.code, 64);  // a usage error, as in correspond
    QVERIFY(solver.err.contains("simplex"));
    QCOMPARE(cli({"evaluate", "--result", "x.glb"}).code, 64);
    const Run staticRef = cli({"evaluate", "--result", kSamples + "/f_dress.gltf", "--reference", kSamples + "/f_dress.obj"});
    QCOMPARE(staticRef.code, 2);
    QVERIFY(staticRef.err.contains("not rigged"));
}

/// Issue 18: `suggest-markers` writes a marker file with a confidence per pair that `transfer` reads, and
/// `transfer` without --markers uses suggestions, says so and leaves them beside its output.
void TestCliTransfer::suggestedMarkersWithoutMarkerFile() {
    QTemporaryDir dir;
    const QString markers = dir.filePath("suggested.json"), out = dir.filePath("f_dress.glb");
    Run r = cli({"suggest-markers", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "-o", markers});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("suggested pairs"), qPrintable(r.out));
    // f_dress stands as m_naked does: the fit from the limb search's pose is not kept, and not reported.
    QVERIFY2(!r.out.contains("limb search"), qPrintable(r.out));
    QFile f(markers);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonArray pairs = QJsonDocument::fromJson(f.readAll()).object()["pairs"].toArray();
    QVERIFY(pairs.size() >= 10);
    for (const auto& p : pairs) {
        const double c = p.toObject()["confidence"].toDouble(-1);
        QVERIFY2(c > 0 && c <= 1, qPrintable(QString::number(c)));
    }
    r = cli({"transfer", "--quiet", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj", "-o", out});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("no --markers given: using") && r.out.contains("f_dress.glb.suggested-markers.json"), qPrintable(r.out));
    QVERIFY(QFileInfo(out).size() > 10000);
    QVERIFY(QFileInfo::exists(out + ".suggested-markers.json"));
    const QJsonObject e = evaluated(out, kSamples + "/f_dress.gltf");
    QVERIFY2(numberOr(e["deformMeanPct"]) < 0.5, qPrintable(QString::number(numberOr(e["deformMeanPct"]))));
    QCOMPARE(cli({"suggest-markers", "--source", kSamples + "/m_naked.gltf", "-o", markers}).code, 64);
}

QTEST_GUILESS_MAIN(TestCliTransfer)
#include "test_cli_transfer.moc"
