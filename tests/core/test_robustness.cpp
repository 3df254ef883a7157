// Hostile input: every file of assimp-testmodels' invalid/ folder, truncated and bit-flipped copies of
// the samples in every format we read. Each load either succeeds with finite geometry or throws an
// InputError naming the file; nothing crashes. CI also runs this under ASan + UBSan (RT_SANITIZE).
#include <QtTest>

#include <random>

#include "core/error.h"
#include "core/io/character_io.h"

using namespace rt;

namespace {

/// Loads `path`; returns "" on success (and checks the result), else the error message.
QString tryLoad(const QString& path) {
    try {
        const Character ch = loadCharacter(path.toStdString());
        for (const auto& m : ch.meshes) {
            if (!m.V.allFinite()) return "non-finite geometry accepted";
            if (m.F.size() && (m.F.minCoeff() < 0 || m.F.maxCoeff() >= m.vertexCount())) return "bad face index accepted";
            for (const auto& list : m.skin.weights)
                for (const auto& w : list)
                    if (w.joint < 0 || w.joint >= ch.skeleton.jointCount()) return "bad joint index accepted";
        }
        return {};
    } catch (const InputError& e) {
        const QString msg = e.what();
        if (!msg.startsWith(path)) return "message does not name the file: " + msg;
        return "error: " + msg;
    }
}

/// Writes `bytes` to `path` and loads it: "" on success, "error: ..." for a clean InputError, else the defect.
QString writeAndLoad(const QString& path, const QByteArray& bytes) {
    QFile out(path);
    if (!out.open(QIODevice::WriteOnly)) return "cannot write " + path;
    out.write(bytes);
    out.close();
    return tryLoad(path);
}

QStringList sampleFiles() {
    QStringList out;
    for (const char* f : {"m_naked.gltf", "horse_celtic.obj", "f_dress.gltf"}) out << QString(RT_SAMPLES_DIR "/") + f;
    out << "/usr/share/assimp/models/X/BCN_Epileptic.X";
    out << "/usr/share/assimp/models/FBX/animation_with_skeleton.fbx";
    return out;
}

}  // namespace

class TestRobustness : public QObject {
    Q_OBJECT
private slots:
    void invalidCorpus();
    void truncatedCopies();
    void bitFlippedCopies();
    void exportedFilesSurviveCorruption();
};

void TestRobustness::invalidCorpus() {
    const QDir dir("/usr/share/assimp/models/invalid");
    int count = 0;
    for (const QString& f : dir.entryList(QDir::Files)) {
        const QString r = tryLoad(dir.filePath(f));
        QVERIFY2(r.isEmpty() || r.startsWith("error: "), qPrintable(f + ": " + r));
        ++count;
    }
    QVERIFY(count >= 10);
}

void TestRobustness::truncatedCopies() {
    QTemporaryDir tmp;
    int failures = 0, loads = 0;
    for (const QString& src : sampleFiles()) {
        QFile in(src);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray all = in.readAll();
        for (int k = 1; k < 16; ++k) {
            const QString path = tmp.filePath(QString("cut%1_").arg(k) + QFileInfo(src).fileName());
            const QString r = writeAndLoad(path, all.left(all.size() * k / 16));
            QVERIFY2(r.isEmpty() || r.startsWith("error: "), qPrintable(path + ": " + r));
            failures += !r.isEmpty();
            ++loads;
        }
    }
    QVERIFY(failures > loads / 3);  // most cuts are detected as corrupt
}

void TestRobustness::bitFlippedCopies() {
    QTemporaryDir tmp;
    std::mt19937 rng(20261213);
    for (const QString& src : sampleFiles()) {
        QFile in(src);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray all = in.readAll();
        for (int k = 0; k < 12; ++k) {
            QByteArray bytes = all;
            std::uniform_int_distribution<int> pos(0, bytes.size() - 1), bit(0, 7);
            for (int flips = 0; flips < 1 + k * 3; ++flips) bytes[pos(rng)] = char(bytes[pos(rng)] ^ (1 << bit(rng)));
            const QString path = tmp.filePath(QString("flip%1_").arg(k) + QFileInfo(src).fileName());
            const QString r = writeAndLoad(path, bytes);
            QVERIFY2(r.isEmpty() || r.startsWith("error: "), qPrintable(path + ": " + r));
        }
    }
}

void TestRobustness::exportedFilesSurviveCorruption() {
    // Our own writers' output (.glb binary chunks, .dae XML) cut and flipped.
    QTemporaryDir tmp;
    const Character ch = loadCharacter(RT_SAMPLES_DIR "/m_robe.gltf");
    std::mt19937 rng(7);
    for (const char* ext : {".glb", ".dae"}) {
        const QString good = tmp.filePath(QString("good") + ext);
        saveCharacter(ch, good.toStdString());
        QFile in(good);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray all = in.readAll();
        for (int k = 0; k < 10; ++k) {
            QByteArray bytes = k % 2 ? all.left(all.size() * k / 10) : all;
            std::uniform_int_distribution<int> pos(0, std::max(0, int(bytes.size()) - 1));
            if (k % 2 == 0)
                for (int f = 0; f < 4; ++f) bytes[pos(rng)] = char(rng());
            const QString path = tmp.filePath(QString("bad%1").arg(k) + ext);
            const QString r = writeAndLoad(path, bytes);
            QVERIFY2(r.isEmpty() || r.startsWith("error: "), qPrintable(path + ": " + r));
        }
    }
}

QTEST_GUILESS_MAIN(TestRobustness)
#include "test_robustness.moc"
