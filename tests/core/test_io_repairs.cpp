// Tolerant import (issue 14): recoverable defects load with a warning naming the repair; every rigged file of
// Debian's assimp-testmodels that Assimp itself reads loads here; IQM (whose rig Assimp drops) loads rigged.
#include <QtTest>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <random>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/mesh/skinning.h"

using namespace rt;

namespace {

const char* kAssimpModels = "/usr/share/assimp/models";

bool hasWarning(const Character& ch, const QString& part) {
    for (const auto& w : ch.warnings)
        if (QString::fromStdString(w).contains(part)) return true;
    return false;
}

QString allWarnings(const Character& ch) {
    QStringList out;
    for (const auto& w : ch.warnings) out << QString::fromStdString(w);
    return out.join(" | ");
}

/// Skinned bind-pose positions equal the rest positions: the repaired binds are consistent.
double bindPoseError(const Character& ch) {
    double worst = 0;
    const auto skinning = skinningMatrices(ch.skeleton, globalPose(ch.skeleton, bindLocalPose(ch.skeleton)));
    for (const Mesh& m : ch.meshes) {
        if (m.skin.isEmpty()) continue;
        const Eigen::MatrixX3d P = skinMesh(m, skinning);
        worst = std::max(worst, (P - m.V).cwiseAbs().maxCoeff());
    }
    return worst;
}

}  // namespace

class TestIoRepairs : public QObject {
    Q_OBJECT
private slots:
    void riggedTestModelsLoad();
    void keysPastTheClipsEndExtendTheClip();
    void minetestPlayersLoad();
    void skinJointMissingFromHierarchyIsAdded();
    void otherValidationFailuresAreReadAgain();
    void iqmLoadsRigged();
    void mutatedIqmNeverCrashes();
};

void TestIoRepairs::riggedTestModelsLoad() {
    namespace fs = std::filesystem;
    QVERIFY2(fs::is_directory(kAssimpModels), "assimp-testmodels is not installed (scripts/setup-debian.sh)");
    const auto extensions = supportedImportExtensions();
    int rigged = 0;
    QStringList failures;
    for (const auto& entry : fs::recursive_directory_iterator(kAssimpModels)) {
        if (!entry.is_regular_file() || entry.path().string().find("/invalid/") != std::string::npos) continue;
        std::string ext = entry.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
        // Rigged as Assimp itself reads it (no post-processing, no validation).
        Assimp::Importer importer;
        const aiScene* scene = importer.ReadFile(entry.path().string(), 0);
        // Skip what Assimp flags incomplete: skeleton-only motion files (BVH, CSM) and scenes without meshes.
        if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) continue;
        unsigned bones = 0;
        for (unsigned m = 0; m < scene->mNumMeshes; ++m) bones += scene->mMeshes[m]->mNumBones;
        if (bones == 0) continue;
        ++rigged;
        try {
            const Character ch = loadCharacter(entry.path().string());
            if (!ch.isRigged())
                failures << QString::fromStdString(entry.path().string()) + ": loaded without a rig";
            else if (bindPoseError(ch) > 1e-3 * std::max(1.0, ch.bounds().diagonal().norm()))
                failures << QString::fromStdString(entry.path().string()) +
                                ": bind pose does not reproduce the rest shape";
        } catch (const std::exception& e) {
            failures << e.what();
        }
    }
    qInfo("%d rigged test models", rigged);
    QVERIFY2(rigged >= 25, qPrintable(QString::number(rigged)));  // 5.2.5's set has 30
    QVERIFY2(failures.isEmpty(), qPrintable(failures.join("\n")));
}

void TestIoRepairs::keysPastTheClipsEndExtendTheClip() {
    // Declares 10 frames at 10 fps; keys run to frame 12 (what Minetest's players do).
    const std::string path = RT_TEST_DATA_DIR "/rigs/keys_past_end.b3d";
    Assimp::Importer strict;
    QVERIFY(!strict.ReadFile(path, aiProcess_ValidateDataStructure));  // the defect is real
    const Character ch = loadCharacter(path);
    QVERIFY(ch.isRigged());
    QVERIFY(ch.skeleton.find("lower") >= 0 && ch.skeleton.find("upper") >= 0);
    QCOMPARE(ch.animations.size(), size_t(1));
    QVERIFY2(std::abs(ch.animations[0].duration - 1.2) < 1e-9, qPrintable(QString::number(ch.animations[0].duration)));
    QVERIFY2(hasWarning(ch, "repaired: clip") && hasWarning(ch, "extended"), qPrintable(allWarnings(ch)));
    // The keys past the old end are kept: the pose at 1.2 s is the last key's (upper bent by 0.6 rad).
    const auto local = sampleLocalPose(ch.skeleton, ch.animations[0], 1.2);
    const Eigen::Matrix3d r = local[ch.skeleton.find("upper")].block<3, 3>(0, 0);
    QVERIFY2(std::abs(Eigen::AngleAxisd(r).angle() - 0.6) < 1e-4,
             qPrintable(QString::number(Eigen::AngleAxisd(r).angle())));
}

void TestIoRepairs::minetestPlayersLoad() {
    // Debian's minetest-data: the player model (and the devtest copy, and the cart) declare 220 frames and key
    // frame 221; Assimp's validation refused every one.
    namespace fs = std::filesystem;
    const std::string root = "/usr/share/games/minetest/games";
    QVERIFY2(fs::is_directory(root), "minetest-data is not installed (scripts/setup-debian.sh)");
    int rigged = 0;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.path().extension() != ".b3d") continue;
        const Character ch = loadCharacter(entry.path().string());
        if (!ch.isRigged()) continue;
        ++rigged;
        QVERIFY2(hasWarning(ch, "repaired: clip"), qPrintable(allWarnings(ch)));
        QVERIFY(bindPoseError(ch) < 1e-6 * ch.bounds().diagonal().norm());
    }
    QVERIFY2(rigged >= 2, qPrintable(QString::number(rigged)));
    const Character player = loadCharacter(root + "/minetest_game/mods/player_api/models/character.b3d");
    QCOMPARE(player.skeleton.jointCount(), 6);
    QCOMPARE(player.animations.size(), size_t(1));
    QVERIFY(std::abs(player.animations[0].duration - 221.0 / 60.0) < 1e-9);  // frames 0..221 at 60 fps
}

void TestIoRepairs::skinJointMissingFromHierarchyIsAdded() {
    // Assimp's anim_test.x: the skin names joint3 and joint4, which no node carries.
    const Character ch = loadCharacter(std::string(kAssimpModels) + "/X/anim_test.x");
    QVERIFY(ch.isRigged());
    const int root = ch.skeleton.find("joint1");
    QVERIFY(root >= 0);
    for (const char* name : {"joint3", "joint4"}) {
        const int j = ch.skeleton.find(name);
        QVERIFY2(j >= 0, name);
        QCOMPARE(ch.skeleton.joints[j].parent, root);
    }
    QVERIFY2(hasWarning(ch, "'joint3', 'joint4') added under the root joint 'joint1'"), qPrintable(allWarnings(ch)));
    QVERIFY(bindPoseError(ch) < 1e-6 * ch.bounds().diagonal().norm());
    QVERIFY(ch.animations.size() == 1 && ch.animations[0].duration > 0);

    // A Collada file whose skin names a joint that no node has (made from a sample).
    QTemporaryDir dir;
    const QString path = dir.filePath("ghost.dae");
    saveCharacter(loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf"), path.toStdString());
    QFile f(path);
    QVERIFY(f.open(QIODevice::ReadOnly));
    QByteArray text = f.readAll();
    f.close();
    const int arr = text.indexOf("<Name_array");
    QVERIFY(arr > 0);
    int start = text.indexOf('>', arr) + 1;
    while (text[start] == ' ' || text[start] == '\n') ++start;
    text.replace(start, text.indexOf(' ', start) - start, "ghost_joint");
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(text);
    f.close();
    const Character ghost = loadCharacter(path.toStdString());
    QVERIFY(ghost.skeleton.find("ghost_joint") >= 0);
    QVERIFY2(hasWarning(ghost, "'ghost_joint') added under the root joint"), qPrintable(allWarnings(ghost)));
}

void TestIoRepairs::otherValidationFailuresAreReadAgain() {
    // Assimp refuses these in validation (an empty solid; a light without a node); both hold real meshes.
    for (const char* rel : {"/STL/triangle_with_empty_solid.stl", "/OpenGEX/camera.ogex"}) {
        const std::string path = std::string(kAssimpModels) + rel;
        Assimp::Importer strict;
        QVERIFY2(!strict.ReadFile(path, aiProcess_ValidateDataStructure), rel);
        const Character ch = loadCharacter(path);
        QVERIFY(ch.faceCount() > 0);
        QVERIFY2(hasWarning(ch, "repaired: Assimp's validation failed"), qPrintable(allWarnings(ch)));
    }
}

void TestIoRepairs::iqmLoadsRigged() {
    // Assimp 5.2 reads mrfixit.iqm's meshes only; RigTransfer's own reader brings its 75 joints, weights and clip.
    const std::string path = std::string(kAssimpModels) + "/IQM/mrfixit.iqm";
    const Character ch = loadCharacter(path);
    QVERIFY(ch.isRigged());
    QCOMPARE(ch.skeleton.jointCount(), 75);
    QCOMPARE(ch.meshes.size(), size_t(2));
    QCOMPARE(QString::fromStdString(ch.meshes[0].name), QString("Body"));
    QCOMPARE(QString::fromStdString(ch.materials[ch.meshes[0].material].baseColorTexture), QString("Body.jpg"));
    QCOMPARE(QString::fromStdString(ch.materials[ch.meshes[1].material].name), QString("Head.jpg"));
    QCOMPARE(ch.animations.size(), size_t(1));
    QCOMPARE(QString::fromStdString(ch.animations[0].name), QString("idle"));
    QVERIFY(std::abs(ch.animations[0].duration - 100.0 / 24.0) < 1e-9);  // 101 frames at 24 fps
    QVERIFY2(bindPoseError(ch) < 1e-4 * ch.bounds().diagonal().norm(), qPrintable(QString::number(bindPoseError(ch))));
    // The same geometry, vertex order, winding and UVs as Assimp's reader, which turns IQM's Z up to Y up.
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path, 0);
    QVERIFY(scene && scene->mNumMeshes == 2);
    Eigen::Matrix4d root;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) root(r, c) = scene->mRootNode->mTransformation[r][c];
    for (unsigned m = 0; m < 2; ++m) {
        const aiMesh* am = scene->mMeshes[m];
        const Mesh& mine = ch.meshes[m];
        QCOMPARE(mine.vertexCount(), int(am->mNumVertices));
        QCOMPARE(mine.faceCount(), int(am->mNumFaces));
        double worst = 0;
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            const Eigen::Vector4d p =
                root * Eigen::Vector4d(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z, 1);
            worst = std::max(worst, (p.head<3>() - mine.V.row(v).transpose()).norm());
            worst = std::max(worst, std::abs(am->mTextureCoords[0][v].y - mine.UV(v, 1)));
        }
        QVERIFY2(worst < 1e-6, qPrintable(QString::number(worst)));
        for (unsigned f = 0; f < am->mNumFaces; ++f)
            for (int k = 0; k < 3; ++k) QCOMPARE(mine.F(f, k), int(am->mFaces[f].mIndices[k]));
    }
    // The clip moves the character (its middle differs from the bind pose) and stays finite.
    const auto posed = poseCharacter(ch, 0, ch.animations[0].duration / 2);
    double moved = 0;
    for (size_t m = 0; m < posed.size(); ++m) {
        QVERIFY(posed[m].allFinite());
        moved = std::max(moved, (posed[m] - ch.meshes[m].V).rowwise().norm().maxCoeff());
    }
    QVERIFY2(moved > 1e-3 * ch.bounds().diagonal().norm(), qPrintable(QString::number(moved)));
    // A cut file is refused with its name, never read past its end.
    QTemporaryDir dir;
    QFile src(QString::fromStdString(path));
    QVERIFY(src.open(QIODevice::ReadOnly));
    const QByteArray all = src.readAll();
    for (double frac : {0.01, 0.3, 0.7, 0.99}) {
        const QString cut = dir.filePath(QString("cut%1.iqm").arg(frac));
        QFile out(cut);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(all.left(int(all.size() * frac)));
        out.close();
        QVERIFY_THROWS_EXCEPTION(InputError, loadCharacter(cut.toStdString()));
    }
}

void TestIoRepairs::mutatedIqmNeverCrashes() {
    // Seeded byte changes, half of them in the header and its offsets: a rigged character or a refusal naming
    // the file, never a crash or a read past the end (the sanitizer suite runs this too).
    QFile src(QString(kAssimpModels) + "/IQM/mrfixit.iqm");
    QVERIFY(src.open(QIODevice::ReadOnly));
    const QByteArray all = src.readAll();
    QTemporaryDir dir;
    const QString path = dir.filePath("mutated.iqm");
    std::mt19937 rng(14);
    int loaded = 0, refused = 0;
    for (int i = 0; i < 80; ++i) {
        QByteArray m = all;
        for (int n = 1 + static_cast<int>(rng() % 12); n > 0; --n) {
            const int pos = static_cast<int>(rng() % 2 ? rng() % 124 : rng() % static_cast<unsigned>(m.size()));
            m[pos] = static_cast<char>(rng());
        }
        QFile out(path);
        QVERIFY(out.open(QIODevice::WriteOnly | QIODevice::Truncate));
        out.write(m);
        out.close();
        try {
            const Character ch = loadCharacter(path.toStdString());
            QVERIFY(ch.faceCount() > 0);
            ++loaded;
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("mutated.iqm"), e.what());
            ++refused;
        }
    }
    qInfo("mutated IQM: %d loaded, %d refused", loaded, refused);
    QVERIFY(loaded > 0 && refused > 0);
}

QTEST_GUILESS_MAIN(TestIoRepairs)
#include "test_io_repairs.moc"
