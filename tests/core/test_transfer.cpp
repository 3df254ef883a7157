// Skeleton, skin and animation transfer end to end: known shapes, the samples with the committed marker
// files, and generated targets with known answers (re-posed / proportion-changed by their own rig).
#include <QTemporaryDir>
#include <QtTest>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/project/project.h"
#include "core/rig/animation_transfer.h"
#include "core/correspondence/rigid_fit.h"
#include "core/rig/joint_placement.h"
#include "core/evaluation/rig_evaluation.h"
#include "core/mesh/character_transform.h"
#include "core/mesh/skinning.h"
#include "core/rig/bone_frames.h"
#include "core/evaluation/target_maker.h"
#include "tests/support/sample_pair.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

/// Markers between two characters picked by position: source vertex i, target vertex nearest to
/// `map(source position)`.
MarkerSet markersByPosition(const TriMesh& src, const TriMesh& dst, const std::vector<int>& srcVertices, double scale) {
    MarkerSet m;
    for (int v : srcVertices) {
        const Eigen::Vector3d want = scale * Eigen::Vector3d(src.V.row(v));
        int best = 0;
        for (int u = 1; u < dst.vertexCount(); ++u)
            if ((dst.V.row(u).transpose() - want).norm() < (dst.V.row(best).transpose() - want).norm()) best = u;
        m.pairs.push_back({v, best, src.V.row(v).transpose(), dst.V.row(best).transpose()});
    }
    return m;
}

Character staticOf(const Character& ch) {
    Character out = test::staticCopy(ch);
    out.sourcePath = ch.sourcePath;
    return out;
}

using test::loadSamplePair;
using test::SamplePair;

/// A joint's bind position, far away if the character has no such joint.
Eigen::Vector3d jointAt(const Character& c, const std::string& joint) {
    const int j = c.skeleton.find(joint);
    return j >= 0 ? Eigen::Vector3d(c.skeleton.joints[j].globalBind.block<3, 1>(0, 3)) : Eigen::Vector3d::Constant(1e9);
}

struct PairScore {
    RigEvaluation method, baseline;
};

PairScore scorePair(const Character& source, const Character& target, const Character& reference, const MarkerSet& m) {
    PairScore s;
    TransferParams p;
    s.method = evaluateRig(transferRig(source, target, m, p).character, reference);
    p.baseline = true;
    s.baseline = evaluateRig(transferRig(source, target, m, p).character, reference);
    return s;
}

QString describe(const char* name, const PairScore& s) {
    return QString("%1: method joint %2% weightL1 %3 deform %4%/%5% | baseline joint %6% weightL1 %7 deform %8%/%9%")
        .arg(name)
        .arg(s.method.jointMean, 0, 'f', 3)
        .arg(s.method.weightL1, 0, 'f', 3)
        .arg(s.method.deformMean, 0, 'f', 3)
        .arg(s.method.deformMax, 0, 'f', 2)
        .arg(s.baseline.jointMean, 0, 'f', 3)
        .arg(s.baseline.weightL1, 0, 'f', 3)
        .arg(s.baseline.deformMean, 0, 'f', 3)
        .arg(s.baseline.deformMax, 0, 'f', 2);
}

}  // namespace

class TestTransfer : public QObject {
    Q_OBJECT
private slots:
    void cylinderLandsOnKnownJointsAndWeights_data();
    void cylinderLandsOnKnownJointsAndWeights();
    void identityTransferIsExact();
    void inpaintingFillsUntrustedRegionSmoothly();
    void isolatedMatchIsInpainted();
    void hemBelowTheKneeFollowsTheShin();
    void targetInOtherAxesGetsTheTurnedRig_data();
    void targetInOtherAxesGetsTheTurnedRig();
    void targetTurnedAboutTheVerticalPlaysTheSame_data();
    void targetTurnedAboutTheVerticalPlaysTheSame();
    void inpaintingPullDoesNotGrowWithResolution();
    void limitsInfluencesAndHandlesComponents();
    void animationTranslationsFollowBoneLengths();
    void samplesScoreAndBeatBaseline_data();
    void samplesScoreAndBeatBaseline();
    void rescaledBonesStretchTheirGeometry();
    void generatedTargetsScore_data();
    void generatedTargetsScore();
    void trimmedAlignmentFindsCoincidentBodies();
    void weightsReadOffTheTighterFit();
    void markersPlaceHiddenKnees();
    void hiddenKneesStayInLineWithTheLeg();
    void placedJointsMoveAloneAndKeepTheRestShape();
    void mirrorsWeightsOnSymmetricTargets();
    void everyClipPlays();
    void exportReimportGivesSameResult_data();
    void exportReimportGivesSameResult();
    void progressAndCancel();
    void givenCorrespondenceIsUsed();
    void rejectsBadInput();
    void nearestCopyKeepsTheSkeletonUnderASimilarity();
    void splitCharacterDuplicatesTheSeam();
    void symmetrisedRigShowsTheArtistsAsymmetry();
};

void TestTransfer::cylinderLandsOnKnownJointsAndWeights_data() {
    QTest::addColumn<bool>("fitted");
    QTest::newRow("fitted correspondence") << true;
    QTest::newRow("closest-point correspondence") << false;
}

void TestTransfer::cylinderLandsOnKnownJointsAndWeights() {
    QFETCH(bool, fitted);
    // Source: two-bone cylinder of length 2 (16 segments, 12 rings). Target: re-triangulated (23 segments,
    // 17 rings) and scaled ×1.5. Known answer: joints at (0,0,0) and (0,1.5,0); tip weight ramps over
    // y/length in [0.35, 0.65].
    const Character src = test::twoBoneCylinder(16, 12, 2.0);
    const double s = 1.5;
    Character dst;
    {
        const TriMesh tm = test::cylinder(0.25 * s, 2.0 * s, 23, 17);
        Mesh m;
        m.name = "target";
        m.V = tm.V;
        m.F = tm.F;
        dst.meshes.push_back(m);
        dst.sourcePath = "scaled_cylinder";
    }
    const WeldedSurface ws = weldSurface(src), wt = weldSurface(dst);
    const MarkerSet markers = markersByPosition(ws.mesh, wt.mesh, {0, 4, 8, 12, 16 * 3 + 2, 16 * 3 + 10, 16 * 6, 16 * 6 + 4, 16 * 6 + 8, 16 * 9 + 2, 16 * 9 + 10, 16 * 12, 16 * 12 + 4, 16 * 12 + 10,
                                                                   ws.mesh.vertexCount() - 2, ws.mesh.vertexCount() - 1},
                                                s);
    TransferParams p;
    p.correspondence = fitted ? CorrespondenceMethod::Fitted : CorrespondenceMethod::ClosestPoint;
    const TransferResult r = transferRig(src, dst, markers, p);
    const Skeleton& sk = r.character.skeleton;
    QCOMPARE(sk.jointCount(), 2);
    QCOMPARE(QString::fromStdString(sk.joints[1].name), QString("tip"));
    QCOMPARE(sk.joints[1].parent, 0);
    const double diag = boundingBoxDiagonal(dst.meshes[0].V);
    const Eigen::Vector3d root = sk.joints[0].globalBind.block<3, 1>(0, 3), tip = sk.joints[1].globalBind.block<3, 1>(0, 3);
    QVERIFY2(root.norm() < 0.01 * diag, qPrintable(QString("root at %1 %2 %3").arg(root.x()).arg(root.y()).arg(root.z())));
    QVERIFY2((tip - Eigen::Vector3d(0, s, 0)).norm() < 0.01 * diag,
             qPrintable(QString("tip at %1 %2 %3").arg(tip.x()).arg(tip.y()).arg(tip.z())));
    // The child stays along the parent's bone axis: its local translation is parallel to the source's.
    const Eigen::Vector3d localSrc = src.skeleton.joints[1].localBind.block<3, 1>(0, 3).normalized();
    const Eigen::Vector3d localDst = sk.joints[1].localBind.block<3, 1>(0, 3).normalized();
    QVERIFY(localSrc.dot(localDst) > std::cos(0.5 * M_PI / 180));
    // Weights.
    const Mesh& m = r.character.meshes[0];
    double sum = 0, worst = 0;
    for (int v = 0; v < m.vertexCount(); ++v) {
        const double y = m.V(v, 1) / (2.0 * s);
        const double expected = std::clamp((y - 0.35) / 0.3, 0.0, 1.0);
        double got = 0;
        for (const Influence& w : m.skin.weights[v]) got += w.joint == 1 ? w.weight : 0.0;
        sum += std::abs(got - expected);
        worst = std::max(worst, std::abs(got - expected));
    }
    QVERIFY2(sum / m.vertexCount() < 0.03 && worst < 0.2,
             qPrintable(QString("tip weight error mean %1 max %2").arg(sum / m.vertexCount()).arg(worst)));
    // Bind pose reproduces the rest shape exactly; the bend clip turns the top about the transferred tip.
    const auto bind = poseCharacter(r.character, -1, 0.0);
    QVERIFY((bind[0] - m.V).cwiseAbs().maxCoeff() < 1e-9 * diag);
    const auto bent = poseCharacter(r.character, 0, 1.0);
    int checked = 0;
    for (int v = 0; v < m.vertexCount(); ++v) {
        if (m.V(v, 1) < 1.45 * s) continue;
        const Eigen::Vector3d rel = m.V.row(v).transpose() - tip;
        const Eigen::Vector3d expected = tip + Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * rel;
        QVERIFY2((bent[0].row(v).transpose() - expected).norm() < 0.02 * diag, qPrintable(QString("vertex %1").arg(v)));
        ++checked;
    }
    QVERIFY(checked > 20);
}

void TestTransfer::identityTransferIsExact() {
    // m_naked onto its own static OBJ: joints, weights and every clip must come back unchanged.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/m_naked.obj");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_m_naked.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    const TransferResult r = transferRig(src, dst, markers);
    const RigEvaluation e = evaluateRig(r.character, src);
    QVERIFY2(e.jointMax < 1e-3 && e.weightL1 < 1e-3 && e.deformMax < 1e-3,
             qPrintable(QString("joint %1 weights %2 deform %3").arg(e.jointMax).arg(e.weightL1).arg(e.deformMax)));
    QCOMPARE(e.clips, 4);
    QCOMPARE(r.inpaintedVertices, 0);
}

void TestTransfer::isolatedMatchIsInpainted() {
    // m_naked's own surface as the target, each vertex matched to itself, except one fingertip vertex matched
    // onto a thigh face nearby (as a marker pulling the fit across the gap between hand and thigh did with
    // markers 1 % off: 42 % of the diagonal at that vertex). The thigh's weights share no joint with the
    // finger's neighbours: the match is dropped and the vertex inpainted from them.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const WeldedSurface ws = weldSurface(src);
    const std::vector<std::vector<Influence>> w = weldedWeights(src, ws);
    const TriMesh& mesh = ws.mesh;
    CorrespondenceResult corr;
    corr.alignment.setIdentity();
    corr.targetToSource.resize(mesh.vertexCount());
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) corr.targetToSource[mesh.F(f, k)] = {f, Eigen::Vector3d::Unit(k)};
    const auto dominant = [&](int v) {
        int best = -1;
        double most = 0;
        for (const Influence& i : w[v])
            if (i.weight > most) most = i.weight, best = i.joint;
        return best;
    };
    const int fingertip = src.skeleton.find("fingertip_L"), thigh = src.skeleton.find("thigh_L");
    int v = -1, face = -1;
    for (int u = 0; u < mesh.vertexCount() && v < 0; ++u)
        if (dominant(u) == fingertip) v = u;
    double nearest = 1e300;
    for (int f = 0; f < mesh.faceCount(); ++f)
        if (dominant(mesh.F(f, 0)) == thigh && dominant(mesh.F(f, 1)) == thigh && dominant(mesh.F(f, 2)) == thigh) {
            const double d = (mesh.V.row(mesh.F(f, 0)) - mesh.V.row(v)).norm();
            if (d < nearest) nearest = d, face = f;
        }
    QVERIFY(v >= 0 && face >= 0);
    corr.targetToSource[v] = {face, Eigen::Vector3d(1, 1, 1) / 3};
    SkinTransferParams params;
    params.maxDistance = 1.0;  // the wrong match passes the distance and angle tests: only its neighbours tell
    params.maxNormalAngle = 180.0;
    const SkinTransferResult r = transferSkin(mesh, w, mesh, corr, params);
    QCOMPARE(r.inpainted, 1);
    double toThigh = 0, toHand = 0;
    const std::vector<int> hand = {fingertip, src.skeleton.find("finger_L"), src.skeleton.find("hand_L")};
    for (const Influence& i : r.weights[v]) {
        toThigh += i.joint == thigh ? i.weight : 0.0;
        toHand += std::count(hand.begin(), hand.end(), i.joint) ? i.weight : 0.0;
    }
    qInfo("fingertip vertex %d: thigh weight %.3f, hand chain %.3f", v, toThigh, toHand);
    QCOMPARE(toThigh, 0.0);
    QVERIFY(toHand > 0.95);  // the rest on the forearm, from its neighbours
    // Without the wrong match nothing is dropped.
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k)
            if (mesh.F(f, k) == v) corr.targetToSource[v] = {f, Eigen::Vector3d::Unit(k)};
    QCOMPARE(transferSkin(mesh, w, mesh, corr, params).inpainted, 0);
}

void TestTransfer::inpaintingPullDoesNotGrowWithResolution() {
    // Issue 13: a flat strip onto itself (every match exact and agreeing); the middle (0.25 < x < 0.75) is
    // declared untrusted (residual over the threshold), so it is inpainted between joint 0 on the left and
    // joint 1 on the right, with the pull towards its own matches, which all say joint 0 (the source's step
    // is at x = 0.75). Joint 1 then reaches into the middle over the pull's screening length, which must not
    // shrink with the edges: the strip at 40 and at 160 cells along x gives about the same weight at x = 0.7.
    // (A pull relative to each vertex's Laplacian degree screened over half an edge: 4x shorter at 160.)
    const auto solve = [](int nx) {
        const int ny = nx / 4;
        TriMesh m;
        m.V.resize((nx + 1) * (ny + 1), 3);
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) m.V.row(j * (nx + 1) + i) = Eigen::RowVector3d(double(i) / nx, 0.25 * j / ny, 0.0);
        m.F.resize(2 * nx * ny, 3);
        int f = 0;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
                m.F.row(f++) = Eigen::RowVector3i(a, b, d);
                m.F.row(f++) = Eigen::RowVector3i(a, d, c);
            }
        std::vector<std::vector<Influence>> w(m.vertexCount());
        CorrespondenceResult corr;
        corr.targetToSource.resize(m.vertexCount());
        corr.targetResidual.assign(m.vertexCount(), 0.0);
        for (int v = 0; v < m.vertexCount(); ++v) {
            const double x = m.V(v, 0);
            w[v] = {{x < 0.75 - 1e-9 ? 0 : 1, 1.0}};
            if (x > 0.25 + 1e-9 && x < 0.75 - 1e-9) corr.targetResidual[v] = 0.1;
        }
        for (int f2 = 0; f2 < m.faceCount(); ++f2)
            for (int k = 0; k < 3; ++k) corr.targetToSource[m.F(f2, k)] = {f2, Eigen::Vector3d::Unit(k)};
        SkinTransferParams params;
        params.smoothingIterations = 0;  // the inpainting alone
        params.sharpenPower = 1.0;
        const SkinTransferResult r = transferSkin(m, w, m, corr, params);
        // Joint 1's weight at x = 0.7 (a vertex column of both strips), mean over the strip's width.
        double sum = 0;
        int count = 0;
        for (int v = 0; v < m.vertexCount(); ++v)
            if (std::abs(m.V(v, 0) - 0.7) < 1e-9) {
                for (const Influence& i : r.weights[v]) sum += i.joint == 1 ? i.weight : 0.0;
                ++count;
            }
        return std::make_pair(r.inpainted, sum / count);
    };
    const auto [coarseInpainted, coarse] = solve(40);
    const auto [fineInpainted, fine] = solve(160);
    qInfo("joint 1 at x = 0.7: %.4f (40 cells, %d inpainted), %.4f (160 cells, %d inpainted)", coarse, coarseInpainted,
          fine, fineInpainted);
    QVERIFY(coarseInpainted > 0 && fineInpainted > 10 * coarseInpainted);
    QVERIFY(coarse > 0.01 && fine > 0.01);  // joint 1 reaches in: the inpainting blends, not a copy of the matches
    QVERIFY2(std::abs(fine - coarse) < 0.3 * coarse, "the pull's reach changed with the resolution");
}

void TestTransfer::inpaintingFillsUntrustedRegionSmoothly() {
    // A cylinder whose middle bulges outward (a "skirt"): matches there are beyond the distance threshold,
    // so the middle is inpainted. Inpainted weights must stay in [0,1], sum to 1 and be monotone along y
    // (the Laplacian's maximum principle between the constrained ends).
    const Character src = test::twoBoneCylinder(16, 12, 2.0);
    Character dst;
    TriMesh tm = test::cylinder(0.25, 2.0, 20, 20);
    for (int v = 0; v < tm.vertexCount(); ++v) {
        const double y = tm.V(v, 1);
        const double bulge = 1.0 + 0.8 * std::exp(-std::pow((y - 1.0) / 0.25, 2));
        tm.V(v, 0) *= bulge;
        tm.V(v, 2) *= bulge;
    }
    Mesh m;
    m.V = tm.V;
    m.F = tm.F;
    dst.meshes.push_back(m);
    const WeldedSurface ws = weldSurface(src), wt = weldSurface(dst);
    const MarkerSet markers = markersByPosition(ws.mesh, wt.mesh, {0, 4, 8, 16 * 12, 16 * 12 + 4, 16 * 12 + 8}, 1.0);
    TransferParams p;
    p.correspondence = CorrespondenceMethod::ClosestPoint;
    p.skin.maxDistance = 0.02;
    p.skin.matchPull = 0.0;
    const TransferResult r = transferRig(src, dst, markers, p);
    QVERIFY2(r.inpaintedVertices > 40, qPrintable(QString("inpainted %1").arg(r.inpaintedVertices)));
    const Mesh& out = r.character.meshes[0];
    std::vector<std::pair<double, double>> tipByY;
    for (int v = 0; v < out.vertexCount(); ++v) {
        double sum = 0, tip = 0;
        for (const Influence& w : out.skin.weights[v]) {
            QVERIFY(w.weight >= 0 && w.weight <= 1 + 1e-12);
            sum += w.weight;
            if (w.joint == 1) tip += w.weight;
        }
        QVERIFY(std::abs(sum - 1) < 1e-9);
        tipByY.emplace_back(out.V(v, 1), tip);
    }
    std::sort(tipByY.begin(), tipByY.end());
    // Monotone up to ring-to-ring noise.
    for (size_t i = 1; i < tipByY.size(); ++i) QVERIFY(tipByY[i].second >= tipByY[i - 1].second - 0.05);
    QVERIFY(tipByY.front().second < 0.01 && tipByY.back().second > 0.99);
}

void TestTransfer::limitsInfluencesAndHandlesComponents() {
    // m_naked onto a target made of f_dress plus a far-away detached sphere (no match reaches it).
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    Character dst = loadCharacter(kSamples + "/f_dress.obj");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    Mesh sphere;
    const TriMesh ico = test::icosphere(0.1, 2);
    sphere.V = ico.V.rowwise() + Eigen::RowVector3d(3.0, 1.0, 0.0);
    sphere.F = ico.F;
    dst.meshes.push_back(sphere);
    for (int n : {1, 2, 4, 8}) {
        TransferParams p;
        p.skin.maxInfluences = n;
        const TransferResult r = transferRig(src, dst, markers, p);
        QVERIFY(r.unreachedVertices >= sphere.vertexCount());
        for (const Mesh& m : r.character.meshes) {
            QVERIFY(m.skin.maxInfluenceCount() <= n);
            for (const auto& list : m.skin.weights) {
                QVERIFY(!list.empty());
                double sum = 0;
                for (const Influence& w : list) sum += w.weight;
                QVERIFY(std::abs(sum - 1) < 1e-9);
            }
        }
        bool warned = false;
        for (const auto& w : r.warnings) warned = warned || w.find("no trusted match") != std::string::npos;
        QVERIFY(warned);
    }
    TransferParams bad;
    bad.skin.maxInfluences = 9;
    QVERIFY_THROWS_EXCEPTION(rt::InputError, transferRig(src, dst, markers, bad));
}

void TestTransfer::animationTranslationsFollowBoneLengths() {
    Skeleton a;
    a.joints.resize(2);
    a.joints[0].name = "root";
    a.joints[1].name = "child";
    a.joints[1].parent = 0;
    a.joints[0].localBind(1, 3) = 1.0;
    a.joints[1].localBind(1, 3) = 0.5;
    a.updateGlobalsFromLocals();
    Skeleton b = a;
    b.joints[0].localBind(1, 3) = 2.0;
    b.joints[1].localBind(1, 3) = 1.0;
    b.updateGlobalsFromLocals();
    Animation clip;
    clip.name = "hop";
    JointTrack root{0}, child{1};
    root.translation = {{0.0, Eigen::Vector3d(0, 1.0, 0)}, {1.0, Eigen::Vector3d(0.3, 1.2, 0)}};
    root.rotation = {{0.0, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))}};
    child.translation = {{0.0, Eigen::Vector3d(0, 0.5, 0)}};
    clip.tracks = {root, child};
    const auto out = transferAnimations(a, b, {clip}, 1.5);
    QCOMPARE(out.size(), size_t(1));
    const auto& r = out[0].tracks[0];
    QVERIFY((r.translation[0].value - Eigen::Vector3d(0, 2.0, 0)).norm() < 1e-12);
    QVERIFY((r.translation[1].value - Eigen::Vector3d(0.45, 2.3, 0)).norm() < 1e-12);  // offset ×1.5 (legs)
    QVERIFY(r.rotation[0].value.isApprox(root.rotation[0].value));
    QVERIFY((out[0].tracks[1].translation[0].value - Eigen::Vector3d(0, 1.0, 0)).norm() < 1e-12);
}

void TestTransfer::samplesScoreAndBeatBaseline_data() {
    QTest::addColumn<QString>("name");
    QTest::newRow("m_naked -> f_dress") << "f_dress";
    QTest::newRow("m_naked -> m_robe") << "m_robe";
}

void TestTransfer::samplesScoreAndBeatBaseline() {
    QFETCH(QString, name);
    const std::string n = name.toStdString();
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/" + n + ".obj");
    const Character ref = loadCharacter(kSamples + "/" + n + ".gltf");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_" + n + ".json", weldSurface(src).mesh, weldSurface(dst).mesh);
    const PairScore s = scorePair(src, dst, ref, markers);
    qInfo("%s", qPrintable(describe(n.c_str(), s)));
    // The weight error by region adds up to the weight error, over every reference vertex.
    double regions = 0;
    int counted = 0;
    for (const auto& r : s.method.weightL1ByJoint) regions += r.l1Sum, counted += r.vertices;
    QCOMPARE(counted, s.method.matchedVertices);
    QVERIFY(std::abs(regions / s.method.matchedVertices - s.method.weightL1) < 1e-9);
    // Issue 4's targets (measured in docs/quality.md: f_dress 0.375 % / 8.3 %, L1 0.199; m_robe 0.276 % / 13.0 %, L1 0.128).
    QVERIFY(s.method.deformMean <= 0.4);
    QVERIFY(s.method.deformMax <= 15.0);
    QVERIFY(s.method.weightL1 <= (n == "m_robe" ? 0.15 : 0.2));
    QVERIFY(s.method.jointMean <= 0.5);
    // Against the closest-point baseline: clearly better on the worst vertex (the skirt), the mean and the weights.
    QVERIFY(s.method.deformMax < 0.4 * s.baseline.deformMax);
    QVERIFY(s.method.deformMean < s.baseline.deformMean);
    QVERIFY(s.method.weightL1 < s.baseline.weightL1);
}

void TestTransfer::rescaledBonesStretchTheirGeometry() {
    // Known answer: a vertex bound only to the thigh moves by the stretch along the thigh (about the hip,
    // factor 1.2); one bound only to the shin moves rigidly with the knee; the bind pose of the new rig
    // reproduces the moved mesh.
    const Character c = loadCharacter(kSamples + "/m_naked.gltf");
    const Character r = rescaleBones(c, {{"leg_L", 1.2}});
    const Skeleton& sk = c.skeleton;
    const int thigh = sk.find("thigh_L"), knee = sk.find("leg_L");
    QVERIFY(thigh >= 0 && knee >= 0 && sk.joints[knee].parent == thigh);
    const Eigen::Vector3d hip = sk.joints[thigh].globalBind.block<3, 1>(0, 3);
    const Eigen::Vector3d k0 = sk.joints[knee].globalBind.block<3, 1>(0, 3);
    const Eigen::Vector3d k1 = r.skeleton.joints[knee].globalBind.block<3, 1>(0, 3);
    QVERIFY(((k1 - hip) - 1.2 * (k0 - hip)).norm() < 1e-9);
    const Eigen::Vector3d u = (k0 - hip).normalized();
    int onThigh = 0, onShin = 0;
    const Mesh& m0 = c.meshes[0];
    const Mesh& m1 = r.meshes[0];
    for (int v = 0; v < m0.vertexCount(); ++v) {
        const auto& w = m0.skin.weights[v];
        if (w.size() != 1 || w[0].weight < 1 - 1e-9) continue;
        const Eigen::Vector3d p0 = m0.V.row(v).transpose(), p1 = m1.V.row(v).transpose();
        if (w[0].joint == thigh) {
            const Eigen::Vector3d d = p0 - hip;
            const Eigen::Vector3d want = hip + d + 0.2 * u.dot(d) * u;
            QVERIFY2((p1 - want).norm() < 1e-6, "thigh vertex stretched along the bone");
            ++onThigh;
        } else if (w[0].joint == sk.find("foot_L") || w[0].joint == knee) {
            QVERIFY2(((p1 - p0) - (k1 - k0)).norm() < 1e-6, "shin vertex moved with the knee");
            ++onShin;
        }
    }
    qInfo("%d thigh-only and %d shin-only vertices checked", onThigh, onShin);
    QVERIFY(onThigh >= 5 && onShin >= 5);
    // The rebound joints keep their orientation and scale (the stretch is in the mesh, not the rig) and
    // the bind pose gives the moved mesh.
    Matrix4dList bindGlobal;
    for (int j = 0; j < r.skeleton.jointCount(); ++j) {
        bindGlobal.push_back(r.skeleton.joints[j].globalBind);
        QVERIFY((r.skeleton.joints[j].globalBind.block<3, 3>(0, 0) - sk.joints[j].globalBind.block<3, 3>(0, 0)).norm() < 1e-9);
    }
    QVERIFY((skinMesh(m1, skinningMatrices(r.skeleton, bindGlobal)) - m1.V).cwiseAbs().maxCoeff() < 1e-9);
}

void TestTransfer::generatedTargetsScore_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<bool>("reposed");
    QTest::addColumn<double>("maxMean");
    QTest::addColumn<double>("maxJoint");
    for (const char* n : {"m_naked", "f_dress", "m_robe"}) {
        // Issue 4's targets: re-posed mean ≤ 1.5 %, proportions ≤ 0.8 %, joints ≤ 1.5 % (measured in
        // docs/quality.md: re-posed 0.27 / 1.40 / 0.65 %, proportions 0.54 / 0.75 / 0.59 %; under the dress
        // and the robe the knees follow the markers, SkeletonTransferParams::markerPull).
        QTest::newRow(qPrintable(QString(n) + " re-posed")) << QString(n) << true << (QString(n) == "m_naked" ? 0.35 : 1.5) << 1.2;
        QTest::newRow(qPrintable(QString(n) + " proportions")) << QString(n) << false << 0.8 << 1.0;
    }
}

void TestTransfer::generatedTargetsScore() {
    QFETCH(QString, name);
    QFETCH(bool, reposed);
    QFETCH(double, maxMean);
    QFETCH(double, maxJoint);
    const std::string n = name.toStdString();
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character artist = loadCharacter(kSamples + "/" + n + ".gltf");
    const Character ref = reposed ? reposeCharacter(artist, standardReposeTurns()) : rescaleBones(artist, standardBoneFactors());
    const Character dst = staticOf(ref);
    const WeldedSurface wa = weldSurface(artist), wr = weldSurface(dst);
    QCOMPARE(wa.mesh.vertexCount(), wr.mesh.vertexCount());  // moved, not re-welded
    const MarkerSet markers =
        moveMarkerTargets(loadMarkers(kMarkers + "/m_naked_to_" + n + ".json", weldSurface(src).mesh, wa.mesh), wr.mesh);
    // The known answer moved: the reference skeleton differs from the artist's.
    const RigEvaluation moved = evaluateRig(artist, ref);
    QVERIFY(moved.jointMax > 2.0);
    const PairScore s = scorePair(src, dst, ref, markers);
    qInfo("%s", qPrintable(describe(qPrintable(QString(n.c_str()) + (reposed ? " re-posed" : " proportions")), s)));
    QVERIFY(s.method.deformMean <= maxMean);
    QVERIFY(s.method.jointMean <= maxJoint);
    QVERIFY(s.method.deformMean < s.baseline.deformMean);
    QVERIFY(s.method.deformMax < s.baseline.deformMax);
}

void TestTransfer::trimmedAlignmentFindsCoincidentBodies() {
    // m_robe shares most of m_naked's body vertices exactly (same frame): the right similarity is the identity.
    // The trimmed point-to-plane refinement finds it from the biased marker similarity (scale 1.014, 0.9°).
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/m_robe.obj");
    const Character ref = loadCharacter(kSamples + "/m_robe.gltf");
    const TriMesh s = weldSurface(src).mesh, t = weldSurface(dst).mesh;
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_m_robe.json", s, t);
    const Eigen::Matrix4d start = markerSimilarity(s, t, markers);
    AlignmentRefinement tight;
    tight.rounds = 20;
    tight.minKeepDistance = 0.001;
    tight.bothDirections = true;
    tight.pointToPlane = true;
    const Eigen::Matrix4d A = refineAlignment(s, t, start, tight);
    const double scale = std::cbrt(A.block<3, 3>(0, 0).determinant());
    const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(A.block<3, 3>(0, 0) / scale)).angle() * 180 / M_PI;
    const double diag = boundingBoxDiagonal(t.V);
    qInfo("trimmed ICP: scale %.5f, rotation %.4f deg, translation %.5f diag", scale, angle, A.col(3).head<3>().norm() / diag);
    QVERIFY(std::abs(scale - 1) < 1e-3);
    QVERIFY(angle < 0.05);
    const double offset = A.block<3, 1>(0, 3).norm();
    QVERIFY(offset < 1e-3 * diag);
    const double before = surfaceOverlap(s, t, start, 0.0025), after = surfaceOverlap(s, t, A, 0.0025);
    QVERIFY(after > before + 0.1);
    // In the pipeline (by default, the overlap grew from ~0.30 to ~0.50): the coincident body then copies the
    // source's weights; the skeleton keeps the first refinement, so its joints do not move.
    // With the skin read off the skeleton's fit, the gain is large; the skin's own, tighter fit
    // (weightsReadOffTheTighterFit) already closes most of it, and the trimmed alignment must not undo that.
    TransferParams p;
    p.skinStiffnessEnd = 0;
    const RigEvaluation e = evaluateRig(transferRig(src, dst, markers, p).character, ref);
    p.tightAlignment.rounds = 0;
    const RigEvaluation off = evaluateRig(transferRig(src, dst, markers, p).character, ref);
    qInfo("m_robe weight L1 %.4f with the trimmed alignment, %.4f without; deform %.3f / %.3f%%", e.weightL1, off.weightL1,
          e.deformMean, off.deformMean);
    QVERIFY(e.weightL1 <= 0.17);
    QVERIFY(e.weightL1 < off.weightL1 - 0.03);
    QVERIFY(std::abs(e.jointMean - off.jointMean) < 1e-9);
    TransferParams d;
    const RigEvaluation both = evaluateRig(transferRig(src, dst, markers, d).character, ref);
    d.tightAlignment.rounds = 0;
    const RigEvaluation skinFitOnly = evaluateRig(transferRig(src, dst, markers, d).character, ref);
    qInfo("with the skin's own fit: %.4f with the trimmed alignment, %.4f without", both.weightL1, skinFitOnly.weightL1);
    QVERIFY(both.weightL1 <= skinFitOnly.weightL1);
}

void TestTransfer::mirrorsWeightsOnSymmetricTargets() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/f_dress.obj");
    const WeldedSurface wd = weldSurface(dst);
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(src).mesh, wd.mesh);
    TransferParams p;
    p.skin.maxInfluences = 8;  // (with 4, a tie between left and right may lose one of the pair)
    const TransferResult r = transferRig(src, dst, markers, p);
    const Skeleton& sk = r.character.skeleton;
    const WeightSymmetry sym = findWeightSymmetry(wd.mesh, sk);
    QVERIFY(!sym.isEmpty());
    int mirrored = 0, onPlane = 0;
    for (int v = 0; v < wd.mesh.vertexCount(); ++v) {
        mirrored += sym.vertexMirror[v] >= 0;
        onPlane += sym.vertexMirror[v] == v;
    }
    qInfo("f_dress: %d of %d vertices mirrored, %d on the plane", mirrored, wd.mesh.vertexCount(), onPlane);
    QVERIFY(mirrored >= 0.9 * wd.mesh.vertexCount());
    QVERIFY(onPlane > 10);
    QCOMPARE(sym.jointMirror[sk.find("thigh_L")], sk.find("thigh_R"));
    QCOMPARE(sym.jointMirror[sk.find("spine")], sk.find("spine"));
    // Inpainted vertices on the plane (the skirt's centre line) weigh left and right legs equally.
    const auto w = weldedWeights(r.character, wd);
    int checked = 0;
    for (int v = 0; v < wd.mesh.vertexCount(); ++v) {
        if (sym.vertexMirror[v] != v || r.reliability[v] > 0) continue;
        double left = 0, right = 0;
        for (const Influence& inf : w[v]) {
            const std::string& n = sk.joints[inf.joint].name;
            if (n == "thigh_L" || n == "leg_L") left += inf.weight;
            if (n == "thigh_R" || n == "leg_R") right += inf.weight;
        }
        QVERIFY2(std::abs(left - right) < 1e-6, qPrintable(QString("vertex %1: %2 vs %3").arg(v).arg(left).arg(right)));
        ++checked;
    }
    QVERIFY(checked > 3);
    // A target made asymmetric (one side pushed out) is left alone.
    TriMesh bent = wd.mesh;
    for (int v = 0; v < bent.vertexCount(); ++v)
        if (bent.V(v, 0) > 0.05) bent.V(v, 2) += 0.1;
    QVERIFY(findWeightSymmetry(bent, sk).isEmpty());
}

void TestTransfer::everyClipPlays() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    for (const char* n : {"f_dress", "m_robe"}) {
        const Character dst = loadCharacter(kSamples + "/" + std::string(n) + ".obj");
        const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_" + std::string(n) + ".json", weldSurface(src).mesh,
                                              weldSurface(dst).mesh);
        const Character ch = transferRig(src, dst, markers).character;
        QCOMPARE(ch.animations.size(), src.animations.size());
        const double diag = ch.bounds().diagonal().norm();
        const Eigen::Vector3d centre = ch.bounds().center();
        for (int c = 0; c < static_cast<int>(ch.animations.size()); ++c) {
            QCOMPARE(ch.animations[c].name, src.animations[c].name);
            for (double t = 0; t <= ch.animations[c].duration + 1e-9; t += 1.0 / 30) {
                for (const auto& P : poseCharacter(ch, c, t)) {
                    QVERIFY(P.allFinite());
                    const double far = (P.rowwise() - centre.transpose()).rowwise().norm().maxCoeff();
                    QVERIFY2(far < 1.5 * diag, qPrintable(QString("%1 clip %2 t %3: %4").arg(n).arg(c).arg(t).arg(far)));
                }
            }
        }
    }
}

void TestTransfer::exportReimportGivesSameResult_data() {
    QTest::addColumn<QString>("ext");
    QTest::newRow("glb") << ".glb";
    QTest::newRow("dae") << ".dae";
}

void TestTransfer::exportReimportGivesSameResult() {
    QFETCH(QString, ext);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    TransferJob job;
    job.source = kSamples + "/m_naked.gltf";
    job.target = kSamples + "/f_dress.obj";
    job.markers = kMarkers + "/m_naked_to_f_dress.json";
    job.output = dir.filePath("f_dress" + ext).toStdString();
    const TransferResult r = runTransferJob(job);
    QCOMPARE(r.timings.back().stage, std::string("export"));
    const Character back = loadCharacter(job.output);
    const Character ref = loadCharacter(kSamples + "/f_dress.gltf");
    const RigEvaluation direct = evaluateRig(r.character, ref), reread = evaluateRig(back, ref);
    QCOMPARE(back.skeleton.jointCount(), r.character.skeleton.jointCount());
    QCOMPARE(back.animations.size(), r.character.animations.size());
    QVERIFY2(std::abs(direct.jointMean - reread.jointMean) < 1e-3 && std::abs(direct.weightL1 - reread.weightL1) < 2e-3 &&
                 std::abs(direct.deformMean - reread.deformMean) < 2e-3 && std::abs(direct.deformMax - reread.deformMax) < 2e-2,
             qPrintable(QString("direct %1/%2/%3 reread %4/%5/%6")
                            .arg(direct.jointMean).arg(direct.weightL1).arg(direct.deformMean)
                            .arg(reread.jointMean).arg(reread.weightL1).arg(reread.deformMean)));
    // The re-imported file still has the target's UVs.
    QVERIFY(back.meshes[0].UV.rows() == back.meshes[0].vertexCount());
}

void TestTransfer::progressAndCancel() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/m_robe.obj");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_m_robe.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    std::vector<std::string> steps;
    double last = -1;
    bool monotone = true;
    const Progress progress([&](double f, std::string_view step) {
        monotone = monotone && f >= last - 1e-12;
        last = f;
        if (!step.empty() && (steps.empty() || steps.back() != step)) steps.emplace_back(step);
    });
    const TransferResult r = transferRig(src, dst, markers, {}, progress);
    QVERIFY(monotone);
    QCOMPARE(last, 1.0);
    for (const char* s : {"pose fit", "correspondence", "skeleton", "skin", "clips"})
        QVERIFY2(std::find(steps.begin(), steps.end(), s) != steps.end(), s);
    std::vector<std::string> stages;
    for (const auto& t : r.timings) stages.push_back(t.stage);
    QCOMPARE(stages, (std::vector<std::string>{"weld", "pose fit", "correspondence", "skeleton", "skin", "clips"}));
    std::atomic<bool> cancel{true};
    QVERIFY_THROWS_EXCEPTION(rt::Cancelled, transferRig(src, dst, markers, {}, Progress([](double, std::string_view) {}, &cancel)));
}

void TestTransfer::givenCorrespondenceIsUsed() {
    // The app's step 5 passes the correspondence of step 4: same rig as computing it again, no second
    // computation; one computed for other meshes is refused.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/f_dress.obj");
    const TriMesh s = weldSurface(src).mesh, t = weldSurface(dst).mesh;
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", s, t);
    // One fit for skeleton and skin (the skin's own fit with a given one: weightsReadOffTheTighterFit).
    TransferParams oneFit;
    oneFit.skinStiffnessEnd = 0;
    const TransferResult computed = transferRig(src, dst, markers, oneFit);
    TransferParams given = oneFit;
    given.givenCorrespondence = computeCorrespondence(s, t, markers, given.fitting);
    given.givenCorrespondence->rounds = 12345;  // a marker: the result's correspondence starts from this one
    const TransferResult reused = transferRig(src, dst, markers, given);
    QCOMPARE(reused.correspondence.rounds, 12345);
    const RigEvaluation e = evaluateRig(reused.character, computed.character);
    QVERIFY2(e.jointMax < 1e-9 && e.weightL1 < 1e-9 && e.deformMax < 1e-9, "the same rig");
    // As read from an older project file, without the source-on-target positions: still accepted.
    TransferParams old = given;
    old.givenCorrespondence->sourceOnTarget.clear();
    QCOMPARE(transferRig(src, dst, markers, old).character.skeleton.jointCount(), src.skeleton.jointCount());
    TransferParams other;
    const Character robe = loadCharacter(kSamples + "/m_robe.obj");
    other.givenCorrespondence = given.givenCorrespondence;
    const MarkerSet robeMarkers = loadMarkers(kMarkers + "/m_naked_to_m_robe.json", s, weldSurface(robe).mesh);
    QVERIFY_THROWS_EXCEPTION(rt::InputError, transferRig(src, robe, robeMarkers, other));
}

void TestTransfer::rejectsBadInput() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/m_robe.obj");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_m_robe.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    MarkerSet two = markers;
    two.pairs.resize(2);
    QVERIFY_THROWS_EXCEPTION(rt::InputError, transferRig(src, dst, two));
    QVERIFY_THROWS_EXCEPTION(rt::InputError, transferRig(dst, dst, markers));  // static source
    Character empty;
    QVERIFY_THROWS_EXCEPTION(rt::InputError, transferRig(src, empty, markers));
    QVERIFY_THROWS_EXCEPTION(rt::InputError, solverFromName("simplex"));
    for (const std::string& name : solverNames()) QCOMPARE(solverName(solverFromName(name)), name);  // one table
    QCOMPARE(solverFromName("lbfgs"), Solver::LBFGS);
}

void TestTransfer::weightsReadOffTheTighterFit() {
    // The skin reads its matches off a second fit with a lower final membrane stiffness; the skeleton keeps
    // the first (smoother) fit, so its joints do not move while the weights get closer to the artist's.
    const SamplePair pair = loadSamplePair("f_dress");
    const Character &src = pair.source, &dst = pair.target, &ref = pair.reference;
    const MarkerSet& markers = pair.markers;
    TransferParams p;
    QVERIFY(p.skinStiffnessEnd > 0 && p.skinStiffnessEnd < p.fitting.stiffnessEnd);
    const RigEvaluation two = evaluateRig(transferRig(src, dst, markers, p).character, ref);
    p.skinStiffnessEnd = 0;
    const RigEvaluation one = evaluateRig(transferRig(src, dst, markers, p).character, ref);
    qInfo("f_dress weight L1 %.4f with the skin's own fit, %.4f with one fit; deform %.3f / %.3f%%", two.weightL1,
          one.weightL1, two.deformMean, one.deformMean);
    QCOMPARE(two.jointMean, one.jointMean);
    QVERIFY(two.weightL1 < one.weightL1 - 0.01);
    QVERIFY(two.deformMean < one.deformMean);
    // The project's transfer settings (the app's step 5) start at the pipeline's defaults.
    const TransferSettings ts;
    const TransferParams tp;
    QCOMPARE(ts.maxDistance, tp.skin.maxDistance);
    QCOMPARE(ts.maxNormalAngle, tp.skin.maxNormalAngle);
    QCOMPARE(ts.smoothingIterations, tp.skin.smoothingIterations);
    QCOMPARE(ts.skinStiffness, tp.skinStiffnessEnd);
    QCOMPARE(ts.markerPull, tp.skeleton.markerPull);
    QCOMPARE(ts.poseFit, tp.prefit.enabled);
    // The app's step 4 hands its fit over; the skin's fit is still computed in the transfer.
    p.skinStiffnessEnd = TransferParams{}.skinStiffnessEnd;
    p.givenCorrespondence = computeCorrespondence(weldSurface(src).mesh, weldSurface(dst).mesh, markers, p.fitting);
    const RigEvaluation given = evaluateRig(transferRig(src, dst, markers, p).character, ref);
    QVERIFY(std::abs(given.weightL1 - two.weightL1) < 1e-9);
    QVERIFY(std::abs(given.jointMean - two.jointMean) < 1e-9);
}

void TestTransfer::markersPlaceHiddenKnees() {
    // Under the robe of the rescaled m_robe (thighs ×1.2, shins ×0.85) the surface cannot say where along
    // the leg the knee went; the knee markers, moved with the robe, can (SkeletonTransferParams::markerPull).
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character artist = loadCharacter(kSamples + "/m_robe.gltf");
    const Character ref = rescaleBones(artist, standardBoneFactors());
    const Character dst = staticOf(ref);
    const MarkerSet markers = moveMarkerTargets(
        loadMarkers(kMarkers + "/m_naked_to_m_robe.json", weldSurface(src).mesh, weldSurface(artist).mesh), weldSurface(dst).mesh);
    TransferParams p;
    QVERIFY(p.skeleton.markerPull > 0);
    const TransferResult pulled = transferRig(src, dst, markers, p);
    p.skeleton.markerPull = 0;
    const TransferResult off = transferRig(src, dst, markers, p);
    const RigEvaluation e = evaluateRig(pulled.character, ref), e0 = evaluateRig(off.character, ref);
    for (const std::string side : {"L", "R"}) {
        const std::string knee = "leg_" + side, hip = "thigh_" + side;
        // The error along the artist's thigh (the knee's height on the leg; across it the robe hides the leg).
        const Eigen::Vector3d axis = (jointAt(ref, knee) - jointAt(ref, hip)).normalized();
        const double along = std::abs((jointAt(pulled.character, knee) - jointAt(ref, knee)).dot(axis)),
                     along0 = std::abs((jointAt(off.character, knee) - jointAt(ref, knee)).dot(axis));
        qInfo("%s: %.4f off along the thigh with the markers' pull, %.4f without", knee.c_str(), along, along0);
        QVERIFY(along0 > 0.1);
        QVERIFY(along < 0.5 * along0);
        // The knee slid along its thigh (down the longer bone), nothing else.
        const Eigen::Vector3d move = jointAt(pulled.character, knee) - jointAt(off.character, knee),
                              thigh = jointAt(off.character, knee) - jointAt(off.character, hip);
        QVERIFY(move.norm() > 0.05);
        QVERIFY(move.normalized().dot(thigh.normalized()) > 0.95);
    }
    // The result lists what the markers moved, largest first: the knees, down their longer thighs.
    QVERIFY(pulled.markerSlides.size() >= 2);
    for (int k = 0; k < 2; ++k) {
        QVERIFY(pulled.markerSlides[k].first == "leg_L" || pulled.markerSlides[k].first == "leg_R");
        QVERIFY(pulled.markerSlides[k].second > 0.05);
    }
    for (size_t k = 1; k < pulled.markerSlides.size(); ++k)
        QVERIFY(std::abs(pulled.markerSlides[k].second) <= std::abs(pulled.markerSlides[k - 1].second));
    qInfo("m_robe proportions: deform %.3f %% with the pull, %.3f %% without", e.deformMean, e0.deformMean);
    QVERIFY(e.deformMean < e0.deformMean - 0.15);
    // Where the geometry is trusted (bare legs) the pull leaves the joints where the surface puts them.
    const Character naked = loadCharacter(kSamples + "/m_naked.gltf");
    const Character nakedDst = staticOf(rescaleBones(naked, standardBoneFactors()));
    const MarkerSet nakedMarkers = moveMarkerTargets(
        loadMarkers(kMarkers + "/m_naked_to_m_naked.json", weldSurface(src).mesh, weldSurface(naked).mesh), weldSurface(nakedDst).mesh);
    const Character a = transferRig(src, nakedDst, nakedMarkers, TransferParams{}).character;
    const Character b = transferRig(src, nakedDst, nakedMarkers, p).character;
    double largest = 0;
    for (int j = 0; j < a.skeleton.jointCount(); ++j)
        largest = std::max(largest, (a.skeleton.joints[j].globalBind.block<3, 1>(0, 3) - b.skeleton.joints[j].globalBind.block<3, 1>(0, 3)).norm());
    qInfo("bare legs: largest joint move by the pull %.4f", largest);
    QVERIFY(largest < 0.05);
    // A wrong pair (the left knee's target moved to the heel) slides the knee by at most half its bone: the
    // same correspondence for both runs (step 4's, handed over), so only the pull differs.
    MarkerSet wrong = markers;
    int kneeMarker = -1, heelMarker = -1;
    for (int m = 0; m < wrong.size(); ++m) {
        if (wrong.pairs[m].name == "knee_L") kneeMarker = m;
        if (wrong.pairs[m].name == "heel_L") heelMarker = m;
    }
    QVERIFY(kneeMarker >= 0 && heelMarker >= 0);
    wrong.pairs[kneeMarker].target = wrong.pairs[heelMarker].target;
    // The skeleton's mirror averaging is off here, so the pull alone is measured; with it the other knee,
    // placed by its own right pair, halves the wrong slide.
    TransferParams given;
    given.symmetricSkeleton = false;
    given.givenCorrespondence = computeCorrespondence(weldSurface(src).mesh, weldSurface(dst).mesh, markers, given.fitting);
    const Character folded = transferRig(src, dst, wrong, given).character;
    TransferParams mirrored = given;
    mirrored.symmetricSkeleton = true;
    const Character averaged = transferRig(src, dst, wrong, mirrored).character;
    given.skeleton.markerPull = 0;
    const Character kept = transferRig(src, dst, wrong, given).character;
    const double slide = (jointAt(folded, "leg_L") - jointAt(kept, "leg_L")).norm(),
                 bone = (jointAt(kept, "leg_L") - jointAt(kept, "thigh_L")).norm(),
                 slideAveraged = (jointAt(averaged, "leg_L") - jointAt(kept, "leg_L")).norm();
    qInfo("wrong knee pair: slide %.3f of a %.3f bone (%.3f with the mirror averaging)", slide, bone, slideAveraged);
    QVERIFY(slide > 0.25 * bone);
    QVERIFY(slide <= 0.5 * bone + 1e-9);
    QVERIFY(slideAveraged < 0.75 * slide);
}

void TestTransfer::hiddenKneesStayInLineWithTheLeg() {
    // m_robe's knees: few trusted samples under the robe, whose fit drifts out sideways with the cloth (0.14
    // outwards before session 17, 0.09-0.12 since the joints' translation is measured along the surface); hip and
    // foot show. The knee keeps the source's offset across the hip–foot line.
    const SamplePair pair = loadSamplePair("m_robe");
    const Character &src = pair.source, &dst = pair.target, &ref = pair.reference;
    const MarkerSet& markers = pair.markers;
    TransferParams p;
    QVERIFY(p.skeleton.chainConfidencePower > 0);
    const Character on = transferRig(src, dst, markers, p).character;
    p.skeleton.chainConfidencePower = 0;
    const Character off = transferRig(src, dst, markers, p).character;
    for (const std::string side : {"L", "R"}) {
        const std::string knee = "leg_" + side;
        const double e = (jointAt(on, knee) - jointAt(ref, knee)).norm(), e0 = (jointAt(off, knee) - jointAt(ref, knee)).norm();
        qInfo("%s: %.3f from the artist's knee, %.3f without the chain prior", knee.c_str(), e, e0);
        QVERIFY(e0 > 0.08);
        QVERIFY(e < 0.5 * e0);
    }
    const RigEvaluation e = evaluateRig(on, ref), e0 = evaluateRig(off, ref);
    qInfo("m_robe: deform %.3f %% with the chain prior, %.3f %% without", e.deformMean, e0.deformMean);
    QVERIFY(e.deformMean < e0.deformMean);
    // The same target turned a quarter about the vertical: the same knees, turned (the offset turns with the
    // body; the line alone would leave it pointing the old way).
    Character turned = dst;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    for (auto& m : turned.meshes) {
        m.V = m.V * R.transpose();
        if (m.N.rows() == m.V.rows()) m.N = m.N * R.transpose();
    }
    const Character onTurned = transferRig(src, turned, markers, TransferParams{}).character;
    for (const std::string knee : {"leg_L", "leg_R"}) {
        const double apart = (jointAt(onTurned, knee) - R * jointAt(on, knee)).norm();
        qInfo("%s on the turned robe: %.4f from the turned knee", knee.c_str(), apart);
        QVERIFY(apart < 0.01);
    }
    // Bare legs: the knee is as trusted as hip and foot, nothing moves.
    const Character naked = loadCharacter(kSamples + "/m_naked.obj");
    const MarkerSet self = loadMarkers(kMarkers + "/m_naked_to_m_naked.json", weldSurface(src).mesh, weldSurface(naked).mesh);
    TransferParams d;
    const Character a = transferRig(src, naked, self, d).character;
    d.skeleton.chainConfidencePower = 0;
    const Character b = transferRig(src, naked, self, d).character;
    for (const std::string knee : {"leg_L", "leg_R"}) QVERIFY((jointAt(a, knee) - jointAt(b, knee)).norm() < 1e-9);
}

void TestTransfer::placedJointsMoveAloneAndKeepTheRestShape() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/f_dress.obj");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    const Character rig = transferRig(src, dst, markers).character;
    // Nothing placed: the same clips (the leg length ratio is found the same way as in the transfer).
    const Character same = placeJoints(rig, src, {});
    for (size_t c = 0; c < rig.animations.size(); ++c)
        for (size_t t = 0; t < rig.animations[c].tracks.size(); ++t)
            for (size_t k = 0; k < rig.animations[c].tracks[t].translation.size(); ++k)
                QVERIFY(((rig.animations[c].tracks[t].translation[k].value - same.animations[c].tracks[t].translation[k].value).norm() < 1e-12));
    // The left knee 0.1 lower: only it moves; the bind pose still gives the rest mesh; its bone and the
    // shin's clip translations follow the new lengths.
    const int knee = rig.skeleton.find("leg_L"), thigh = rig.skeleton.joints[knee].parent;
    const Eigen::Vector3d to = rig.skeleton.joints[knee].globalBind.block<3, 1>(0, 3) + Eigen::Vector3d(0, -0.1, 0);
    const Character moved = placeJoints(rig, src, {{"leg_L", to}});
    for (int j = 0; j < rig.skeleton.jointCount(); ++j) {
        const Eigen::Vector3d a = rig.skeleton.joints[j].globalBind.block<3, 1>(0, 3), b = moved.skeleton.joints[j].globalBind.block<3, 1>(0, 3);
        QVERIFY2(j == knee ? (b - to).norm() < 1e-12 : (a - b).norm() < 1e-12, rig.skeleton.joints[j].name.c_str());
        const Eigen::Matrix3d ra = rig.skeleton.joints[j].globalBind.topLeftCorner<3, 3>(), rb = moved.skeleton.joints[j].globalBind.topLeftCorner<3, 3>();
        QVERIFY((ra - rb).cwiseAbs().maxCoeff() < 1e-12);
    }
    const auto rest = poseCharacter(moved, -1, 0.0);
    for (size_t m = 0; m < rest.size(); ++m) QVERIFY((rest[m] - moved.meshes[m].V).cwiseAbs().maxCoeff() < 1e-9);
    const double before = rig.skeleton.joints[knee].localBind.block<3, 1>(0, 3).norm();
    const double after = moved.skeleton.joints[knee].localBind.block<3, 1>(0, 3).norm();
    QVERIFY(after > before + 0.05);
    const int walk = moved.findAnimation("walk");
    QVERIFY(walk >= 0);
    const JointTrack* track = moved.animations[walk].trackOf(knee);
    QVERIFY(track && !track->translation.empty());
    QVERIFY(std::abs(track->translation[0].value.norm() - after) < 0.05 * after);  // the clip keeps the new thigh length
    QVERIFY(thigh >= 0);
    // In the pipeline: placements are applied after the transfer (the app's step 5 keeps them in the project).
    TransferParams p;
    p.jointPlacements = {{"leg_L", to}};
    const Character piped = transferRig(src, dst, markers, p).character;
    QVERIFY((piped.skeleton.joints[knee].globalBind.block<3, 1>(0, 3) - to).norm() < 1e-12);
    const std::vector<JointPlacement> unknown{{"no_such_joint", to}}, nonFinite{{"leg_L", Eigen::Vector3d(0, std::nan(""), 0)}};
    QVERIFY_THROWS_EXCEPTION(InputError, placeJoints(rig, src, unknown));
    QVERIFY_THROWS_EXCEPTION(InputError, placeJoints(rig, src, nonFinite));
}

void TestTransfer::nearestCopyKeepsTheSkeletonUnderASimilarity() {
    // The whole character turned about a tilted axis, moved and scaled ×100 (transformCharacter) is its own
    // known answer: the nearest-copy baseline on its static copy must give it back exactly.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character moved = transformCharacter(src, similarityTransform(100.0, {1, 1, 0.3}, 137.0, {150, -20, 300}));
    const int hand = src.skeleton.find("hand_L");
    QVERIFY(hand >= 0);
    const Eigen::Vector3d want = similarityTransform(100.0, {1, 1, 0.3}, 137.0, {150, -20, 300}).block<3, 3>(0, 0) *
                                     src.skeleton.joints[hand].globalBind.block<3, 1>(0, 3) + Eigen::Vector3d(150, -20, 300);
    QVERIFY((moved.skeleton.joints[hand].globalBind.block<3, 1>(0, 3) - want).norm() < 1e-9 * want.norm());
    const Character dst = staticOf(moved);
    const MarkerSet markers = moveMarkerTargets(
        loadMarkers(kMarkers + "/m_naked_to_m_naked.json", weldSurface(src).mesh, weldSurface(src).mesh), weldSurface(dst).mesh);
    TransferParams p;
    p.nearestCopyBaseline = true;
    const TransferResult r = transferRig(src, dst, markers, p);
    QCOMPARE(r.matchedVertices, weldSurface(dst).mesh.vertexCount());
    const RigEvaluation e = evaluateRig(r.character, moved);
    QVERIFY2(e.jointMax < 1e-6 && e.weightL1 < 1e-9 && e.deformMax < 1e-6,
             qPrintable(QString("joint %1 weights %2 deform %3").arg(e.jointMax).arg(e.weightL1).arg(e.deformMax)));
    QCOMPARE(e.clips, 4);
    // Moved back by the inverse, the rig (skeleton, weights, every clip frame) is the original again.
    const Eigen::Matrix4d inverse = similarityTransform(100.0, {1, 1, 0.3}, 137.0, {150, -20, 300}).inverse();
    const RigEvaluation back = evaluateRig(transformCharacter(moved, inverse), src);
    QVERIFY2(back.deformMax < 1e-6, qPrintable(QString("deform %1").arg(back.deformMax)));
}

void TestTransfer::splitCharacterDuplicatesTheSeam() {
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character split = splitCharacter(src, {"thigh_L", "thigh_R"});
    QCOMPARE(static_cast<int>(split.meshes.size()), static_cast<int>(src.meshes.size()) + 1);
    QCOMPARE(split.faceCount(), src.faceCount());
    QVERIFY(split.vertexCount() > src.vertexCount());  // the seam is in both parts
    QCOMPARE(weldSurface(split).mesh.vertexCount(), weldSurface(src).mesh.vertexCount());
    const RigEvaluation e = evaluateRig(split, src);
    QVERIFY2(e.weightL1 < 1e-9 && e.deformMax < 1e-9, qPrintable(QString("weights %1 deform %2").arg(e.weightL1).arg(e.deformMax)));
    // With own-side weights the parts' weights no longer mix leg and upper joints, so the seam's two copies
    // differ (coincident vertices with different weights).
    const Character parts = splitCharacter(src, {"thigh_L", "thigh_R"}, true);
    QCOMPARE(parts.vertexCount(), split.vertexCount());
    const auto isLeg = [&](int j) {
        for (int k = j; k >= 0; k = src.skeleton.joints[k].parent)
            if (src.skeleton.joints[k].name == "thigh_L" || src.skeleton.joints[k].name == "thigh_R") return true;
        return false;
    };
    const auto mixedVertices = [&](const Character& c) {
        int n = 0;
        for (const Mesh& m : c.meshes)
            for (const auto& list : m.skin.weights) {
                bool leg = false, other = false;
                for (const Influence& w : list) (isLeg(w.joint) ? leg : other) = true;
                n += leg && other;
            }
        return n;
    };
    QVERIFY(mixedVertices(split) > 0);
    QCOMPARE(mixedVertices(parts), 0);
}

void TestTransfer::targetInOtherAxesGetsTheTurnedRig_data() {
    QTest::addColumn<QString>("sample");
    QTest::addColumn<double>("axisX");
    QTest::addColumn<double>("degrees");
    QTest::newRow("f_dress facing +X (a quarter about Y)") << "f_dress" << 0.0 << 90.0;
    QTest::newRow("f_dress facing -Z (half a turn)") << "f_dress" << 0.0 << 180.0;
    QTest::newRow("m_robe written Z-up (-90 about X)") << "m_robe" << 1.0 << -90.0;
}

void TestTransfer::targetInOtherAxesGetsTheTurnedRig() {
    // A target written facing another axis (or Z-up), moved, with the markers moved along: the rig is the
    // unturned target's rig, turned and moved, and it plays the same. The whole-body turn's noise from the
    // marker/ICP fit (about 0.7 deg on f_dress) is dropped about the nearest axis turn, not only about the
    // identity (before: f_dress turned a quarter scored 0.416 % mean against 0.382 % unturned).
    QFETCH(QString, sample);
    QFETCH(double, axisX);
    QFETCH(double, degrees);
    const SamplePair pair = loadSamplePair(sample.toStdString());
    const double diag = pair.reference.bounds().diagonal().norm();
    const Eigen::Vector3d axis = axisX > 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Matrix4d T = similarityTransform(1.0, axis, degrees, Eigen::Vector3d(0.3, -0.2, 0.5) * diag);
    const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
    QVERIFY((nearestAxisTurn(R) - R).norm() < 1e-12);
    const Character moved = transformCharacter(pair.target, T);
    const MarkerSet markers = moveMarkerTargets(pair.markers, weldSurface(moved).mesh);
    const Character plain = transferRig(pair.source, pair.target, pair.markers).character;
    const Character turned = transferRig(pair.source, moved, markers).character;
    double worst = 0;
    for (int j = 0; j < plain.skeleton.jointCount(); ++j) {
        const Eigen::Vector4d p = T * plain.skeleton.joints[j].globalBind.col(3);
        worst = std::max(worst, (turned.skeleton.joints[j].globalBind.col(3) - p).norm() / diag);
    }
    const RigEvaluation a = evaluateRig(plain, pair.reference), b = evaluateRig(turned, transformCharacter(pair.reference, T));
    qInfo("%s: joints within %.2e of the diagonal; deform %.4f / %.4f %% turned, %.4f / %.4f %% not", qPrintable(sample),
          worst, b.deformMean, b.deformMax, a.deformMean, a.deformMax);
    QVERIFY(worst < 1e-4);
    QCOMPARE_LE(std::abs(b.deformMean - a.deformMean), 1e-3);
    QCOMPARE_LE(std::abs(b.deformMax - a.deformMax), 1e-2);
    QCOMPARE_LE(std::abs(b.weightL1 - a.weightL1), 1e-4);
    // Near an axis turn, a turn is that axis turn and a small remainder: shrunk away below the dead zone.
    const Eigen::Matrix3d noise = Eigen::AngleAxisd(0.7 * M_PI / 180, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    QVERIFY((nearestAxisTurn(R * noise) - R).norm() < 1e-12);
    QVERIFY((shrinkTurnToAxes(R * noise, 6.0, 16.0) - R).norm() < 1e-9);
    const Eigen::Matrix3d large = Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    QVERIFY((shrinkTurnToAxes(R * large, 6.0, 16.0) - R * large).norm() < 1e-9);
}

void TestTransfer::targetTurnedAboutTheVerticalPlaysTheSame_data() {
    QTest::addColumn<QString>("sample");
    QTest::addColumn<double>("degrees");
    QTest::newRow("f_dress 30") << "f_dress" << 30.0;
    QTest::newRow("f_dress 137") << "f_dress" << 137.0;
    QTest::newRow("m_robe 30") << "m_robe" << 30.0;
}

void TestTransfer::targetTurnedAboutTheVerticalPlaysTheSame() {
    // A target turned about the vertical by an angle far from every axis turn, moved, the markers moved
    // along: the root's turn keeps the angle and loses the fit's tilt noise (swing and twist shrunk apart),
    // so the rig plays as the unturned one's. Before, the whole turn was kept with its noise: f_dress turned
    // 30 deg scored 0.542 % mean against 0.382 % unturned.
    QFETCH(QString, sample);
    QFETCH(double, degrees);
    const SamplePair pair = loadSamplePair(sample.toStdString());
    const double diag = pair.reference.bounds().diagonal().norm();
    const Eigen::Matrix4d T = similarityTransform(1.0, Eigen::Vector3d::UnitY(), degrees, Eigen::Vector3d(0.3, -0.2, 0.5) * diag);
    const Character moved = transformCharacter(pair.target, T);
    const MarkerSet markers = moveMarkerTargets(pair.markers, weldSurface(moved).mesh);
    const RigEvaluation a = evaluateRig(transferRig(pair.source, pair.target, pair.markers).character, pair.reference);
    const RigEvaluation b = evaluateRig(transferRig(pair.source, moved, markers).character, transformCharacter(pair.reference, T));
    qInfo("%s turned %.0f: deform %.4f / %.4f %% turned, %.4f / %.4f %% not", qPrintable(sample), degrees, b.deformMean,
          b.deformMax, a.deformMean, a.deformMax);
    QCOMPARE_LE(std::abs(b.deformMean - a.deformMean), 0.02);
    QCOMPARE_LE(std::abs(b.deformMax - a.deformMax), 0.5);
}

QTEST_GUILESS_MAIN(TestTransfer)
void TestTransfer::hemBelowTheKneeFollowsTheShin() {
    // f_dress's skirt hem lies 0.18 below the knee (4 % of the diagonal); inpainted from the hips down, its
    // centre took the thighs (thigh_L 0.38, thigh_R 0.38, leg_L 0.12) where the artist has the shins (leg_L
    // 0.48, leg_R 0.48). SkinTransferParams::pastBoneEndToChild: a vertex past the thigh bone's end and along
    // the shin's gives the thigh's weight to the shin.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character dst = loadCharacter(kSamples + "/f_dress.obj");
    const Character ref = loadCharacter(kSamples + "/f_dress.gltf");
    const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    // The weight of the shins (leg_L + leg_R) at the vertex nearest p.
    const auto shinsAt = [](const Character& ch, const Eigen::Vector3d& p) {
        double best = 1e300, shins = -1;
        for (const Mesh& m : ch.meshes)
            for (int v = 0; v < m.vertexCount(); ++v)
                if (const double d = (m.V.row(v).transpose() - p).norm(); d < best) {
                    best = d;
                    shins = 0;
                    for (const Influence& w : m.skin.weights[v]) {
                        const std::string& name = ch.skeleton.joints[w.joint].name;
                        if (name == "leg_L" || name == "leg_R") shins += w.weight;
                    }
                }
        return shins;
    };
    const Eigen::Vector3d hemCentre(0.0, 1.075, 0.212);
    QVERIFY(shinsAt(ref, hemCentre) > 0.9);
    TransferParams params;
    const TransferResult with = transferRig(src, dst, markers, params);
    params.skin.pastBoneEndToChild = false;
    const TransferResult without = transferRig(src, dst, markers, params);
    const RigEvaluation a = evaluateRig(with.character, ref), b = evaluateRig(without.character, ref);
    qInfo("f_dress hem centre: shins %.2f (thighs past their end: %.2f); deformation max %.3f %% (%.3f %%), L1 %.4f (%.4f)",
          shinsAt(with.character, hemCentre), shinsAt(without.character, hemCentre), a.deformMax, b.deformMax, a.weightL1,
          b.weightL1);
    QVERIFY(shinsAt(without.character, hemCentre) < 0.3);
    QVERIFY(shinsAt(with.character, hemCentre) > 0.7);
    QVERIFY(a.deformMax < b.deformMax - 0.5);
    QVERIFY(a.weightL1 < b.weightL1);
}

/// The nearest mirror-symmetric rig to an artist's (symmetrisedRig) scores the artist's own asymmetry: m_naked is
/// nearly symmetric (max 0.5 %), m_hero_tunic's front flap is weighted to the right leg (leg_R 0.68, thigh_R
/// 0.20, leg_L 0.13 on its centre line), so any transfer that keeps mirror vertices mirrored stays about 15 % of
/// the diagonal off there (the method's transfer: 16.3 %); a lopsided body (one arm bent) has no symmetry to use.
void TestTransfer::symmetrisedRigShowsTheArtistsAsymmetry() {
    const Character naked = loadCharacter(kSamples + "/m_naked.gltf");
    int mirrored = 0;
    const RigEvaluation self = evaluateRig(symmetrisedRig(naked, &mirrored), naked);
    qInfo("m_naked symmetrised: %d of %d vertices mirrored, mean %.4f %% max %.3f %% L1 %.4f", mirrored, naked.vertexCount(),
          self.deformMean, self.deformMax, self.weightL1);
    QCOMPARE(mirrored, naked.vertexCount());
    QVERIFY(self.weightL1 < 0.002);
    QVERIFY(self.deformMax < 1.0);
    const Character tunic = loadCharacter(kSamples + "/m_hero_tunic.gltf");
    const RigEvaluation flap = evaluateRig(symmetrisedRig(tunic), tunic);
    qInfo("m_hero_tunic symmetrised: mean %.3f %% max %.3f %%", flap.deformMean, flap.deformMax);
    QVERIFY(flap.deformMax > 12);
    QVERIFY(flap.deformMean < 0.2);
    const Character lopsided = reposeCharacter(naked, {{"arm_L", Eigen::Vector3d::UnitX(), 60}});
    QVERIFY_THROWS_EXCEPTION(InputError, symmetrisedRig(lopsided));
}

#include "test_transfer.moc"
