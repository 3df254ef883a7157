// Parts stay apart in a transfer (issue 12, point 4): a sample split along a seam transfers like the
// whole, and touching parts rigid to different bones keep their own weights and separate when posed.
#include <QtTest>
#include <functional>
#include <set>

#include "core/correspondence/closest_matches.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/evaluation/rig_evaluation.h"
#include "core/evaluation/target_maker.h"
#include "core/mesh/skinning.h"
#include "core/error.h"
#include "core/rig/part_weights.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

/// A one-mesh character split into two meshes by a face predicate (true: second mesh); each mesh keeps
/// its own copy of the vertices it uses (seam vertices duplicated). `originalOf[m][v]`: the vertex it copies.
Character splitCharacter(const Character& ch, const std::function<bool(int face)>& second,
                         std::vector<std::vector<int>>& originalOf) {
    const Mesh& whole = ch.meshes.at(0);
    Character out = ch;
    out.meshes.clear();
    originalOf.assign(2, {});
    for (int part = 0; part < 2; ++part) {
        std::vector<int> newOf(whole.vertexCount(), -1);
        std::vector<Eigen::Vector3i> faces;
        for (int f = 0; f < whole.faceCount(); ++f) {
            if (second(f) != (part == 1)) continue;
            Eigen::Vector3i t;
            for (int k = 0; k < 3; ++k) {
                int& n = newOf[whole.F(f, k)];
                if (n < 0) {
                    n = static_cast<int>(originalOf[part].size());
                    originalOf[part].push_back(whole.F(f, k));
                }
                t[k] = n;
            }
            faces.push_back(t);
        }
        Mesh m = whole;
        m.name = whole.name + (part ? "_lower" : "_upper");
        const auto& keep = originalOf[part];
        m.V.resize(static_cast<Eigen::Index>(keep.size()), 3);
        if (whole.N.rows()) m.N.resize(m.V.rows(), 3);
        if (whole.UV.rows()) m.UV.resize(m.V.rows(), 2);
        m.skin.weights.clear();
        for (size_t i = 0; i < keep.size(); ++i) {
            m.V.row(i) = whole.V.row(keep[i]);
            if (whole.N.rows()) m.N.row(i) = whole.N.row(keep[i]);
            if (whole.UV.rows()) m.UV.row(i) = whole.UV.row(keep[i]);
            if (!whole.skin.isEmpty()) m.skin.weights.push_back(whole.skin.weights[keep[i]]);
        }
        m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
        for (size_t i = 0; i < faces.size(); ++i) m.F.row(i) = faces[i].transpose();
        out.meshes.push_back(m);
    }
    return out;
}

Character staticOf(const Character& ch) {
    Character out = test::staticCopy(ch);
    out.sourcePath = ch.sourcePath;
    return out;
}

double weightOf(const std::vector<Influence>& list, int joint) {
    double w = 0;
    for (const Influence& i : list) w += i.joint == joint ? i.weight : 0.0;
    return w;
}

/// Σ |a − b| over joints (0..2).
double weightL1(const std::vector<Influence>& a, const std::vector<Influence>& b, int joints) {
    double d = 0;
    for (int j = 0; j < joints; ++j) d += std::abs(weightOf(a, j) - weightOf(b, j));
    return d;
}

/// The welded vertex nearest to `p`.
int nearestVertex(const TriMesh& mesh, const Eigen::Vector3d& p) {
    int best = 0;
    for (int v = 1; v < mesh.vertexCount(); ++v)
        if ((mesh.V.row(v).transpose() - p).norm() < (mesh.V.row(best).transpose() - p).norm()) best = v;
    return best;
}

/// Two closed cylinders of radius 0.25 stacked at y = 1 (a box character's upper and lower arm): the
/// lower one (mesh 0) rigid to "root", the upper one (mesh 1) rigid to "tip"; the skeleton and the
/// "bend" clip of test::twoBoneCylinder (tip turns 90° about Z around (0, 1, 0)). The lower part's top cap
/// and ring coincide with the upper part's bottom cap and ring. `flatCaps`: the caps have their own ring
/// vertices (a hard edge, as flat-shaded exports store it).
Character touchingCylinders(bool flatCaps, int segments = 16, int rings = 6) {
    Character ch = test::twoBoneCylinder(16, 12, 2.0);
    ch.sourcePath = "touching_cylinders";
    ch.meshes.clear();
    for (int part = 0; part < 2; ++part) {
        TriMesh tm = test::cylinder(0.25, 1.0, segments, rings);
        if (flatCaps) {
            const int sideFaces = 2 * rings * segments, n = tm.vertexCount();
            tm.V.conservativeResize(n + 2 * segments, 3);
            for (int cap = 0; cap < 2; ++cap)
                for (int s = 0; s < segments; ++s)
                    tm.V.row(n + cap * segments + s) = tm.V.row(cap * rings * segments + s);
            for (int f = sideFaces; f < tm.faceCount(); ++f) {
                const int cap = (f - sideFaces) % 2;  // faces alternate bottom, top
                for (int k = 0; k < 3; ++k)
                    if (tm.F(f, k) < n - 2) tm.F(f, k) = n + cap * segments + tm.F(f, k) % segments;
            }
        }
        Mesh m;
        m.name = part ? "upper" : "lower";
        m.V = tm.V;
        m.V.col(1).array() += part;
        m.F = tm.F;
        m.N = vertexNormals(tm);
        m.skin.weights.assign(m.V.rows(), {Influence{part, 1.0}});
        ch.meshes.push_back(m);
    }
    return ch;
}

}  // namespace

class TestPartsTransfer : public QObject {
    Q_OBJECT
private slots:
    void sampleSplitAtTheWaistTransfersLikeTheWhole_data();
    void sampleSplitAtTheWaistTransfersLikeTheWhole();
    void touchingPartsKeepTheirOwnWeights_data();
    void touchingPartsKeepTheirOwnWeights();
    void closestPointTiesAtContacts_data();
    void closestPointTiesAtContacts();
    void sampleWithTouchingPartsOntoItsOwnObj();
    void sampleWithTouchingPartsFromAnotherSample();
    void seamCopiesWithOwnWeightsOntoTheirOwnObj();
    void seamWeightsDecideTheParts();
    void partsRigOntoItselfReposed_data();
    void partsRigOntoItselfReposed();
    void piecesOfAnotherBodyKeepTheirJoints();
    void fillCrossesUvSeams();
    void layeredOutfitKeepsItsArtistsWeights();
};

void TestPartsTransfer::sampleSplitAtTheWaistTransfersLikeTheWhole_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<double>("maxWeightL1");  // against the artist's rig, as on the whole target
    QTest::newRow("m_naked onto itself") << "m_naked" << 0.01;
    QTest::newRow("m_naked onto f_dress") << "f_dress" << 0.25;
}

void TestPartsTransfer::sampleSplitAtTheWaistTransfersLikeTheWhole() {
    QFETCH(QString, name);
    QFETCH(double, maxWeightL1);
    // The artist-rigged sample split into upper and lower body by the dominant joint of each face (hip and legs below);
    // the seam's vertices are duplicated, as a file with two meshes stores them. The seam joins (each of
    // its edges has two faces): one part, welded exactly as the whole, and the transfer onto the split
    // target gives every vertex the weights it gets on the whole target.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character reference = loadCharacter(kSamples + "/" + name.toStdString() + ".gltf");
    const Character whole = staticOf(reference);  // the same geometry as the split (the OBJ rounds positions)
    const Mesh& body = reference.meshes[0];
    const Skeleton& sk = reference.skeleton;
    std::vector<bool> lowerJoint(sk.jointCount(), false);
    for (int j = 0; j < sk.jointCount(); ++j) {
        const std::string& n = sk.joints[j].name;
        const int p = sk.joints[j].parent;
        lowerJoint[j] = n == "hip" || n.rfind("thigh_", 0) == 0 || (p >= 0 && lowerJoint[p] && n != "spine");
    }
    const auto lowerVertex = [&](int v) { return lowerJoint[body.skin.weights[v].front().joint]; };
    const auto lowerFace = [&](int f) {
        return lowerVertex(body.F(f, 0)) + lowerVertex(body.F(f, 1)) + lowerVertex(body.F(f, 2)) >= 2;
    };
    std::vector<std::vector<int>> originalOf;
    const Character splitRef = splitCharacter(reference, lowerFace, originalOf);
    const Character splitDst = staticOf(splitRef);
    QCOMPARE(splitDst.meshes.size(), size_t(2));
    const WeldedSurface ww = weldSurface(whole), ws = weldSurface(splitDst);
    // The seam: welded vertices both meshes use (most of the waist line already was a UV seam).
    std::vector<int> usedBy(ws.mesh.vertexCount(), 0);
    for (int m = 0; m < 2; ++m)
        for (int v = 0; v < splitDst.meshes[m].vertexCount(); ++v) usedBy[ws.welded(m, v)] |= 1 << m;
    const int seam = static_cast<int>(std::count(usedBy.begin(), usedBy.end(), 3));
    qInfo("split: %d + %d vertices (whole %d), seam %d welded vertices", splitDst.meshes[0].vertexCount(),
          splitDst.meshes[1].vertexCount(), whole.vertexCount(), seam);
    QVERIFY(seam >= 8);  // the low-poly waist ring
    QCOMPARE(ws.partCount, 1);
    QCOMPARE(ws.keptApart, 0);
    QCOMPARE(ws.mesh.vertexCount(), ww.mesh.vertexCount());
    QCOMPARE(ws.mesh.faceCount(), ww.mesh.faceCount());

    // The committed markers, moved to the split surface's vertex at the same position (its order differs).
    const MarkerSet markers =
        loadMarkers(kMarkers + "/m_naked_to_" + name.toStdString() + ".json", weldSurface(src).mesh, ww.mesh);
    MarkerSet splitMarkers = markers;
    for (MarkerPair& p : splitMarkers.pairs) {
        p.target = nearestVertex(ws.mesh, p.targetPosition);
        QCOMPARE((ws.mesh.V.row(p.target).transpose() - p.targetPosition).norm(), 0.0);
    }
    const TransferResult rw = transferRig(src, whole, markers);
    const TransferResult rs = transferRig(src, splitDst, splitMarkers);
    QCOMPARE(rs.character.meshes.size(), size_t(2));
    const int joints = src.skeleton.jointCount();
    double sum = 0, worst = 0;
    int n = 0;
    for (int m = 0; m < 2; ++m) {
        QCOMPARE(rs.character.meshes[m].vertexCount(), splitDst.meshes[m].vertexCount());
        QCOMPARE(rs.character.meshes[m].name, splitDst.meshes[m].name);
        for (int v = 0; v < rs.character.meshes[m].vertexCount(); ++v, ++n) {
            const double d = weightL1(rs.character.meshes[m].skin.weights[v],
                                      rw.character.meshes[0].skin.weights[originalOf[m][v]], joints);
            sum += d;
            worst = std::max(worst, d);
        }
    }
    qInfo("split vs whole target: weight L1 mean %.2e max %.2e over %d vertices", sum / n, worst, n);
    QVERIFY2(sum / n < 1e-3 && worst < 0.05, qPrintable(QString("L1 mean %1 max %2").arg(sum / n).arg(worst)));
    // Against the artist's rig, the split scores as the whole (scored over the unsplit reference's vertices:
    // against the split one, the seam's copies would count twice).
    const RigEvaluation ew = evaluateRig(rw.character, reference), es = evaluateRig(rs.character, reference);
    qInfo("weight L1 vs reference: whole %.4f, split %.4f; deform mean %.4f / %.4f %%", ew.weightL1, es.weightL1,
          ew.deformMean, es.deformMean);
    QVERIFY(std::abs(es.weightL1 - ew.weightL1) < 1e-3);
    QVERIFY(es.weightL1 < maxWeightL1);
    QVERIFY(std::abs(es.deformMean - ew.deformMean) < 1e-3);
    QVERIFY(std::abs(es.jointMax - ew.jointMax) < 1e-3);
}

void TestPartsTransfer::touchingPartsKeepTheirOwnWeights_data() {
    QTest::addColumn<bool>("flatCaps");
    QTest::addColumn<double>("scale");
    QTest::addColumn<double>("shift");
    for (bool flat : {false, true}) {
        const QString kind = flat ? "flat caps: " : "smooth: ";
        QTest::newRow(qPrintable(kind + "own copy")) << flat << 1.0 << 0.0;
        QTest::newRow(qPrintable(kind + "copy scaled x100, moved")) << flat << 100.0 << 7.0;
        QTest::newRow(qPrintable(kind + "copy scaled x0.01")) << flat << 0.01 << 0.0;
        QTest::newRow(qPrintable(kind + "retessellated")) << flat << -1.0 << 0.0;
    }
}

void TestPartsTransfer::touchingPartsKeepTheirOwnWeights() {
    QFETCH(bool, flatCaps);
    QFETCH(double, scale);
    QFETCH(double, shift);
    // Two touching closed parts rigid to different bones, transferred onto their own static copy. Known
    // answer: every vertex keeps its part's weights (a weld across the contact would give the coincident
    // ring and cap vertices one weight set and glue the parts), and the bent pose opens the contact as the
    // reference does.
    const Character src = touchingCylinders(flatCaps);
    // Retessellated (23 segments, 6 → 9 rings per part): the reference is the same build at that
    // resolution; the fit is no identity, so joints and poses are allowed 1 % of the diagonal.
    const bool retessellated = scale < 0;
    if (retessellated) scale = 1;
    const int segments = retessellated ? 23 : 16;
    const double tolerance = retessellated ? 1e-2 : 1e-3;
    const Character reference = retessellated ? touchingCylinders(flatCaps, segments, 9) : src;
    Character dst = staticOf(reference);
    const Eigen::Vector3d offset(shift, -shift, 2 * shift);
    for (Mesh& m : dst.meshes) m.V = ((scale * m.V).rowwise() + offset.transpose()).eval();
    const WeldedSurface ws = weldSurface(src), wd = weldSurface(dst);
    QCOMPARE(ws.partCount, 2);
    QCOMPARE(ws.keptApart, 16 + 1);  // the contact ring and the cap centre (flat: a cap welds to its side)
    MarkerSet markers;
    for (double y : {0.0, 0.3, 0.7, 1.3, 1.7, 2.0})
        for (int a = 0; a < 3; ++a) {
            const double t = 2 * M_PI * a / 3 + y;
            const Eigen::Vector3d p(0.25 * std::cos(t), y, 0.25 * std::sin(t));
            const int s = nearestVertex(ws.mesh, p), d = nearestVertex(wd.mesh, scale * p + offset);
            markers.pairs.push_back({s, d, ws.mesh.V.row(s).transpose(), wd.mesh.V.row(d).transpose(), {}});
        }
    const TransferResult r = transferRig(src, dst, markers);
    QCOMPARE(r.character.meshes.size(), size_t(2));
    const int joints = src.skeleton.jointCount();
    double sum = 0, worst = 0;
    int n = 0;
    for (int m = 0; m < 2; ++m)
        for (int v = 0; v < reference.meshes[m].vertexCount(); ++v, ++n) {
            const double d =
                weightL1(r.character.meshes[m].skin.weights[v], reference.meshes[m].skin.weights[v], joints);
            sum += d;
            worst = std::max(worst, d);
        }
    qInfo("touching parts: weight L1 mean %.2e max %.2e", sum / n, worst);
    QVERIFY2(sum / n < 0.01 && worst < 0.1, qPrintable(QString("L1 mean %1 max %2").arg(sum / n).arg(worst)));
    // Coincident vertices: the lower part's top ring and cap centre against the upper part's bottom ones.
    const Mesh& lower = r.character.meshes[0];
    const Mesh& upper = r.character.meshes[1];
    int coincident = 0;
    const auto bentResult = poseCharacter(r.character, 0, 1.0), bentReference = poseCharacter(reference, 0, 1.0);
    const double diag = boundingBoxDiagonal(dst.meshes[0].V);
    for (int a = 0; a < lower.vertexCount(); ++a)
        for (int b = 0; b < upper.vertexCount(); ++b) {
            if ((lower.V.row(a) - upper.V.row(b)).norm() > 1e-12) continue;
            ++coincident;
            QVERIFY2(weightOf(lower.skin.weights[a], 0) > 0.95 && weightOf(upper.skin.weights[b], 1) > 0.95,
                     qPrintable(QString("contact vertex %1/%2 shares weights").arg(a).arg(b)));
            const double gap = (bentResult[0].row(a) - bentResult[1].row(b)).norm() / scale;
            const double gapRef = (bentReference[0].row(a) - bentReference[1].row(b)).norm();
            QVERIFY2(std::abs(gap - gapRef) < tolerance * diag / scale,
                     qPrintable(QString("gap %1, reference %2").arg(gap).arg(gapRef)));
        }
    QCOMPARE(coincident, flatCaps ? 4 * segments + 1 : segments + 1);  // flat: each ring twice (side, cap) in each part
    // Every vertex posed where the reference's is (the reference moved like the target); the joints too.
    for (int m = 0; m < 2; ++m) {
        const Eigen::MatrixX3d want = (scale * bentReference[m]).rowwise() + offset.transpose();
        const double err = (bentResult[m] - want).rowwise().norm().maxCoeff();
        qInfo("mesh %d posed %.2e x diagonal from the reference", m, err / diag);
        QVERIFY2(err < tolerance * diag, qPrintable(QString("mesh %1: posed %2 from the reference").arg(m).arg(err)));
    }
    const Eigen::Vector3d tip = r.character.skeleton.joints[1].globalBind.block<3, 1>(0, 3);
    QVERIFY((tip - (scale * Eigen::Vector3d(0, 1, 0) + offset)).norm() < tolerance * diag);
}

void TestPartsTransfer::closestPointTiesAtContacts_data() {
    QTest::addColumn<bool>("flatCaps");
    QTest::addColumn<double>("scale");
    for (bool flat : {false, true})
        for (double scale : {1.0, 0.01, 100.0})
            QTest::newRow(qPrintable(QString(flat ? "flat caps x%1" : "smooth x%1").arg(scale))) << flat << scale;
}

void TestPartsTransfer::closestPointTiesAtContacts() {
    QFETCH(bool, flatCaps);
    QFETCH(double, scale);
    // Known answer: the welded surface of the touching cylinders queried with its own vertices. At the contact
    // ring and cap centre every vertex lies on faces of both parts (distance 0 to each): the closest point has
    // to be on its own part. Smooth: the ring vertices' normals tell the parts apart (one tilts up, one down);
    // flat caps: the side rings' normals are equal (both radial), the part the rest of the vertex's own part
    // lands on decides.
    Character ch = touchingCylinders(flatCaps);
    for (Mesh& m : ch.meshes) m.V *= scale;
    const WeldedSurface ws = weldSurface(ch);
    QCOMPARE(ws.partCount, 2);
    const TriMesh& mesh = ws.mesh;
    ClosestPointTree tree;
    tree.build(mesh);
    const std::vector<ClosestPointTree::Hit> hits = closestMatches(tree, mesh, mesh);
    const double diag = boundingBoxDiagonal(mesh.V);
    int plainOther = 0, contact = 0;
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const int own = ws.partOf[v];
        for (int u = 0; u < mesh.vertexCount(); ++u)
            if (u != v && ws.partOf[u] != own && (mesh.V.row(u) - mesh.V.row(v)).norm() <= 1e-9 * diag) {
                ++contact;
                break;
            }
        plainOther += ws.partOf[mesh.F(tree.closest(mesh.V.row(v).transpose()).point.face, 0)] != own;
        const SurfacePoint& sp = hits[v].point;
        QVERIFY2(ws.partOf[mesh.F(sp.face, 0)] == own, qPrintable(QString("vertex %1 matched on the other part").arg(v)));
        QVERIFY(std::sqrt(hits[v].squaredDistance) <= 1e-12 * diag);
        QVERIFY((evaluate(mesh, sp) - mesh.V.row(v).transpose()).norm() <= 1e-12 * diag);
    }
    qInfo("%d contact vertices; the plain closest point lands %d of them on the other part", contact, plainOther);
    QCOMPARE(contact, 2 * (16 + 1));  // ring and cap centre, both parts (flat: a cap welds to its side)
}

void TestPartsTransfer::sampleWithTouchingPartsOntoItsOwnObj() {
    // Invariance (issue 12, point 5) on the sample whose parts touch: the hero's tunic flap lies on the tunic
    // at 7 vertices kept apart (the weld gives 449 vertices, a position weld 442). A target vertex at the
    // contact is as close to the flap as to the tunic; matched on the other part it took that part's normal,
    // failed the trust test and was inpainted (deformation max 3.05 % before ties were broken).
    const Character src = loadCharacter(kSamples + "/m_hero_tunic.gltf");
    const Character dst = loadCharacter(kSamples + "/m_hero_tunic.obj");
    const WeldedSurface ws = weldSurface(src), wd = weldSurface(dst);
    QCOMPARE(ws.partCount, 2);
    QCOMPARE(ws.keptApart, 7);
    QCOMPARE(wd.keptApart, 7);
    const MarkerSet markers = loadMarkers(kMarkers + "/m_hero_tunic_to_m_hero_tunic.json", ws.mesh, wd.mesh);
    const TransferResult r = transferRig(src, dst, markers);
    QCOMPARE(r.inpaintedVertices, 0);
    const RigEvaluation e = evaluateRig(r.character, src);
    qInfo("m_hero_tunic onto its own OBJ: deformation mean %.2e max %.2e %%, joints max %.2e %%, weight L1 %.2e",
          e.deformMean, e.deformMax, e.jointMax, e.weightL1);
    QVERIFY2(e.deformMax <= 0.05, qPrintable(QString("deformation max %1 %").arg(e.deformMax)));
    QVERIFY(e.jointMax <= 0.01);
    QVERIFY(e.weightL1 <= 0.01);
}

void TestPartsTransfer::sampleWithTouchingPartsFromAnotherSample() {
    // m_naked onto the hero (whose flap touches the tunic): as good as when the weld joined the parts (deformation
    // mean 0.239 %, weight L1 0.119 with the skin's trust distance at 0.02 × diagonal; at 0.01 since session 8,
    // 0.2527 % and 0.1221: docs/quality.md). The fit sees the parts joined across the contact, the flap's edge
    // vertices are trusted by the joined surface's normal too, and those still inpainted are inpainted from both sides.
    const Character src = loadCharacter(kSamples + "/m_naked.gltf");
    const Character reference = loadCharacter(kSamples + "/m_hero_tunic.gltf");
    const Character dst = loadCharacter(kSamples + "/m_hero_tunic.obj");
    const MarkerSet markers =
        loadMarkers(kMarkers + "/m_naked_to_m_hero_tunic.json", weldSurface(src).mesh, weldSurface(dst).mesh);
    const TransferResult r = transferRig(src, dst, markers);
    const RigEvaluation e = evaluateRig(r.character, reference);
    qInfo("m_naked onto m_hero_tunic: deformation mean %.4f max %.3f %%, weight L1 %.4f", e.deformMean, e.deformMax,
          e.weightL1);
    QVERIFY2(e.deformMean <= 0.2530, qPrintable(QString("deformation mean %1 %").arg(e.deformMean)));
    QVERIFY(e.weightL1 <= 0.1225);
}

void TestPartsTransfer::seamCopiesWithOwnWeightsOntoTheirOwnObj() {
    // Point 4's second half: "weld for the correspondence but read the weights for each original vertex from
    // its own part". m_naked split at the hips into body and legs, each part weighted by its own side's joints
    // (splitCharacter with ownSideWeights: the seam's two copies differ), onto its own OBJ. The weld joins the
    // seam (one surface), so the welded source had the body's copy there and both target copies took it (a
    // leg's seam copy with hip 1.00 where its own says thigh 1.00: deformation max 18.2 %, weight L1 0.063).
    const Character whole = loadCharacter(kSamples + "/m_naked.gltf");
    const Character src = rt::splitCharacter(whole, {"thigh_L", "thigh_R"}, true);
    const Character dst = staticCharacter(src);
    QCOMPARE(src.meshes.size(), size_t(2));
    const WeldedSurface ws = weldSurface(src), wd = weldSurface(dst);
    // Since session 20 the rigged source's seam, whose copies differ in weight, is a contact of two parts (its
    // copies kept apart); the static OBJ's seam is one surface, welded as the whole.
    QCOMPARE(ws.partCount, 2);
    QCOMPARE(ws.mesh.vertexCount(), weldSurface(whole).mesh.vertexCount() + ws.keptApart);
    QVERIFY(ws.keptApart >= 8);
    QCOMPARE(wd.partCount, 1);
    QCOMPARE(wd.mesh.vertexCount(), weldSurface(whole).mesh.vertexCount());
    const Eigen::MatrixX3d V = ws.mesh.V;
    const auto nearest = [](const Eigen::MatrixX3d& P, const Eigen::Vector3d& p) {
        Eigen::Index best = 0;
        (P.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
        return static_cast<int>(best);
    };
    MarkerSet markers;
    for (int i = 0; i < V.rows(); i += 23) {  // spread pairs, each vertex onto itself
        MarkerPair p;
        p.source = i;
        p.sourcePosition = V.row(i).transpose();
        p.target = nearest(wd.mesh.V, p.sourcePosition);
        p.targetPosition = wd.mesh.V.row(p.target).transpose();
        markers.pairs.push_back(p);
    }
    const TransferResult r = transferRig(src, dst, markers);
    const RigEvaluation e = evaluateRig(r.character, src);
    qInfo("split m_naked (own-side weights) onto its own OBJ: deformation max %.2e %%, weight L1 %.2e, L1 max %.2e",
          e.deformMax, e.weightL1, e.weightL1Max);
    QVERIFY2(e.weightL1Max <= 0.01, qPrintable(QString("weight L1 max %1").arg(e.weightL1Max)));
    QVERIFY2(e.deformMax <= 0.05, qPrintable(QString("deformation max %1 %").arg(e.deformMax)));
    // The seam's copies differ in the result as they do in the source.
    int differing = 0;
    const auto& upper = r.character.meshes[0], &lower = r.character.meshes[1];
    for (int a = 0; a < upper.vertexCount(); ++a) {
        const int b = nearest(lower.V, upper.V.row(a).transpose());
        if ((lower.V.row(b) - upper.V.row(a)).norm() > 1e-9) continue;
        differing += upper.skin.weights[a].front().joint != lower.skin.weights[b].front().joint;
    }
    QVERIFY2(differing > 0, "no seam vertex keeps a different dominant joint per part");
}

void TestPartsTransfer::seamWeightsDecideTheParts() {
    // A rigged character of two meshes that continue one another (m_naked split at the hips, the seam's
    // vertices in both): one surface when the seam's copies carry the same weights, or weights that differ by
    // less than kPartWeightDifference (8-bit rounding); two parts meeting at the seam when they differ more.
    const Character whole = loadCharacter(kSamples + "/m_naked.gltf");
    const int welded = weldSurface(whole).mesh.vertexCount();
    Character same = rt::splitCharacter(whole, {"thigh_L", "thigh_R"}, false);
    const WeldedSurface ws = weldSurface(same);
    QCOMPARE(ws.partCount, 1);
    QCOMPARE(ws.keptApart, 0);
    QCOMPARE(ws.mesh.vertexCount(), welded);
    // The legs' seam copies: mesh 1's vertices at a position mesh 0 uses too.
    std::vector<int> seam;
    for (int v = 0; v < same.meshes[1].vertexCount(); ++v) {
        const int w = ws.welded(1, v);
        for (int u = 0; u < same.meshes[0].vertexCount() && w >= 0; ++u)
            if (ws.welded(0, u) == w) {
                seam.push_back(v);
                break;
            }
    }
    QVERIFY(seam.size() >= 8);
    const auto reweighted = [&](double by) {
        Character c = same;
        for (int v : seam) {
            auto& list = c.meshes[1].skin.weights[v];
            list.front().weight -= by / 2;
            list.push_back({list.front().joint == 0 ? 1 : 0, by / 2});  // L1 distance `by` from the other copy
        }
        return weldSurface(c);
    };
    QCOMPARE(ws.clusterOf.size(), static_cast<size_t>(ws.mesh.vertexCount()));
    const WeldedSurface rounded = reweighted(0.5 * kPartWeightDifference);
    QCOMPARE(rounded.partCount, 1);
    QCOMPARE(rounded.keptApart, 0);
    QCOMPARE(rounded.clusterOf.size(), static_cast<size_t>(rounded.mesh.vertexCount()));
    const WeldedSurface apart = reweighted(2.0 * kPartWeightDifference);
    QCOMPARE(apart.partCount, 2);
    std::set<int> seamPositions;  // mesh 1 has UV-seam copies of its own on the seam
    for (int v : seam) seamPositions.insert(ws.welded(1, v));
    const int kept = static_cast<int>(seamPositions.size());
    QCOMPARE(apart.keptApart, kept);
    QCOMPARE(apart.mesh.vertexCount(), welded + kept);
    QCOMPARE(apart.mesh.faceCount(), ws.mesh.faceCount());
    for (int v : seam) {  // the two copies: one position cluster, two parts
        const int a = apart.welded(1, v);
        int b = -1;
        for (int u = 0; u < same.meshes[0].vertexCount(); ++u)
            if (ws.welded(0, u) == ws.welded(1, v)) b = apart.welded(0, u);
        QVERIFY(a != b && b >= 0);
        QCOMPARE(apart.clusterOf[a], apart.clusterOf[b]);
        QVERIFY(apart.partOf[a] != apart.partOf[b]);
        QCOMPARE((apart.mesh.V.row(a) - apart.mesh.V.row(b)).norm(), 0.0);
    }
    // A static copy has no weights to tell: one surface.
    QCOMPARE(weldSurface(staticCharacter(rt::splitCharacter(whole, {"thigh_L", "thigh_R"}, true))).partCount, 1);
}

void TestPartsTransfer::partsRigOntoItselfReposed_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("partRoot");
    QTest::addColumn<QString>("turned");
    QTest::addColumn<double>("degrees");
    QTest::newRow("m_naked, legs their own part, apart 30") << "m_naked" << "thigh_L" << "thigh_L" << 30.0;
    QTest::newRow("horse_celtic, the neck its own part, raised 30") << "horse_celtic" << "neck" << "neck" << -30.0;
}

void TestPartsTransfer::partsRigOntoItselfReposed() {
    QFETCH(QString, name);
    QFETCH(QString, partRoot);
    QFETCH(QString, turned);
    QFETCH(double, degrees);
    // A character of parts weighted each to its own side's joints (the seam's copies differ), onto itself
    // re-posed by its own rig: the seam opens in the target, and each part must read its weights from its
    // own part of the source. Welded into one surface (as before session 20) the source's seam kept the body's
    // weights, so the posed source did not open where the target did and the leg's seam vertices took the
    // hip's weights (quality set, m_naked_parts_reposed: deformation max 7.3 %, the horse's 5.3 %).
    const Character whole = loadCharacter(kSamples + "/" + name.toStdString() + ".gltf");
    std::vector<std::string> roots{partRoot.toStdString()};
    if (name == "m_naked") roots.push_back("thigh_R");
    const Character src = rt::splitCharacter(whole, roots, true);
    std::vector<JointTurn> turns{{turned.toStdString(), Eigen::Vector3d::UnitZ(), degrees}};
    if (name == "m_naked") turns.push_back({"thigh_R", Eigen::Vector3d::UnitZ(), -degrees});
    else turns.front().axis = Eigen::Vector3d::UnitX();
    const Character reference = reposeCharacter(src, turns);
    const Character dst = staticCharacter(reference);
    const WeldedSurface ws = weldSurface(src), wr = weldSurface(reference), wd = weldSurface(dst);
    QCOMPARE(ws.partCount, 2);
    // Pairs spread over the body, each source vertex onto its re-posed position.
    MarkerSet markers;
    for (int i = 0; i < ws.mesh.vertexCount(); i += 19) {
        MarkerPair p;
        p.source = i;
        p.sourcePosition = ws.mesh.V.row(i).transpose();
        const Eigen::Vector3d moved = wr.mesh.V.row(wr.weldedOf[ws.originalOf[i]]).transpose();
        p.target = nearestVertex(wd.mesh, moved);
        p.targetPosition = wd.mesh.V.row(p.target).transpose();
        markers.pairs.push_back(p);
    }
    const TransferResult r = transferRig(src, dst, markers);
    const RigEvaluation e = evaluateRig(r.character, reference);
    qInfo("%s parts onto itself re-posed: deformation mean %.3f max %.3f %%, joint max %.3f %%, weight L1 %.4f",
          qPrintable(name), e.deformMean, e.deformMax, e.jointMax, e.weightL1);
    QVERIFY2(e.deformMax <= 0.5, qPrintable(QString("deformation max %1 %").arg(e.deformMax)));
    QVERIFY2(e.weightL1 <= 0.01, qPrintable(QString("weight L1 %1").arg(e.weightL1)));
    QCOMPARE(r.character.meshes.size(), size_t(2));
}

void TestPartsTransfer::piecesOfAnotherBodyKeepTheirJoints() {
    // m_naked split at the hips with own-side weights onto m_pants split alike (the set's m_pants_parts): the
    // two artists' weights cut the hips at other places, so some matches of a piece cross the seam onto the
    // other piece of the source. Each target mesh (97-100 % of its matches on its counterpart, kOwnMeshShare)
    // keeps the joints of its counterpart only. Before: the buttock's body vertices took thigh 0.90
    // (deformation max 16.9 %); then hip (9.05 %: the legs' top band, cut above the source's seam, matched on
    // the body piece alone and kept its hip and spine); now that band takes its own piece's neighbours' weights
    // (5.06 %, as the unsplit pair's 5.08 %: the trousers' hem, the artists' own convention).
    const Character naked = loadCharacter(kSamples + "/m_naked.gltf"), pants = loadCharacter(kSamples + "/m_pants.gltf");
    const std::vector<std::string> roots{"thigh_L", "thigh_R"};
    const Character src = rt::splitCharacter(naked, roots, true), reference = rt::splitCharacter(pants, roots, true);
    const Character dst = staticCharacter(reference);
    const WeldedSurface ws = weldSurface(src), wd = weldSurface(dst);
    MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_m_pants.json", weldSurface(naked).mesh, weldSurface(pants).mesh);
    markers = snapMarkerTargets(snapMarkerSources(markers, ws.mesh), wd.mesh);
    const TransferResult r = transferRig(src, dst, markers);
    QCOMPARE(r.character.meshes.size(), size_t(2));
    for (int m = 0; m < 2; ++m) {
        std::set<int> own;
        for (const auto& list : src.meshes[m].skin.weights)
            for (const Influence& inf : list) own.insert(inf.joint);
        int mixed = 0, kept = 0;  // vertices with both pieces' joints; with the other piece's only (left as they were)
        for (const auto& list : r.character.meshes[m].skin.weights) {
            int a = 0, b = 0;
            for (const Influence& inf : list) (own.count(inf.joint) ? a : b) += inf.weight > 0;
            mixed += a > 0 && b > 0;
            kept += a == 0 && b > 0;
        }
        QVERIFY2(mixed == 0, qPrintable(QString("mesh %1: %2 vertices mix the two pieces' joints").arg(m).arg(mixed)));
        QVERIFY2(kept == 0, qPrintable(QString("mesh %1: %2 vertices with the other piece's joints only").arg(m).arg(kept)));
    }
    const RigEvaluation e = evaluateRig(r.character, reference);
    qInfo("m_naked pieces onto m_pants pieces: deformation mean %.3f max %.3f %%, weight L1 %.4f", e.deformMean,
          e.deformMax, e.weightL1);
    QVERIFY2(e.deformMax <= 5.5, qPrintable(QString("deformation max %1 %").arg(e.deformMax)));
    QVERIFY2(e.deformMean <= 0.14, qPrintable(QString("deformation mean %1 %").arg(e.deformMean)));
}

/// The fill of a piece's vertices left without its joints runs over the welded surface: a strip 3 quads wide
/// whose inner column x = 2 is split in the mesh (a UV seam: the left quads use one copy, the right ones the
/// other). Columns x = 0 (joint 0) and x = 3 (joint 1) keep their weights; x = 1 and both copies at x = 2 are
/// filled, each from its nearest kept column. Filled per mesh vertex, the left copy at x = 2 saw only the left
/// side and took joint 0 from x = 1, its twin joint 1 (the skin tears open at the seam).
void TestPartsTransfer::fillCrossesUvSeams() {
    Mesh m;
    const int rows = 3;
    // Vertex ids: column c (0..3) row r at 3c + r; the right-hand copy of column 2 at 12 + r.
    m.V.resize(15, 3);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < rows; ++r) m.V.row(3 * c + r) << c, r, 0;
    for (int r = 0; r < rows; ++r) m.V.row(12 + r) << 2, r, 0;
    const auto id = [](int c, int r, bool right) { return c == 2 && right ? 12 + r : 3 * c + r; };
    std::vector<Eigen::Vector3i> faces;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r + 1 < rows; ++r) {
            const bool right = c == 2;  // the quads right of the seam use its right-hand copy
            const int a = id(c, r, right), b = id(c + 1, r, false), d = id(c, r + 1, right), e = id(c + 1, r + 1, false);
            faces.emplace_back(a, b, e);
            faces.emplace_back(a, e, d);
        }
    m.F.resize(static_cast<int>(faces.size()), 3);
    for (size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<int>(f)) = faces[f].transpose();
    m.skin.weights.assign(15, {{5, 1.0}});  // a joint of the other piece everywhere
    std::vector<int> weldedOf(15);
    std::vector<char> none(15, 1);
    for (int v = 0; v < 15; ++v) weldedOf[v] = v < 12 ? v : 6 + (v - 12);
    for (int r = 0; r < rows; ++r) {
        m.skin.weights[id(0, r, false)] = {{0, 1.0}};
        m.skin.weights[id(3, r, false)] = {{1, 1.0}};
        none[id(0, r, false)] = none[id(3, r, false)] = 0;
    }
    QCOMPARE(fillAcrossCopies(m, weldedOf, none, 4), 9);
    for (int r = 0; r < rows; ++r) {
        const auto& left = m.skin.weights[id(2, r, false)];
        const auto& right = m.skin.weights[id(2, r, true)];
        QVERIFY2(weightL1(left, right, 6) < 1e-12, qPrintable(QString("row %1: the copies differ by %2").arg(r).arg(weightL1(left, right, 6))));
        QCOMPARE(weightOf(left, 1), 1.0);  // from the nearest kept column, x = 3, across the seam
        QCOMPARE(weightOf(m.skin.weights[id(1, r, false)], 0), 1.0);  // from x = 0
        QCOMPARE(weightOf(left, 5), 0.0);
        QCOMPARE(weightOf(m.skin.weights[id(1, r, false)], 5), 0.0);
    }
}

/// The set's clothes over a body (layerCharacters): the outfit's meshes join the body's, each weight on the body
/// rig's joint of the same name, the outfit's materials after the body's; a layer weighted to a joint the body
/// lacks is refused.
void TestPartsTransfer::layeredOutfitKeepsItsArtistsWeights() {
    const Character body = loadCharacter(kSamples + "/m_naked.gltf"), pants = loadCharacter(kSamples + "/m_pants.gltf");
    const Character layered = layerCharacters(body, pants);
    QCOMPARE(layered.meshes.size(), body.meshes.size() + pants.meshes.size());
    QCOMPARE(layered.materials.size(), body.materials.size() + pants.materials.size());
    const Mesh& layer = layered.meshes.back();
    QCOMPARE(layer.vertexCount(), pants.meshes.back().vertexCount());
    QCOMPARE(layer.material, pants.meshes.back().material + static_cast<int>(body.materials.size()));
    for (int v = 0; v < layer.vertexCount(); ++v)
        for (size_t k = 0; k < layer.skin.weights[v].size(); ++k) {
            const Influence& a = layer.skin.weights[v][k];
            const Influence& b = pants.meshes.back().skin.weights[v][k];
            QCOMPARE(a.weight, b.weight);
            QCOMPARE(layered.skeleton.joints[a.joint].name, pants.skeleton.joints[b.joint].name);
        }
    Character stray = pants;
    stray.skeleton.joints[stray.meshes.back().skin.weights[0].front().joint].name = "not_in_the_body";
    QVERIFY_THROWS_EXCEPTION(InputError, layerCharacters(body, stray));
}

QTEST_GUILESS_MAIN(TestPartsTransfer)
#include "test_parts_transfer.moc"
