// Import and export through Assimp and RigTransfer's own glTF writer: counts, round trips, bad input.
#include <QtTest>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/io/inspect.h"
#include "core/mesh/skinning.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

const char* kAssimpModels = "/usr/share/assimp/models";

struct Counts {
    int meshes, vertices, faces, joints, weightedJoints, clips;
};

int weightedJointCount(const Character& ch) {
    std::vector<int> used(ch.skeleton.jointCount(), 0);
    for (const auto& m : ch.meshes)
        for (const auto& list : m.skin.weights)
            for (const auto& w : list) used[w.joint] = 1;
    int n = 0;
    for (int u : used) n += u;
    return n;
}

/// Number of distinct (position, normal, uv, weights) vertices: what formats without shared indices
/// (Collada, OBJ) can carry back, since Assimp expands them per corner and identical corners re-join.
int distinctVertexCount(const Mesh& m) {
    std::set<std::vector<double>> keys;
    for (int v = 0; v < m.vertexCount(); ++v) {
        std::vector<double> k;
        for (int c = 0; c < 3; ++c) k.push_back(static_cast<float>(m.V(v, c)));
        if (m.N.rows()) for (int c = 0; c < 3; ++c) k.push_back(static_cast<float>(m.N(v, c)));
        if (m.UV.rows()) for (int c = 0; c < 2; ++c) k.push_back(static_cast<float>(m.UV(v, c)));
        keys.insert(k);
    }
    return static_cast<int>(keys.size());
}

void compareCharacters(const Character& a, const Character& b, bool sameVertexOrder) {
    QCOMPARE(b.meshes.size(), a.meshes.size());
    QCOMPARE(b.faceCount(), a.faceCount());
    QCOMPARE(b.skeleton.jointCount(), a.skeleton.jointCount());
    const double diag = a.bounds().diagonal().norm();
    for (int j = 0; j < a.skeleton.jointCount(); ++j) {
        const Joint& ja = a.skeleton.joints[j];
        const int k = b.skeleton.find(ja.name);
        QVERIFY2(k >= 0, ja.name.c_str());
        const Joint& jb = b.skeleton.joints[k];
        const std::string pa = ja.parent >= 0 ? a.skeleton.joints[ja.parent].name : "";
        const std::string pb = jb.parent >= 0 ? b.skeleton.joints[jb.parent].name : "";
        QCOMPARE(pb, pa);
        const double err = (ja.globalBind - jb.globalBind).cwiseAbs().maxCoeff();
        QVERIFY2(err < 1e-5 * std::max(1.0, diag), qPrintable(QString("%1: bind error %2").arg(ja.name.c_str()).arg(err)));
        QVERIFY((ja.inverseBind - jb.inverseBind).cwiseAbs().maxCoeff() < 1e-4 * std::max(1.0, diag));
    }
    QCOMPARE(b.animations.size(), a.animations.size());
    for (size_t c = 0; c < a.animations.size(); ++c) {
        const Animation& ca = a.animations[c];
        const int cb = b.findAnimation(ca.name);
        QVERIFY2(cb >= 0, ca.name.c_str());
        const Animation& clipB = b.animations[cb];
        QVERIFY(std::abs(clipB.duration - ca.duration) < 1e-3);
        if (sameVertexOrder) QCOMPARE(clipB.keyCount(), ca.keyCount());  // Collada stores matrices per key time
        // Keys: the same joint poses at a few times (global: a writer may fold the transform above the root
        // joints into them).
        for (double t : {0.0, ca.duration * 0.37, ca.duration}) {
            const auto la = globalPose(a.skeleton, sampleLocalPose(a.skeleton, ca, t));
            const auto lb = globalPose(b.skeleton, sampleLocalPose(b.skeleton, clipB, t));
            for (int j = 0; j < a.skeleton.jointCount(); ++j) {
                const int k = b.skeleton.find(a.skeleton.joints[j].name);
                QVERIFY((la[j] - lb[k]).cwiseAbs().maxCoeff() < 1e-4 * std::max(1.0, diag));
            }
        }
    }
    // Geometry and weights: by index when the format keeps vertex order, else by position.
    for (size_t m = 0; m < a.meshes.size(); ++m) {
        const Mesh& ma = a.meshes[m];
        const Mesh& mb = b.meshes[m];
        if (sameVertexOrder) QCOMPARE(mb.vertexCount(), ma.vertexCount());
        else QVERIFY(mb.vertexCount() <= ma.vertexCount() && mb.vertexCount() >= distinctVertexCount(ma) * 9 / 10);
        for (int v = 0; v < mb.vertexCount(); ++v) {
            // Candidates: the same index, or (formats that re-join corners) every vertex at that position.
            std::vector<int> candidates;
            if (sameVertexOrder) candidates.push_back(v);
            else
                for (int u = 0; u < ma.vertexCount(); ++u)
                    if ((ma.V.row(u) - mb.V.row(v)).norm() < 1e-5 * diag) candidates.push_back(u);
            QVERIFY2(!candidates.empty(), qPrintable(QString("vertex %1 has no counterpart").arg(v)));
            QVERIFY((ma.V.row(candidates[0]) - mb.V.row(v)).norm() < 1e-5 * diag);
            if (ma.skin.isEmpty()) continue;
            std::map<std::string, double> wb;
            for (const auto& w : mb.skin.weights[v]) wb[b.skeleton.joints[w.joint].name] += w.weight;
            bool matched = false;
            for (int u : candidates) {
                std::map<std::string, double> wa;
                for (const auto& w : ma.skin.weights[u]) wa[a.skeleton.joints[w.joint].name] += w.weight;
                bool same = wa.size() == wb.size();
                for (const auto& [name, w] : wa) same = same && wb.count(name) && std::abs(wb.at(name) - w) < 1e-5;
                matched = matched || same;
            }
            if (!matched) {
                QString msg = QString("vertex %1: weights differ; got").arg(v);
                for (const auto& [n, w] : wb) msg += QString(" %1=%2").arg(n.c_str()).arg(w);
                for (int u : candidates) {
                    msg += QString("; candidate %1:").arg(u);
                    for (const auto& w : ma.skin.weights[u]) msg += QString(" %1=%2").arg(a.skeleton.joints[w.joint].name.c_str()).arg(w.weight);
                }
                QFAIL(qPrintable(msg));
            }
        }
    }
}

}  // namespace

class TestIo : public QObject {
    Q_OBJECT
private slots:
    void importCounts_data();
    void importCounts();
    void roundTrip_data();
    void roundTrip();
    void exportWritesEightInfluences();
    void exportObjIsStatic();
    void quadsAreTriangulated();
    void objKeepsTheFilesVertexOrder();
    void objWordsAndLines();
    void loadRejectsBadFiles_data();
    void loadRejectsBadFiles();
    void assimpInvalidCorpusNeverCrashes();
    void truncatedSamplesGiveClearErrors();
    void exportRejectsBadTargets();
    void meshNamedLikeAJoint();
    void inspectJsonHasCounts();
};

void TestIo::importCounts_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("vertices");
    QTest::addColumn<int>("faces");
    QTest::addColumn<int>("joints");
    QTest::addColumn<int>("weighted");
    QTest::addColumn<int>("clips");
    // Counts from resources/samples/manifest.json (vertices/faces/bones/weighted_bones/animations).
    QTest::newRow("m_naked") << RT_SAMPLES_DIR "/m_naked.gltf" << 616 << 830 << 46 << 24 << 4;
    QTest::newRow("f_dress") << RT_SAMPLES_DIR "/f_dress.gltf" << 633 << 924 << 46 << 24 << 4;
    QTest::newRow("m_robe") << RT_SAMPLES_DIR "/m_robe.gltf" << 633 << 816 << 46 << 24 << 4;
    QTest::newRow("horse") << RT_SAMPLES_DIR "/horse_celtic.gltf" << 1013 << 1682 << 49 << 42 << 4;
    QTest::newRow("m_naked.obj") << RT_SAMPLES_DIR "/m_naked.obj" << 616 << 830 << 0 << 0 << 0;
    QTest::newRow("f_dress.obj") << RT_SAMPLES_DIR "/f_dress.obj" << 633 << 924 << 0 << 0 << 0;
    QTest::newRow("horse.obj") << RT_SAMPLES_DIR "/horse_celtic.obj" << 1013 << 1682 << 0 << 0 << 0;
    QTest::newRow("BCN_Epileptic.X") << QString(kAssimpModels) + "/X/BCN_Epileptic.X" << 3014 << 5126 << 54 << 54 << 1;
}

void TestIo::importCounts() {
    QFETCH(QString, file);
    QFETCH(int, vertices);
    QFETCH(int, faces);
    QFETCH(int, joints);
    QFETCH(int, weighted);
    QFETCH(int, clips);
    const Character ch = loadCharacter(file.toStdString());
    if (vertices >= 0) QCOMPARE(ch.vertexCount(), vertices);
    QCOMPARE(ch.faceCount(), faces);
    QCOMPARE(ch.skeleton.jointCount(), joints);
    QCOMPARE(weightedJointCount(ch), weighted);
    QCOMPARE(int(ch.animations.size()), clips);
    QCOMPARE(ch.upAxis, 'Y');
    const auto box = ch.bounds();
    if (file.contains("m_naked")) {
        QVERIFY(std::abs(box.max().y() - 3.85) < 0.01);  // a human is about 3.85 units tall
        QVERIFY(box.min().y() > -0.01);
    }
}

void TestIo::roundTrip_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("ext");
    for (const char* ext : {".glb", ".gltf", ".dae", ".fbx"}) {
        for (const char* f : {"m_naked.gltf", "f_dress.gltf", "horse_celtic.gltf"})
            QTest::newRow(qPrintable(QString(f) + ext)) << QString(RT_SAMPLES_DIR "/") + f << ext;
        QTest::newRow(qPrintable(QString("BCN_Epileptic") + ext)) << QString(kAssimpModels) + "/X/BCN_Epileptic.X" << ext;
        QTest::newRow(qPrintable(QString("animation_with_skeleton") + ext))
            << QString(kAssimpModels) + "/FBX/animation_with_skeleton.fbx" << ext;
        QTest::newRow(qPrintable(QString("simple_skin") + ext))
            << QString(kAssimpModels) + "/glTF2/simple_skin/simple_skin.gltf" << ext;
    }
}

void TestIo::roundTrip() {
    QFETCH(QString, file);
    QFETCH(QString, ext);
    const Character a = loadCharacter(file.toStdString());
    QTemporaryDir dir;
    const std::string out = dir.filePath("out" + ext).toStdString();
    ExportOptions opt;
    opt.maxInfluences = 8;
    saveCharacter(a, out, opt);
    const Character b = loadCharacter(out);
    compareCharacters(a, b, ext != ".dae" && ext != ".fbx");
    // Nothing but the result is left in the folder (no staging files).
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden | QDir::Dirs | QDir::NoDotAndDotDot).size(), 1);
}

void TestIo::exportWritesEightInfluences() {
    Character ch = test::twoBoneCylinder();
    // Add six more joints and spread one vertex over all eight.
    for (int k = 0; k < 6; ++k) {
        Joint j{"extra" + std::to_string(k), 1};
        j.localBind.setIdentity();
        ch.skeleton.joints.push_back(j);
    }
    ch.skeleton.updateGlobalsFromLocals();
    auto& w = ch.meshes[0].skin.weights[0];
    w.clear();
    for (int k = 0; k < 8; ++k) w.push_back({k, (k + 1) / 36.0});
    ch.meshes[0].skin.normalize();
    QTemporaryDir dir;
    const std::string out = dir.filePath("eight.glb").toStdString();
    ExportOptions opt;
    opt.maxInfluences = 8;
    saveCharacter(ch, out, opt);
    ImportOptions in;
    in.maxInfluences = 8;
    const Character b = loadCharacter(out, in);
    QCOMPARE(int(b.meshes[0].skin.weights[0].size()), 8);
    // With the default (4), the four largest remain, renormalised.
    saveCharacter(ch, out);
    const Character c = loadCharacter(out, in);
    QCOMPARE(int(c.meshes[0].skin.weights[0].size()), 4);
    QVERIFY(std::abs(c.meshes[0].skin.weights[0][0].weight - 8.0 / 26.0) < 1e-5);
}

void TestIo::exportObjIsStatic() {
    const Character a = loadCharacter(RT_SAMPLES_DIR "/m_robe.gltf");
    QTemporaryDir dir;
    const std::string out = dir.filePath("robe.obj").toStdString();
    saveCharacter(a, out);
    const Character b = loadCharacter(out);
    QVERIFY(!b.isRigged());
    QCOMPARE(b.faceCount(), a.faceCount());
    QVERIFY((b.bounds().diagonal() - a.bounds().diagonal()).norm() < 1e-5);
}

void TestIo::quadsAreTriangulated() {
    const Character ch = loadCharacter(RT_TEST_DATA_DIR "/quads.obj");
    QCOMPARE(ch.faceCount(), 4);
    QCOMPARE(ch.vertexCount(), 6);
}

void TestIo::objKeepsTheFilesVertexOrder() {
    // NAME.obj is the bind-pose mesh of NAME.gltf with the same vertex order (resources/samples/manifest.json).
    for (const char* name : {"m_naked", "m_robe", "horse_celtic"}) {
        const Character obj = loadCharacter(QString(RT_SAMPLES_DIR "/%1.obj").arg(name).toStdString());
        const Character gltf = loadCharacter(QString(RT_SAMPLES_DIR "/%1.gltf").arg(name).toStdString());
        QCOMPARE(obj.meshes.size(), size_t(1));
        QCOMPARE(obj.meshes[0].vertexCount(), gltf.meshes[0].vertexCount());
        QVERIFY((obj.meshes[0].V - gltf.meshes[0].V).cwiseAbs().maxCoeff() < 1e-5);
        QVERIFY(obj.meshes[0].F == gltf.meshes[0].F);
        QVERIFY((obj.meshes[0].UV - gltf.meshes[0].UV).cwiseAbs().maxCoeff() < 1e-5);  // both bottom-left origin
    }
    // A file whose corners index v, vt, vn differently gets one vertex per distinct triple.
    QTemporaryDir dir;
    const QString path = dir.filePath("split.obj");
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.5\n"
            "f 1/1 2/2 3/3\nf 2/5 4/4 3/3\n");
    f.close();
    const Character split = loadCharacter(path.toStdString());
    QCOMPARE(split.vertexCount(), 5);  // vertex 2 appears with two UVs
    QCOMPARE(weldSurface(split).mesh.vertexCount(), 4);
    // Groups (`g`, as Maya and this tool's own OBJ export write them) are meshes, like objects (`o`): a body
    // and a belt keep their names; the shared edge still welds them into one surface.
    const QString groups = dir.filePath("groups.obj");
    QFile g(groups);
    QVERIFY(g.open(QIODevice::WriteOnly));
    g.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng body\nf 1 2 3\ng belt\nf 2 4 3\n");
    g.close();
    const Character grouped = loadCharacter(groups.toStdString());
    QCOMPARE(grouped.meshes.size(), size_t(2));
    QCOMPARE(grouped.meshes[0].name, std::string("body"));
    QCOMPARE(grouped.meshes[1].name, std::string("belt"));
    QCOMPARE(weldSurface(grouped).mesh.vertexCount(), 4);
}

// The OBJ reader splits lines at '\n' (a '\r' before it is white space), words at any white space, and numbers
// with std::from_chars, passing what that does not take ('+1', hexadecimal) to strtod/strtol. It reads the file in
// 4 MiB blocks: a line longer than a block, and lines across a block's end, read as any other, and the line
// numbers of errors count every line.
void TestIo::objWordsAndLines() {
    QTemporaryDir dir;
    const auto write = [&](const QString& name, const QByteArray& text) {
        const QString path = dir.filePath(name);
        QFile f(path);
        if (!f.open(QIODevice::WriteOnly)) return QString();
        f.write(text);
        return path;
    };
    // A comment that pads `text` so the next line starts `before` bytes ahead of a block's end (8 MiB).
    const auto padTo = [](QByteArray& text, int before) {
        const int n = (8 << 20) - before - static_cast<int>(text.size()) - 2;
        text += "#" + QByteArray(std::max(n, 0), 'x') + "\n";
    };
    QByteArray text = "# a comment\r\nv\t+1 0x1p-1 -0 # after a vertex\r\nv 1e2 .5 0\v\nv 0 1 0\f\r\n";
    text += "# " + QByteArray(5 << 20, 'x') + "\r\n";  // longer than a block: across the first block's end
    QByteArray many;
    for (int i = 0; i < 200000; ++i) many += "vn 0 0 1\n";
    text += many;
    padTo(text, 3);
    text += "v 7.25 8.5 9\n";  // "v 7" in the second block, ".25 8.5 9" in the third
    text += "vt 0.25\r\nvt 0.5 0.75 1\r\ng\tbody \r\nf 1/1/1\t2/2/2 -1/1/3 \r\nusemtl skin\nf 1//1 2//1 3//1";  // no last newline
    const std::string path = write("words.obj", text).toStdString();
    const Character ch = loadCharacter(path);
    QCOMPARE(ch.meshes.size(), size_t(2));
    QCOMPARE(ch.meshes[0].name, std::string("body"));
    QCOMPARE(ch.meshes[1].name, std::string("body"));
    QCOMPARE(ch.materials.size(), size_t(1));
    QCOMPARE(ch.materials[0].name, std::string("skin"));
    QCOMPARE(ch.meshes[1].material, 0);
    const Mesh& m = ch.meshes[0];
    QCOMPARE(m.vertexCount(), 3);  // corners with different v, vt, vn indices: one vertex per distinct triple
    QCOMPARE(m.V(0, 0), 1.0);
    QCOMPARE(m.V(0, 1), 0.5);
    QCOMPARE(m.V(1, 0), 100.0);
    QCOMPARE(m.V(1, 1), 0.5);
    QCOMPARE(m.V(2, 0), 7.25);  // the vertex across the block's end
    QCOMPARE(m.V(2, 1), 8.5);
    QCOMPARE(m.V(2, 2), 9.0);
    QCOMPARE(m.UV(0, 0), 0.25);  // a 1D texture coordinate: v = 0
    QCOMPARE(m.UV(0, 1), 0.0);
    QCOMPARE(m.UV(1, 1), 0.75);
    QCOMPARE(ch.meshes[1].faceCount(), 1);

    // An error's line number counts every line before it, the long one too; the bad line lies across a block's end.
    QByteArray bad = "v 0 0 0\n# " + QByteArray(5 << 20, 'x') + "\n" + many;
    padTo(bad, 5);
    const int line = static_cast<int>(bad.count('\n')) + 1;
    bad += "v 1 2 three\n";
    const std::string badPath = write("bad_words.obj", bad).toStdString();
    try {
        loadCharacter(badPath);
        QFAIL("a word that is not a number was read");
    } catch (const InputError& e) {
        const std::string msg = e.what();
        const std::string expected = "line " + std::to_string(line) + ": 'three' is not a number";
        QVERIFY2(msg.find(expected) != std::string::npos, msg.c_str());
    }
}

void TestIo::loadRejectsBadFiles_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("expected");
    const QString bad = RT_TEST_DATA_DIR "/bad/";
    QTest::newRow("missing") << bad + "does_not_exist.gltf" << "file not found";
    QTest::newRow("directory") << bad << "is a directory";
    QTest::newRow("empty") << bad + "empty.obj" << "file is empty";
    QTest::newRow("unsupported extension") << bad + "notamesh.xyz" << "unsupported file format '.xyz'";
    QTest::newRow("truncated glTF") << bad + "truncated.gltf" << "corrupt, truncated";
    QTest::newRow("bad accessor") << bad + "badaccessor.gltf" << "corrupt";
    QTest::newRow("NaN coordinate") << bad + "nan.obj" << "non-finite";
    QTest::newRow("no faces") << bad + "nofaces.obj" << "no";
    QTest::newRow("points only") << bad + "points.obj" << "only points or lines";
    QTest::newRow("lines only") << bad + "lines.obj" << "only points or lines";
    QTest::newRow("garbage STL") << bad + "garbage.stl" << "";
}

void TestIo::loadRejectsBadFiles() {
    QFETCH(QString, file);
    QFETCH(QString, expected);
    try {
        loadCharacter(file.toStdString());
        QFAIL("loading should have failed");
    } catch (const InputError& e) {
        const QString msg = e.what();
        QVERIFY2(msg.contains(QFileInfo(file).fileName()) || msg.contains(file), qPrintable(msg));
        QVERIFY2(msg.contains(expected), qPrintable(msg));
    }
}

void TestIo::assimpInvalidCorpusNeverCrashes() {
    const QDir dir(QString(kAssimpModels) + "/invalid");
    const auto files = dir.entryList(QDir::Files);
    QVERIFY(files.size() >= 10);
    for (const QString& f : files) {
        const std::string path = dir.filePath(f).toStdString();
        try {
            const Character ch = loadCharacter(path);
            QVERIFY(ch.faceCount() > 0);  // a success must be a real mesh
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).startsWith(QString::fromStdString(path)), e.what());
        }
    }
}

void TestIo::truncatedSamplesGiveClearErrors() {
    QTemporaryDir dir;
    for (const char* name : {"m_naked.gltf", "horse_celtic.gltf", "m_naked.obj"}) {
        QFile src(QString(RT_SAMPLES_DIR "/") + name);
        QVERIFY(src.open(QIODevice::ReadOnly));
        const QByteArray all = src.readAll();
        for (double frac : {0.1, 0.5, 0.9, 0.999}) {
            const QString path = dir.filePath(QString("cut_%1_%2").arg(frac).arg(name));
            QFile out(path);
            QVERIFY(out.open(QIODevice::WriteOnly));
            out.write(all.left(int(all.size() * frac)));
            out.close();
            try {
                const Character ch = loadCharacter(path.toStdString());
                QVERIFY(ch.faceCount() > 0);  // OBJ cut between lines is a smaller valid mesh
            } catch (const InputError& e) {
                QVERIFY2(QString(e.what()).contains(QFileInfo(path).fileName()), e.what());
            }
        }
    }
}

void TestIo::exportRejectsBadTargets() {
    const Character a = test::twoBoneCylinder();
    QVERIFY_THROWS_EXCEPTION(InputError, saveCharacter(a, "/tmp/x.unknownformat"));
    QVERIFY_THROWS_EXCEPTION(InputError, saveCharacter(a, "/nonexistent/folder/x.glb"));
    QVERIFY_THROWS_EXCEPTION(InputError, saveCharacter(Character{}, "/tmp/empty.glb"));
}

void TestIo::inspectJsonHasCounts() {
    const Character ch = loadCharacter(RT_SAMPLES_DIR "/f_dress.gltf");
    const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(describeCharacterJson(ch)));
    QVERIFY(doc.isObject());
    QCOMPARE(doc["vertices"].toInt(), 633);
    QCOMPARE(doc["faces"].toInt(), 924);
    QCOMPARE(doc["joints"].toArray().size(), 46);
    QCOMPARE(doc["weightedJoints"].toInt(), 24);
    QCOMPARE(doc["clips"].toArray().size(), 4);
    QCOMPARE(doc["upAxis"].toString(), QString("Y"));
    const QString text = QString::fromStdString(describeCharacter(ch));
    QVERIFY(text.contains("vertices: 633"));
    QVERIFY(text.contains("joints:    46 (24 with weights)"));
}

void TestIo::meshNamedLikeAJoint() {
    // A mesh called "hip" beside the joint "hip": readers find bones by node name, so a mesh node of that name
    // must not take the joint's place.
    Character a = loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf");
    a.meshes[0].name = "hip";
    QTemporaryDir dir;
    for (const char* ext : {".glb", ".dae", ".fbx"}) {
        const std::string out = dir.filePath(QString("named") + ext).toStdString();
        saveCharacter(a, out);
        const Character b = loadCharacter(out);
        QCOMPARE(b.skeleton.jointCount(), a.skeleton.jointCount());
        QCOMPARE(QString::fromStdString(b.meshes[0].name), QString("hip"));
        const auto pa = poseCharacter(a, 0, a.animations[0].duration / 2);
        const auto pb = poseCharacter(b, b.findAnimation(a.animations[0].name), a.animations[0].duration / 2);
        // Same vertex set (by position for formats that re-join corners): compare the posed bounding boxes.
        Eigen::AlignedBox3d ba, bb;
        for (Eigen::Index v = 0; v < pa[0].rows(); ++v) ba.extend(Eigen::Vector3d(pa[0].row(v).transpose()));
        for (Eigen::Index v = 0; v < pb[0].rows(); ++v) bb.extend(Eigen::Vector3d(pb[0].row(v).transpose()));
        QVERIFY2((ba.min() - bb.min()).norm() + (ba.max() - bb.max()).norm() < 1e-4 * a.bounds().diagonal().norm(), ext);
    }
}

QTEST_GUILESS_MAIN(TestIo)
#include "test_io.moc"
