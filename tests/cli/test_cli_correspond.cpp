// rigtransfer-cli candidates / correspond: exit codes, messages, output files.
#include <QtTest>

#include "tests/support/cli_runner.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>

namespace {

using Run = rt::test::CliRun;

Run cli(const QStringList& args) { return rt::test::runCli(args); }

QJsonObject readJson(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) return {};
    return QJsonDocument::fromJson(f.readAll()).object();
}

const QString kSamples = RT_SAMPLES_DIR;
const QString kMarkers = RT_TEST_DATA_DIR "/markers";

}  // namespace

class TestCliCorrespond : public QObject {
    Q_OBJECT
private slots:
    void helpListsCommands();
    void candidatesWritesHeads_data();
    void candidatesWritesHeads();
    void correspondWritesCorrespondence_data();
    void correspondWritesCorrespondence();
    void badInputExitsTwo_data();
    void badInputExitsTwo();
    void usageErrorsExit64_data();
    void usageErrorsExit64();
};

void TestCliCorrespond::helpListsCommands() {
    const Run r = cli({"--help"});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains("candidates MESH"));
    QVERIFY(r.out.contains("correspond --source"));
}

void TestCliCorrespond::candidatesWritesHeads_data() {
    QTest::addColumn<QString>("mode");
    QTest::newRow("geodesic") << "--geodesic";
    QTest::newRow("euclidean") << "--euclidean";
}

void TestCliCorrespond::candidatesWritesHeads() {
    QFETCH(QString, mode);
    QTemporaryDir dir;
    const QString out = dir.filePath("heads.json");
    const Run r = cli({"candidates", kSamples + "/f_dress.gltf", "-k", "12", mode, "--seed", "3", "-o", out});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QJsonObject j = readJson(out);
    QCOMPARE(j["heads"].toArray().size(), 12);
    QCOMPARE(j["distance"].toString(), mode.mid(2));
    QVERIFY(j["coverageRadius"].toDouble() > 0);
    QCOMPARE(j["clusterOf"].toArray().size(), j["vertices"].toInt());
    // Same seed, same heads.
    const QString again = dir.filePath("again.json");
    QCOMPARE(cli({"candidates", kSamples + "/f_dress.gltf", "-k", "12", mode, "--seed", "3", "-o", again}).code, 0);
    QCOMPARE(readJson(again)["heads"], j["heads"]);
}

void TestCliCorrespond::correspondWritesCorrespondence_data() {
    QTest::addColumn<QString>("solver");
    QTest::newRow("cholesky") << "cholesky";
    QTest::newRow("lbfgs") << "lbfgs";
    QTest::newRow("cg") << "cg";
    QTest::newRow("lm") << "lm";
}

void TestCliCorrespond::correspondWritesCorrespondence() {
    QFETCH(QString, solver);
    QTemporaryDir dir;
    const QString out = dir.filePath("corr.json");
    const Run r = cli({"correspond", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.gltf",
                       "--markers", kMarkers + "/m_naked_to_f_dress.json", "--solver", solver, "-o", out});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("residual mean"));
    const QJsonObject j = readJson(out);
    QCOMPARE(j["format"].toString(), QString("rigtransfer-correspondence"));
    const QJsonArray t2s = j["targetToSource"].toArray();
    QVERIFY(t2s.size() > 400);
    double mean = 0;
    for (const auto& e : t2s) {
        QVERIFY(e.toObject()["face"].toInt() >= 0);
        mean += e.toObject()["residual"].toDouble();
    }
    QVERIFY(mean / t2s.size() < 0.01);
    QCOMPARE(j["markerResidual"].toArray().size(), 23);
}

void TestCliCorrespond::badInputExitsTwo_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("named");
    const QString s = kSamples + "/m_naked.gltf", t = kSamples + "/f_dress.gltf";
    const QString m = kMarkers + "/m_naked_to_f_dress.json";
    QTest::newRow("candidates missing mesh") << QStringList{"candidates", "/nonexistent/x.gltf", "-k", "5", "-o", "/tmp/x.json"}
                                             << "/nonexistent/x.gltf";
    QTest::newRow("candidates not a mesh") << QStringList{"candidates", RT_TEST_DATA_DIR "/bad/garbage.stl", "-k", "5", "-o", "/tmp/x.json"}
                                           << "garbage.stl";
    QTest::newRow("missing markers") << QStringList{"correspond", "--source", s, "--target", t, "--markers", "/nonexistent/m.json", "-o", "/tmp/x.json"}
                                     << "/nonexistent/m.json";
    QTest::newRow("truncated markers") << QStringList{"correspond", "--source", s, "--target", t, "--markers", kMarkers + "/bad/truncated.json", "-o", "/tmp/x.json"}
                                       << "truncated.json";
    QTest::newRow("markers without pairs") << QStringList{"correspond", "--source", s, "--target", t, "--markers", kMarkers + "/bad/no_pairs.json", "-o", "/tmp/x.json"}
                                           << "no_pairs.json";
    QTest::newRow("bad target") << QStringList{"correspond", "--source", s, "--target", RT_TEST_DATA_DIR "/bad/empty.obj", "--markers", m, "-o", "/tmp/x.json"}
                                << "empty.obj";
    QTest::newRow("unwritable output") << QStringList{"correspond", "--source", s, "--target", t, "--markers", m, "-o", "/nonexistent/dir/c.json"}
                                       << "/nonexistent/dir/c.json";
}

void TestCliCorrespond::badInputExitsTwo() {
    QFETCH(QStringList, args);
    QFETCH(QString, named);
    const Run r = cli(args);
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(named), qPrintable(r.err));
}

void TestCliCorrespond::usageErrorsExit64_data() {
    QTest::addColumn<QStringList>("args");
    QTest::newRow("no mesh") << QStringList{"candidates", "-k", "5", "-o", "x.json"};
    QTest::newRow("no output") << QStringList{"candidates", kSamples + "/m_naked.gltf"};
    QTest::newRow("k zero") << QStringList{"candidates", kSamples + "/m_naked.gltf", "-k", "0", "-o", "x.json"};
    QTest::newRow("both distances") << QStringList{"candidates", kSamples + "/m_naked.gltf", "--geodesic", "--euclidean", "-o", "x.json"};
    QTest::newRow("no markers") << QStringList{"correspond", "--source", "a.gltf", "--target", "b.gltf", "-o", "x.json"};
    QTest::newRow("bad solver") << QStringList{"correspond", "--source", "a", "--target", "b", "--markers", "m", "--solver", "magic", "-o", "x"};
}

void TestCliCorrespond::usageErrorsExit64() {
    QFETCH(QStringList, args);
    const Run r = cli(args);
    QCOMPARE(r.code, 64);
    QVERIFY(r.err.contains("usage"));
}

QTEST_GUILESS_MAIN(TestCliCorrespond)
#include "test_cli_correspond.moc"
