// rigtransfer-cli as a user runs it: exit codes, messages, output.
#include <QtTest>

#include "tests/support/cli_runner.h"

namespace {

using Run = rt::test::CliRun;

Run cli(const QStringList& args) { return rt::test::runCli(args); }

}  // namespace

class TestCli : public QObject {
    Q_OBJECT
private slots:
    void helpListsCommands();
    void inspectPrintsCounts_data();
    void inspectPrintsCounts();
    void inspectJson();
    void badInputExitsTwo_data();
    void badInputExitsTwo();
    void usageErrorsExit64();
    void unknownOptionsAreRefused();
    void convertRoundTrips();
};

void TestCli::helpListsCommands() {
    const Run r = cli({"--help"});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains("inspect"));
    QCOMPARE(cli({"--version"}).code, 0);
    QVERIFY(cli({"--version"}).out.contains(RT_VERSION));
}

void TestCli::inspectPrintsCounts_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("expected");
    QTest::newRow("m_naked") << RT_SAMPLES_DIR "/m_naked.gltf" << "vertices: 616   faces: 830";
    QTest::newRow("f_dress") << RT_SAMPLES_DIR "/f_dress.gltf" << "vertices: 633   faces: 924";
    QTest::newRow("m_robe") << RT_SAMPLES_DIR "/m_robe.gltf" << "vertices: 633   faces: 816";
    QTest::newRow("horse") << RT_SAMPLES_DIR "/horse_celtic.gltf" << "vertices: 1013   faces: 1682";
    QTest::newRow("horse joints") << RT_SAMPLES_DIR "/horse_celtic.gltf" << "joints:    49 (42 with weights)";
    QTest::newRow("obj faces") << RT_SAMPLES_DIR "/f_dress.obj" << "faces: 924";
    // Parts next to the welded vertices: the hero's tunic flap touches the tunic at 7 vertices kept apart.
    QTest::newRow("one part") << RT_SAMPLES_DIR "/m_naked.gltf" << "parts: 1 (0 vertices kept apart)";
    QTest::newRow("parts") << RT_SAMPLES_DIR "/m_hero_tunic.obj"
                           << "welded surface vertices: 449   parts: 2 (7 vertices kept apart)";
    QTest::newRow("BCN_Epileptic") << "/usr/share/assimp/models/X/BCN_Epileptic.X" << "vertices: 3014   faces: 5126";
}

void TestCli::inspectPrintsCounts() {
    QFETCH(QString, file);
    QFETCH(QString, expected);
    const Run r = cli({"inspect", file});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains(expected), qPrintable(r.out));
}

void TestCli::inspectJson() {
    const Run r = cli({"inspect", RT_SAMPLES_DIR "/m_robe.gltf", "--json"});
    QCOMPARE(r.code, 0);
    const QJsonDocument doc = QJsonDocument::fromJson(r.out.toUtf8());
    QCOMPARE(doc["faces"].toInt(), 816);
    QCOMPARE(doc["clips"].toArray().size(), 4);
    QCOMPARE(doc["parts"].toInt(), 1);
    QCOMPARE(doc["keptApart"].toInt(), 0);
}

void TestCli::badInputExitsTwo_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("expected");
    QTest::newRow("missing") << "nope.glb" << "nope.glb: file not found";
    QTest::newRow("empty") << RT_TEST_DATA_DIR "/bad/empty.obj" << "empty.obj: file is empty";
    QTest::newRow("unsupported") << RT_TEST_DATA_DIR "/bad/notamesh.xyz" << "unsupported file format";
    QTest::newRow("corrupt") << RT_TEST_DATA_DIR "/bad/truncated.gltf" << "truncated.gltf:";
    QTest::newRow("lines") << RT_TEST_DATA_DIR "/bad/lines.obj" << "only points or lines";
}

void TestCli::badInputExitsTwo() {
    QFETCH(QString, file);
    QFETCH(QString, expected);
    const Run r = cli({"inspect", file});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("error: ") && r.err.contains(expected), qPrintable(r.err));
}

void TestCli::usageErrorsExit64() {
    QCOMPARE(cli({}).code, 64);
    QCOMPARE(cli({"frobnicate"}).code, 64);
    QCOMPARE(cli({"inspect"}).code, 64);
    QCOMPARE(cli({"convert", "a.glb"}).code, 64);
}

/// An option a command does not take is a usage error before any work, naming the nearest one it takes: a
/// `--marker` typo once ran the transfer on suggested pairs instead of the user's file, with exit 0.
void TestCli::unknownOptionsAreRefused() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString out = dir.filePath("out.glb");
    const Run typo = cli({"transfer", "--source", RT_SAMPLES_DIR "/m_naked.gltf", "--target", RT_SAMPLES_DIR "/m_pants.obj",
                          "--marker", "pairs.json", "-o", out});
    QCOMPARE(typo.code, 64);
    QVERIFY2(typo.err.contains("unknown option --marker for transfer (did you mean --markers?)"), qPrintable(typo.err));
    QVERIFY(!QFile::exists(out));
    const Run far = cli({"inspect", RT_SAMPLES_DIR "/m_naked.gltf", "--frobnicate", "1"});
    QCOMPARE(far.code, 64);
    QVERIFY2(far.err.contains("unknown option --frobnicate for inspect") && !far.err.contains("did you mean"), qPrintable(far.err));
    // What the synopses name is taken: `-o` and its long form, flags, and suggest-markers' --param suggest.*.
    const QString pairs = dir.filePath("pairs.json");
    const Run suggest = cli({"suggest-markers", "--source", RT_SAMPLES_DIR "/m_naked.gltf", "--target", RT_SAMPLES_DIR "/m_pants.obj",
                             "--param", "suggest.parentCarries=0", "--output", pairs, "--quiet"});
    QVERIFY2(suggest.code == 0 && QFile::exists(pairs), qPrintable(suggest.err));
    // COMMAND --help: its synopsis, exit 0, nothing run.
    const Run help = cli({"transfer", "--source", RT_SAMPLES_DIR "/m_naked.gltf", "--help", "-o", out});
    QCOMPARE(help.code, 0);
    QVERIFY2(help.out.startsWith("usage: rigtransfer-cli transfer --source S --target T"), qPrintable(help.out));
    QVERIFY(!QFile::exists(out));
    const QString heads = dir.filePath("heads.json");
    const Run candidates = cli({"candidates", RT_SAMPLES_DIR "/m_pants.obj", "-k", "5", "--output", heads});
    QVERIFY2(candidates.code == 0 && QFile::exists(heads), qPrintable(candidates.err));
    const Run transferParam = cli({"suggest-markers", "--source", RT_SAMPLES_DIR "/m_naked.gltf", "--target",
                                   RT_SAMPLES_DIR "/m_pants.obj", "--param", "prefit.deadZone=3", "-o", pairs});
    QCOMPARE(transferParam.code, 64);
    QVERIFY2(transferParam.err.contains("takes only --param suggest.NAME=VALUE"), qPrintable(transferParam.err));
}

void TestCli::convertRoundTrips() {
    QTemporaryDir dir;
    const QString out = dir.filePath("naked.glb");
    const Run r = cli({"convert", RT_SAMPLES_DIR "/m_naked.gltf", out});
    QCOMPARE(r.code, 0);
    const Run i = cli({"inspect", out});
    QCOMPARE(i.code, 0);
    QVERIFY(i.out.contains("vertices: 616   faces: 830"));
    QVERIFY(i.out.contains("joints:    46 (24 with weights)"));
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
