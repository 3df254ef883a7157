// Saving never loses data: a save killed at any point leaves either the old or the new project file,
// whole. A child process (rt_save_loop) rewrites a large project in a loop; we SIGKILL it at random
// moments and read the file back each time.
#include <QtTest>

#include <csignal>
#include <random>

#include "core/error.h"
#include "core/project/project.h"

using namespace rt;

class TestSaveInterrupted : public QObject {
    Q_OBJECT
private slots:
    void killDuringSaveKeepsAWholeFile();
};

void TestSaveInterrupted::killDuringSaveKeepsAWholeFile() {
    QTemporaryDir dir;
    const QString path = dir.filePath("walker.rtproj");
    {
        Project first;
        first.sourcePath = "/nonexistent/source.gltf";
        first.targetPath = "/nonexistent/target.obj";
        first.markers.pairs.resize(8000);
        saveProject(first, path.toStdString());
    }
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> delay(5, 700);
    int versions[2] = {0, 0};
    for (int round = 0; round < 16; ++round) {
        QProcess p;
        p.start(RT_SAVE_LOOP_PATH, {path});
        QVERIFY(p.waitForStarted());
        QVERIFY(p.waitForReadyRead(20000));  // "ready": the loop is about to write
        QThread::msleep(delay(rng));
        ::kill(static_cast<pid_t>(p.processId()), SIGKILL);
        QVERIFY(p.waitForFinished());
        try {
            const Project back = loadProject(path.toStdString());
            const int n = back.markers.size();
            QVERIFY2(n == 8000 || n == 9000, qPrintable(QString("round %1: %2 pairs").arg(round).arg(n)));
            ++versions[n == 9000 ? 1 : 0];
        } catch (const Error& e) {
            QFAIL(qPrintable(QString("round %1: the project file was damaged: %2").arg(round).arg(e.what())));
        }
    }
    // The kills did land while the loop was rewriting (both versions were seen on disk).
    QVERIFY2(versions[0] > 0 && versions[1] > 0, qPrintable(QString("%1 / %2").arg(versions[0]).arg(versions[1])));
}

QTEST_GUILESS_MAIN(TestSaveInterrupted)
#include "test_save_interrupted.moc"
