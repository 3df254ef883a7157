// Issue 16, "messages that name the file" and "interrupts": rigtransfer-cli on hostile inputs and signals.
// Every error names the file it is about (source, target, marker file, the -o path, not the staging copy);
// marker, project and job files are bounded in size and nesting; SIGINT / SIGTERM exit 130 and leave no
// staging folder; a staging folder left by a killed run is removed by the next export into its folder.
// Inputs are generated here (no large files in the repository).
#include <QTemporaryDir>
#include <QtTest>

#include <csignal>
#include <unistd.h>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/project/project.h"
#include "tests/support/cli_runner.h"

namespace {

using namespace rt;
using Run = rt::test::CliRun;

const QString kSamples = RT_SAMPLES_DIR;
const QString kMarkers = RT_TEST_DATA_DIR "/markers";

bool writeFile(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
}

/// rigtransfer-cli ARGS under `sh -c`, with shell `limits` first (e.g. "ulimit -v 250000").
Run cliLimited(const QString& limits, const QStringList& args) {
    QString command = limits + "; exec '" RT_CLI_PATH "'";
    for (const QString& a : args) command += " '" + a + "'";
    QProcess p;
    p.start("/bin/sh", {"-c", command});
    p.waitForFinished(300000);
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

/// Staging folders (".rt-export-*") left in `dir`.
QStringList stagingFolders(const QString& dir) {
    return QDir(dir).entryList({".rt-export-*"}, QDir::Dirs | QDir::Hidden | QDir::NoDotAndDotDot);
}

/// f_dress.obj as OBJ text with every vertex line kept and `firstVertex` replacing the first.
QByteArray objWithFirstVertex(const QByteArray& firstVertex) {
    QFile in(kSamples + "/f_dress.obj");
    if (!in.open(QIODevice::ReadOnly)) return {};
    QByteArray out;
    bool replaced = false;
    for (const QByteArray& line : in.readAll().split('\n')) {
        out += (!replaced && line.startsWith("v ")) ? (replaced = true, firstVertex) : line;
        out += '\n';
    }
    return out;
}

/// A large static target: f_dress subdivided `times` times (1:4 midpoint), written as OBJ.
QString writeSubdividedTarget(const QString& path, int times) {
    const Character ch = loadCharacter((kSamples + "/f_dress.obj").toStdString());
    TriMesh m{ch.meshes[0].V, ch.meshes[0].F};
    for (int i = 0; i < times; ++i) m = subdivideMidpoint(m);
    QByteArray text;
    text.reserve(static_cast<int>(m.V.rows() * 40 + m.F.rows() * 30));
    for (Eigen::Index v = 0; v < m.V.rows(); ++v)
        text += "v " + QByteArray::number(m.V(v, 0), 'g', 9) + " " + QByteArray::number(m.V(v, 1), 'g', 9) + " " +
                QByteArray::number(m.V(v, 2), 'g', 9) + "\n";
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        text += "f " + QByteArray::number(m.F(f, 0) + 1) + " " + QByteArray::number(m.F(f, 1) + 1) + " " +
                QByteArray::number(m.F(f, 2) + 1) + "\n";
    return writeFile(path, text) ? path : QString();
}

}  // namespace

class TestCliRobust : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void messagesNameTheFile_data();
    void messagesNameTheFile();
    void fullDiskNamesTheOutput();
    void outOfMemoryNamesTheFile();
    void hugeMarkerFileIsRefusedBeforeParsing();
    void deepNestingIsRefused_data();
    void deepNestingIsRefused();
    void truncatedJobListIsRefused();
    void deepProjectIsRefused();
    void interruptExits130AndCleansUp_data();
    void interruptExits130AndCleansUp();
    void staleStagingFolderIsRemoved();
    void killNineIsCleanedUpByTheNextRun();

private:
    QTemporaryDir m_dir;
    QString m_big;  ///< f_dress subdivided 4 times (about 120k vertices)
};

void TestCliRobust::initTestCase() {
    QVERIFY(m_dir.isValid());
    m_big = writeSubdividedTarget(m_dir.filePath("big.obj"), 4);
    QVERIFY(!m_big.isEmpty());
}

void TestCliRobust::messagesNameTheFile_data() {
    QTest::addColumn<QString>("source");
    QTest::addColumn<QString>("target");
    QTest::addColumn<QString>("markers");
    QTest::addColumn<QString>("named");     // the file the message must start with (after "error: ")
    QTest::addColumn<QString>("expected");  // and a part of its problem

    const QString dir = m_dir.path();
    // A source vertex at 1e30 (the weld collapses: "source mesh has no triangles" named only the target).
    {
        Character ch = loadCharacter((kSamples + "/m_naked.gltf").toStdString());
        ch.meshes[0].V(0, 0) = 1e30;
        saveCharacter(ch, (dir + "/far_source.glb").toStdString());
    }
    QTest::newRow("source vertex at 1e30") << dir + "/far_source.glb" << kSamples + "/f_dress.obj"
                                           << kMarkers + "/m_naked_to_f_dress.json" << dir + "/far_source.glb"
                                           << "lies at (1e+30";
    QVERIFY(writeFile(dir + "/far_target.obj", objWithFirstVertex("v 1e30 0 0")));
    QTest::newRow("target vertex at 1e30") << kSamples + "/m_naked.gltf" << dir + "/far_target.obj"
                                           << kMarkers + "/m_naked_to_f_dress.json" << dir + "/far_target.obj"
                                           << "vertex 0 of mesh 0 'f_dress' lies at (1e+30, 0, 0)";
    // Two marker pairs: "<markers>: at least 3 marker pairs are needed" named no file.
    {
        QFile in(kMarkers + "/m_naked_to_f_dress.json");
        QVERIFY(in.open(QIODevice::ReadOnly));
        QJsonObject o = QJsonDocument::fromJson(in.readAll()).object();
        QJsonArray pairs = o["pairs"].toArray();
        while (pairs.size() > 2) pairs.removeLast();
        o["pairs"] = pairs;
        QVERIFY(writeFile(dir + "/two_pairs.json", QJsonDocument(o).toJson()));
    }
    QTest::newRow("two marker pairs") << kSamples + "/m_naked.gltf" << kSamples + "/f_dress.obj" << dir + "/two_pairs.json"
                                      << dir + "/two_pairs.json" << "at least 3 marker pairs are needed";
    // A suggested pair's confidence (suggest-markers writes one per pair) outside 0..1.
    {
        QFile in(kMarkers + "/m_naked_to_f_dress.json");
        QVERIFY(in.open(QIODevice::ReadOnly));
        QJsonObject o = QJsonDocument::fromJson(in.readAll()).object();
        QJsonArray pairs = o["pairs"].toArray();
        QJsonObject p = pairs[3].toObject();
        p["confidence"] = 1.5;
        pairs[3] = p;
        o["pairs"] = pairs;
        QVERIFY(writeFile(dir + "/bad_confidence.json", QJsonDocument(o).toJson()));
    }
    QTest::newRow("confidence out of range") << kSamples + "/m_naked.gltf" << kSamples + "/f_dress.obj"
                                             << dir + "/bad_confidence.json" << dir + "/bad_confidence.json"
                                             << "pair 3 confidence must be a number from 0 to 1";
}

void TestCliRobust::messagesNameTheFile() {
    QFETCH(QString, source);
    QFETCH(QString, target);
    QFETCH(QString, markers);
    QFETCH(QString, named);
    QFETCH(QString, expected);
    const Run r = rt::test::runCli({"transfer", "--source", source, "--target", target, "--markers", markers, "-o",
                                    m_dir.filePath("named.glb"), "--quiet"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("input error: " + named + ": "), qPrintable(r.err));
    QVERIFY2(r.err.contains(expected), qPrintable(r.err));
    QVERIFY2(!r.err.contains("<"), qPrintable(r.err));  // no placeholder left
    // correspond reads the same inputs and names them the same way.
    const Run c = rt::test::runCli({"correspond", "--source", source, "--target", target, "--markers", markers, "-o",
                                    m_dir.filePath("named.json")});
    QCOMPARE(c.code, 2);
    QVERIFY2(c.err.startsWith("error: " + named + ": "), qPrintable(c.err));
    QVERIFY2(c.err.contains(expected), qPrintable(c.err));
}

void TestCliRobust::fullDiskNamesTheOutput() {
    // A file size limit stands in for a full disk: the write fails with EFBIG (SIGXFSZ ignored).
    QDir(m_dir.path()).mkpath("full");
    const QString out = m_dir.filePath("full/out.glb");
    const Run r = cliLimited("ulimit -f 40; trap '' XFSZ",
                             {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
                              "--markers", kMarkers + "/m_naked_to_f_dress.json", "-o", out, "--quiet"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(out + ": write failed"), qPrintable(r.err));
    QVERIFY2(!r.err.contains(".rt-export"), qPrintable(r.err));
    QCOMPARE(stagingFolders(m_dir.filePath("full")), QStringList());
    QVERIFY(!QFile::exists(out));
}

void TestCliRobust::outOfMemoryNamesTheFile() {
    // 180 MB of address space: enough to start and load, not to transfer 120k vertices (200-250 MB since
    // issue 13, which cut the closest-point trees; the limit was 250 MB before). Two threads whatever the
    // machine: each OpenMP thread's stack takes address space too.
    const Run r = cliLimited("ulimit -v 180000; export OMP_NUM_THREADS=2",
                             {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", m_big, "--markers",
                              kMarkers + "/m_naked_to_f_dress.json", "-o", m_dir.filePath("oom.glb"), "--quiet"});
    QCOMPARE(r.code, 1);
    QVERIFY2(QRegularExpression("error: not enough memory for " + QRegularExpression::escape(m_big) + " \\(\\d+ vertices\\)")
                 .match(r.err).hasMatch(),
             qPrintable(r.err));
}

void TestCliRobust::hugeMarkerFileIsRefusedBeforeParsing() {
    // 50 MB of nested brackets took 1.9 GB before it was refused; under a 1 GB limit it must be refused by size.
    const QString path = m_dir.filePath("brackets.json");
    QVERIFY(writeFile(path, QByteArray(50 << 20, '[')));
    QElapsedTimer t;
    t.start();
    const Run r = cliLimited("ulimit -v 1000000",
                             {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", kSamples + "/f_dress.obj",
                              "--markers", path, "-o", m_dir.filePath("huge.glb"), "--quiet"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(path + ": is 50.0 MB; a marker file is at most 32.0 MB"), qPrintable(r.err));
    QVERIFY2(t.elapsed() < 10000, qPrintable(QString::number(t.elapsed())));
    QFile::remove(path);
}

void TestCliRobust::truncatedJobListIsRefused() {
    // The parser's own words, behind the file's name (parseJsonText).
    const QString path = m_dir.filePath("truncated_jobs.json");
    QVERIFY(writeFile(path, "[{\"source\": "));
    const Run r = rt::test::runCli({"transfer", "--jobs", path, "--quiet"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(path + ": not valid JSON ([json.exception.parse_error.101]"), qPrintable(r.err));
}

void TestCliRobust::deepNestingIsRefused_data() {
    QTest::addColumn<QString>("option");
    QTest::addColumn<QString>("kind");
    QTest::newRow("marker file") << "--markers" << "marker file";
    QTest::newRow("job list") << "--jobs" << "job list";
}

void TestCliRobust::deepNestingIsRefused() {
    QFETCH(QString, option);
    QFETCH(QString, kind);
    // 4 MB, balanced: valid JSON, 2 million levels deep (strings with brackets do not count).
    const QString path = m_dir.filePath("deep.json");
    QVERIFY(writeFile(path, "{\"s\": \"[[[\", \"x\": " + QByteArray(2 << 20, '[') + QByteArray(2 << 20, ']') + "}"));
    QStringList args = {"transfer", "--source", kSamples + "/m_naked.gltf", "--quiet"};
    if (option == "--markers") args << "--target" << kSamples + "/f_dress.obj" << "-o" << m_dir.filePath("deep.glb");
    args << option << path;
    const Run r = cliLimited("ulimit -v 1000000", args);
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(path + ": nests arrays or objects more than 64 levels deep; not a " + kind), qPrintable(r.err));
    // Brackets inside strings are not nesting: a marker file whose names hold brackets still loads.
    const QString named = m_dir.filePath("bracket_names.json");
    {
        QFile in(kMarkers + "/m_naked_to_f_dress.json");
        QVERIFY(in.open(QIODevice::ReadOnly));
        QJsonObject o = QJsonDocument::fromJson(in.readAll()).object();
        o["comment"] = QString(200, '[') + "\\\"{";
        QVERIFY(writeFile(named, QJsonDocument(o).toJson()));
    }
    if (option == "--markers") {
        const Run ok = rt::test::runCli({"correspond", "--source", kSamples + "/m_naked.gltf", "--target",
                                         kSamples + "/f_dress.obj", "--markers", named, "-o", m_dir.filePath("c.json")});
        QVERIFY2(ok.code == 0, qPrintable(ok.err));
    }
}

void TestCliRobust::deepProjectIsRefused() {
    const QString path = m_dir.filePath("deep.rtproj");
    QVERIFY(writeFile(path, "{\"format\": \"rigtransfer-project\", \"x\": " + QByteArray(1 << 20, '[') +
                                QByteArray(1 << 20, ']') + "}"));
    try {
        loadProject(path.toStdString());
        QFAIL("a project nested a million levels deep was accepted");
    } catch (const InputError& e) {
        QVERIFY2(QString(e.what()).startsWith(QFileInfo(path).absoluteFilePath() + ": nests arrays or objects more than 64"),
                 e.what());
    }
}

void TestCliRobust::interruptExits130AndCleansUp_data() {
    QTest::addColumn<int>("signal");
    QTest::addColumn<QString>("stage");  // the progress line after which the signal is sent
    QTest::newRow("SIGINT while fitting") << int(SIGINT) << "fitting";
    QTest::newRow("SIGTERM while fitting") << int(SIGTERM) << "fitting";
    QTest::newRow("SIGINT at export") << int(SIGINT) << "export";
    QTest::newRow("SIGTERM at export") << int(SIGTERM) << "export";
}

void TestCliRobust::interruptExits130AndCleansUp() {
    QFETCH(int, signal);
    QFETCH(QString, stage);
    const QString dir = m_dir.filePath("interrupted_" + QString::number(signal) + stage);
    QVERIFY(QDir().mkpath(dir));
    QProcess p;
    p.start(RT_CLI_PATH, {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", m_big, "--markers",
                          kMarkers + "/m_naked_to_f_dress.json", "-o", dir + "/out.glb"});
    QVERIFY(p.waitForStarted());
    QByteArray seen;
    QElapsedTimer t;
    t.start();
    while (!seen.contains(": " + stage.toUtf8() + " (") && t.elapsed() < 120000 && p.state() == QProcess::Running) {
        p.waitForReadyRead(20);
        seen += p.readAllStandardOutput();
    }
    QVERIFY2(p.state() == QProcess::Running, seen.constData());
    if (stage == "export") QThread::msleep(5);  // inside the 20 ms export, its staging folder open
    ::kill(static_cast<pid_t>(p.processId()), signal);
    QVERIFY(p.waitForFinished(60000));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 130);
    QVERIFY(QString::fromUtf8(p.readAllStandardError()).contains("cancelled"));
    QCOMPARE(stagingFolders(dir), QStringList());
    // At export the file may have been written (whole) before the stop; never a partial one.
    if (QFile::exists(dir + "/out.glb")) QVERIFY(loadCharacter((dir + "/out.glb").toStdString()).isRigged());
}

void TestCliRobust::staleStagingFolderIsRemoved() {
    const QString dir = m_dir.filePath("stale");
    QVERIFY(QDir().mkpath(dir));
    // A PID that is gone: a finished child's.
    QProcess gone;
    gone.start("/bin/true", {});
    QVERIFY(gone.waitForFinished());
    const qint64 deadPid = gone.processId() > 0 ? gone.processId() : 99999999;
    QProcess finished;  // processId() is 0 once finished: start another and read it while running
    finished.start("/bin/sleep", {"0.2"});
    QVERIFY(finished.waitForStarted());
    const qint64 pid = finished.processId();
    QVERIFY(finished.waitForFinished());
    const QString stale = dir + "/.rt-export-" + QString::number(pid > 0 ? pid : deadPid) + "-42";
    const QString live = dir + "/.rt-export-" + QString::number(::getpid()) + "-43";  // this test is running
    QVERIFY(QDir().mkpath(stale));
    QVERIFY(QDir().mkpath(live));
    QVERIFY(writeFile(stale + "/out.glb", "half a file"));
    const Run r = rt::test::runCli({"convert", kSamples + "/m_naked.gltf", dir + "/out.glb"});
    QCOMPARE(r.code, 0);
    QVERIFY(!QFileInfo::exists(stale));
    QVERIFY(QFileInfo::exists(live));
    QCOMPARE(stagingFolders(dir), QStringList({QFileInfo(live).fileName()}));
}

void TestCliRobust::killNineIsCleanedUpByTheNextRun() {
    // SIGKILL cannot be caught: a staging folder the export had open stays until the next export there.
    // The export of the big target takes about 20 ms: kills a few ms after it starts land inside it.
    const QString dir = m_dir.filePath("killed");
    QVERIFY(QDir().mkpath(dir));
    int leftBehind = 0;
    for (int delayMs = 2; delayMs <= 12 && leftBehind == 0; delayMs += 2) {
        QProcess p;
        p.start(RT_CLI_PATH, {"transfer", "--source", kSamples + "/m_naked.gltf", "--target", m_big, "--markers",
                              kMarkers + "/m_naked_to_f_dress.json", "-o", dir + "/out.glb"});
        QVERIFY(p.waitForStarted());
        QByteArray seen;
        while (!seen.contains(": export (") && p.state() == QProcess::Running) {
            p.waitForReadyRead(20);
            seen += p.readAllStandardOutput();
        }
        QThread::msleep(static_cast<unsigned long>(delayMs));
        ::kill(static_cast<pid_t>(p.processId()), SIGKILL);
        QVERIFY(p.waitForFinished(60000));
        leftBehind = static_cast<int>(stagingFolders(dir).size());
    }
    qInfo("a kill -9 left %d staging folder(s)", leftBehind);
    const Run r = rt::test::runCli({"convert", kSamples + "/m_naked.gltf", dir + "/naked.glb"});
    QCOMPARE(r.code, 0);
    QCOMPARE(stagingFolders(dir), QStringList());
}

QTEST_GUILESS_MAIN(TestCliRobust)
#include "test_cli_robust.moc"
