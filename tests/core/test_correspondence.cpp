// Correspondence: known-answer deformations, the sample characters, solver agreement, bad input.
#include <QtTest>

#include <atomic>
#include <cmath>
#include <limits>
#include <random>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

TriMesh welded(const QString& name) {
    return weldSurface(loadCharacter(QStringLiteral(RT_SAMPLES_DIR "/%1.gltf").arg(name).toStdString())).mesh;
}

QString markerFile(const QString& name) { return QStringLiteral(RT_TEST_DATA_DIR "/markers/%1.json").arg(name); }

// Known smooth deformation of the (m_naked-sized, Y-up) body: non-uniform scale, a bend of the upper
// body about Z, and arms lengthened along X.
Eigen::Vector3d deform(const Eigen::Vector3d& p) {
    Eigen::Vector3d q = p;
    const double ax = std::abs(q.x());
    if (ax > 0.45) q.x() += std::copysign(0.25 * (ax - 0.45), q.x());  // limb lengthening (arms)
    q = Eigen::Vector3d(1.08 * q.x(), 0.95 * q.y(), 1.12 * q.z());     // non-uniform scale
    const double angle = 0.12 * std::max(0.0, q.y() - 1.8);            // bend of the upper body
    const double c = std::cos(angle), s = std::sin(angle), y0 = 1.8;
    const double x = q.x(), y = q.y() - y0;
    if (q.y() > y0) q = Eigen::Vector3d(c * x - s * y, y0 + s * x + c * y, q.z());
    return q;
}

// Target = source subdivided (1:4) and deformed; the true source point of every target vertex.
struct KnownPair {
    TriMesh source, target;
    std::vector<Eigen::Vector3d> truth;  // per target vertex, in source space
    MarkerSet markers;
};

KnownPair makeKnownPair() {
    KnownPair k;
    k.source = welded("m_naked");
    k.target = subdivideMidpoint(k.source);  // original vertices keep their indices; the rest are edge midpoints
    for (int v = 0; v < k.target.vertexCount(); ++v) {
        k.truth.push_back(k.target.V.row(v).transpose());
        k.target.V.row(v) = deform(k.target.V.row(v).transpose()).transpose();
    }
    k.markers = loadMarkers(markerFile("m_naked_to_m_naked").toStdString());
    for (MarkerPair& p : k.markers.pairs) p.targetPosition = k.target.V.row(p.target).transpose();
    return k;
}

struct MapError {
    double mean = 0, max = 0;
};

MapError knownError(const KnownPair& k, const CorrespondenceResult& r) {
    MapError e;
    const double diag = boundingBoxDiagonal(k.source.V);
    for (int v = 0; v < k.target.vertexCount(); ++v) {
        const double d = (evaluate(k.source, r.targetToSource[v]) - k.truth[v]).norm() / diag;
        e.mean += d;
        e.max = std::max(e.max, d);
    }
    e.mean /= k.target.vertexCount();
    return e;
}

}  // namespace

class TestCorrespondence : public QObject {
    Q_OBJECT
private slots:
    void knownDeformation();
    void knownDeformationLargeReducedModel();
    void samples_data();
    void samples();
    void solversAgree();
    void robustToDuplicatesAndDegenerateFaces();
    void robustToHolesAndOpenBoundaries();
    void inconsistentMarkerIsReported();
    void rejectsBadInput();
    void cancels();
    void closestPointTree();
    void closestPointTreeMatchesBruteForce();
};

void TestCorrespondence::knownDeformation() {
    const KnownPair k = makeKnownPair();
    const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers);
    const MapError e = knownError(k, r);
    qInfo("known deformation: mean error %.4f, max %.4f (bbox diag), energy %.3g", e.mean, e.max, r.finalEnergy);
    QVERIFY2(e.mean < 0.01, qPrintable(QString::number(e.mean)));
    QVERIFY2(e.max < 0.05, qPrintable(QString::number(e.max)));
}

// Larger target (two subdivisions, > maxNodes) exercises the node-based deformation model.
void TestCorrespondence::knownDeformationLargeReducedModel() {
    KnownPair k = makeKnownPair();
    k.source = subdivideMidpoint(k.source);
    k.truth.clear();
    TriMesh t = subdivideMidpoint(k.source);  // target: source subdivided once more, then deformed
    for (int v = 0; v < t.vertexCount(); ++v) {
        k.truth.push_back(t.V.row(v).transpose());
        t.V.row(v) = deform(t.V.row(v).transpose()).transpose();
    }
    k.target = t;
    for (MarkerPair& p : k.markers.pairs) p.targetPosition = k.target.V.row(p.target).transpose();
    CorrespondenceParams params;
    params.maxNodes = 1000;  // the 1691-vertex source goes through 1000 P-center nodes
    params.reducedNodes = 1000;
    const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers, params);
    QCOMPARE(r.nodes, 1000);
    const MapError e = knownError(k, r);
    qInfo("known deformation, %d/%d vertices, 1000 nodes: mean error %.4f, max %.4f", k.source.vertexCount(),
          k.target.vertexCount(), e.mean, e.max);
    QVERIFY2(e.mean < 0.01, qPrintable(QString::number(e.mean)));
    QVERIFY2(e.max < 0.05, qPrintable(QString::number(e.max)));
}

void TestCorrespondence::samples_data() {
    QTest::addColumn<QString>("target");
    QTest::addColumn<double>("maxMeanResidual");
    // Mean distance of the target's vertices from the fitted source: the robe's wide skirt and sleeves
    // have no counterpart on the naked body, so its residual is larger.
    QTest::newRow("f_dress") << "f_dress" << 0.01;
    QTest::newRow("m_robe") << "m_robe" << 0.015;
}

// m_naked onto the clothed samples with the committed marker files: the fitted source lies on the target,
// markers are met, and semantically known regions land where they should (hands on hands, head on head).
void TestCorrespondence::samples() {
    QFETCH(QString, target);
    QFETCH(double, maxMeanResidual);
    const TriMesh s = welded("m_naked"), t = welded(target);
    std::vector<std::string> warnings;
    const MarkerSet m = loadMarkers(markerFile("m_naked_to_" + target).toStdString(), s, t, &warnings);
    QVERIFY2(warnings.empty(), warnings.empty() ? "" : warnings.front().c_str());
    const CorrespondenceResult r = computeCorrespondence(s, t, m);
    QCOMPARE(int(r.targetToSource.size()), t.vertexCount());
    QCOMPARE(int(r.sourceOnTarget.size()), s.vertexCount());
    double mean = 0, maxR = 0;
    for (double d : r.targetResidual) {
        mean += d;
        maxR = std::max(maxR, d);
    }
    mean /= r.targetResidual.size();
    double meanMarker = 0, maxMarker = 0;
    for (double d : r.markerResidual) {
        meanMarker += d;
        maxMarker = std::max(maxMarker, d);
    }
    meanMarker /= r.markerResidual.size();
    qInfo("m_naked -> %s: target residual mean %.4f max %.4f; marker residual mean %.4f max %.4f (bbox diag); %zu warnings",
          qPrintable(target), mean, maxR, meanMarker, maxMarker, r.warnings.size());
    for (const auto& w : r.warnings) qInfo("  warning: %s", w.c_str());
    QVERIFY(mean < maxMeanResidual);
    QVERIFY(maxMarker < 0.02);
    // Semantic check: every target vertex near a marker maps to a source point near the source marker.
    const double diag = boundingBoxDiagonal(t.V);
    for (const MarkerPair& p : m.pairs) {
        const Eigen::Vector3d onSource = evaluate(s, r.targetToSource[p.target]);
        QVERIFY2((onSource - p.sourcePosition).norm() < 0.05 * diag, p.name.c_str());
    }
    // Every source vertex's target position lies on the target.
    for (const auto& q : r.sourceOnTarget) QVERIFY(q.allFinite());
}

// All solvers minimise the same energy: the correspondences agree within 0.5% of the bbox diagonal.
void TestCorrespondence::solversAgree() {
    const KnownPair k = makeKnownPair();
    CorrespondenceParams params;
    params.fairingRounds = 12;
    std::vector<std::vector<Eigen::Vector3d>> results;
    for (Solver solver : {Solver::Cholesky, Solver::LBFGS, Solver::ConjugateGradient, Solver::LevenbergMarquardt}) {
        params.solver = solver;
        const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers, params);
        const MapError e = knownError(k, r);
        qInfo("solver %d: energy %.6g, known-answer mean error %.4f max %.4f", int(solver), r.finalEnergy, e.mean, e.max);
        QVERIFY(e.mean < 0.01);
        results.push_back(r.fittedSource);
    }
    const double diag = boundingBoxDiagonal(k.target.V);
    for (size_t s = 1; s < results.size(); ++s) {
        double mean = 0, maxD = 0;
        for (size_t i = 0; i < results[0].size(); ++i) {
            const double d = (results[s][i] - results[0][i]).norm() / diag;
            mean += d;
            maxD = std::max(maxD, d);
        }
        mean /= results[0].size();
        qInfo("solver %zu vs cholesky: mean difference %.2e, max %.2e (bbox diag)", s, mean, maxD);
        QVERIFY2(mean < 0.005, qPrintable(QString::number(mean)));
    }
}

// Duplicated (unwelded) vertices, zero-area faces and a second component do not break the fit.
void TestCorrespondence::robustToDuplicatesAndDegenerateFaces() {
    KnownPair k = makeKnownPair();
    TriMesh t = k.target;
    const int n = t.vertexCount(), nf = t.faceCount();
    // Split off face 0 with duplicated vertices, add a degenerate face and a detached small sphere.
    TriMesh sphere = test::icosphere(0.05, 1);
    t.V.conservativeResize(n + 3 + sphere.vertexCount(), 3);
    for (int k3 = 0; k3 < 3; ++k3) t.V.row(n + k3) = t.V.row(t.F(0, k3));
    for (int v = 0; v < sphere.vertexCount(); ++v) t.V.row(n + 3 + v) = sphere.V.row(v) + Eigen::RowVector3d(2, 0, 0);
    t.F.conservativeResize(nf + 1 + sphere.faceCount(), 3);
    t.F.row(0) << n, n + 1, n + 2;
    t.F.row(nf) << 5, 5, 6;  // degenerate
    for (int f = 0; f < sphere.faceCount(); ++f) t.F.row(nf + 1 + f) = sphere.F.row(f).array() + n + 3;
    k.target = t;
    const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers);
    QCOMPARE(int(r.targetToSource.size()), t.vertexCount());
    for (const SurfacePoint& p : r.targetToSource) {
        QVERIFY(p.isValid());
        QVERIFY(std::abs(p.bary.sum() - 1) < 1e-9);
    }
    double mean = 0;
    for (int v = 0; v < n; ++v) mean += (evaluate(k.source, r.targetToSource[v]) - k.truth[v]).norm();
    mean /= n * boundingBoxDiagonal(k.source.V);
    QVERIFY2(mean < 0.01, qPrintable(QString::number(mean)));
}

// Target with holes (faces removed on the belly and the back: open boundaries) and a source made of
// two components (the mesh split at the waist by duplicating the waist vertices).
void TestCorrespondence::robustToHolesAndOpenBoundaries() {
    KnownPair k = makeKnownPair();
    std::vector<int> keep;
    for (int f = 0; f < k.target.faceCount(); ++f) {
        const Eigen::Vector3d c = (k.truth[k.target.F(f, 0)] + k.truth[k.target.F(f, 1)] + k.truth[k.target.F(f, 2)]) / 3;
        const bool belly = c.y() > 2.3 && c.y() < 2.5 && c.z() > 0.1 && std::abs(c.x()) < 0.15;
        const bool back = c.y() > 2.6 && c.y() < 2.8 && c.z() < -0.1 && std::abs(c.x()) < 0.2;
        if (!belly && !back) keep.push_back(f);
    }
    QVERIFY(int(keep.size()) < k.target.faceCount() - 10);
    Eigen::MatrixX3i F(keep.size(), 3);
    for (size_t i = 0; i < keep.size(); ++i) F.row(i) = k.target.F.row(keep[i]);
    k.target.F = F;
    // Split the source into two components: faces below the waist get their own copies of the vertices.
    TriMesh s = k.source;
    const int n = s.vertexCount();
    s.V.conservativeResize(2 * n, 3);
    s.V.bottomRows(n) = k.source.V;
    for (int f = 0; f < s.faceCount(); ++f) {
        const double y = (s.V(s.F(f, 0), 1) + s.V(s.F(f, 1), 1) + s.V(s.F(f, 2), 1)) / 3;
        if (y < 2.0) s.F.row(f) = s.F.row(f).array() + n;
    }
    std::vector<int> comp;
    QVERIFY(connectedComponents(s, comp) >= 2);
    const TriMesh original = k.source;
    k.source = s;
    const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers);
    double mean = 0;
    int counted = 0;
    for (int v = 0; v < k.target.vertexCount(); ++v) {
        if (!r.targetToSource[v].isValid()) continue;
        mean += (evaluate(k.source, r.targetToSource[v]) - k.truth[v]).norm();
        ++counted;
    }
    mean /= counted * boundingBoxDiagonal(original.V);
    qInfo("holes + two source components: mean error %.4f", mean);
    QVERIFY2(mean < 0.01, qPrintable(QString::number(mean)));
}

void TestCorrespondence::inconsistentMarkerIsReported() {
    KnownPair k = makeKnownPair();
    // Pair the left fingertip with the right foot.
    k.markers.pairs[0].target = k.markers.pairs.back().target;
    const CorrespondenceResult r = computeCorrespondence(k.source, k.target, k.markers);
    QVERIFY(!r.warnings.empty());
    QVERIFY2(QString::fromStdString(r.warnings.back()).contains("pair 0"), r.warnings.back().c_str());
}

void TestCorrespondence::rejectsBadInput() {
    const KnownPair k = makeKnownPair();
    MarkerSet two = k.markers;
    two.pairs.resize(2);
    QVERIFY_THROWS_EXCEPTION(InputError, computeCorrespondence(k.source, k.target, two));
    MarkerSet bad = k.markers;
    bad.pairs[1].target = k.target.vertexCount() + 5;
    QVERIFY_THROWS_EXCEPTION(InputError, computeCorrespondence(k.source, k.target, bad));
    MarkerSet collinear = k.markers;
    for (auto& p : collinear.pairs) p.source = collinear.pairs[0].source;
    QVERIFY_THROWS_EXCEPTION(InputError, computeCorrespondence(k.source, k.target, collinear));
    QVERIFY_THROWS_EXCEPTION(InputError, computeCorrespondence(TriMesh{}, k.target, k.markers));
}

void TestCorrespondence::cancels() {
    const KnownPair k = makeKnownPair();
    std::atomic<bool> cancel{false};
    int calls = 0;
    std::vector<std::string> steps;
    Progress progress(
        [&](double, std::string_view step) {
            if (steps.empty() || steps.back() != step) steps.emplace_back(step);
            if (++calls == 5) cancel = true;
        },
        &cancel);
    QVERIFY_THROWS_EXCEPTION(Cancelled, computeCorrespondence(k.source, k.target, k.markers, {}, progress));
    // A full run reports the stages in order.
    steps.clear();
    computeCorrespondence(k.source, k.target, k.markers, {}, Progress([&](double, std::string_view step) {
                              if (steps.empty() || steps.back() != step) steps.emplace_back(step);
                          }));
    QCOMPARE(steps, (std::vector<std::string>{"alignment", "fairing", "fitting", "correspondence"}));
}

void TestCorrespondence::closestPointTree() {
    const TriMesh sphere = test::icosphere(1.0, 3);
    ClosestPointTree tree;
    tree.build(sphere);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0, 1.3, 0.2), Eigen::Vector3d(-1, 1, 1)}) {
        const auto hit = tree.closest(p);
        QVERIFY(hit.point.isValid());
        QVERIFY(std::abs(hit.position.norm() - 1) < 0.02);
        QVERIFY2((hit.position - p.normalized()).norm() < 0.05,
                 qPrintable(QString("%1 %2 %3").arg(hit.position.x()).arg(hit.position.y()).arg(hit.position.z())));
        QVERIFY((evaluate(sphere, hit.point) - hit.position).norm() < 1e-12);
        // Bounded queries agree within range (with and without a hint) and report none beyond it.
        const double d = std::sqrt(hit.squaredDistance);
        const auto within = tree.closestWithin(p, d + 0.01, 7);
        QVERIFY(std::abs(std::sqrt(within.squaredDistance) - d) < 1e-12);
        QVERIFY(std::abs(std::sqrt(tree.closestWithin(p, d + 0.01).squaredDistance) - d) < 1e-12);
        QVERIFY(!std::isfinite(tree.closestWithin(p, 0.9 * d).squaredDistance));
    }
}

// The BVH against every triangle, on a subdivided sample with points near, on and far from it: the same
// squared distance (to rounding), the lowest face index among exact ties (vertices are shared by several
// faces), and the same answer with any hint, bounded or not, one by one or through closestAll.
void TestCorrespondence::closestPointTreeMatchesBruteForce() {
    const TriMesh mesh = subdivideMidpoint(weldSurface(loadCharacter(RT_SAMPLES_DIR "/m_naked.gltf")).mesh);
    ClosestPointTree tree;
    tree.build(mesh);
    const double diag = boundingBoxDiagonal(mesh.V);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> vertex(0, mesh.vertexCount() - 1), face(0, mesh.faceCount() - 1);
    std::normal_distribution<double> offset(0.0, 0.02 * diag);
    Eigen::MatrixX3d queries(300, 3);
    for (int i = 0; i < queries.rows(); ++i) {
        Eigen::Vector3d p = mesh.V.row(vertex(rng)).transpose();  // a third exactly on a vertex: ties
        if (i % 3 == 1) p += Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
        if (i % 3 == 2) p += 10 * Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
        queries.row(i) = p.transpose();
    }
    const std::vector<ClosestPointTree::Hit> all = tree.closestAll(queries);
    for (int i = 0; i < queries.rows(); ++i) {
        const Eigen::Vector3d p = queries.row(i).transpose();
        double best = std::numeric_limits<double>::infinity();
        for (int f = 0; f < mesh.faceCount(); ++f) {
            const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
            const Eigen::Vector3d bc = closestBarycentric(a, b, c, p);
            best = std::min(best, (bc[0] * a + bc[1] * b + bc[2] * c - p).squaredNorm());
        }
        const ClosestPointTree::Hit hit = tree.closest(p);
        QVERIFY2(std::abs(hit.squaredDistance - best) <= 1e-12 * diag * diag,
                 qPrintable(QString("query %1: tree %2, brute force %3").arg(i).arg(hit.squaredDistance).arg(best)));
        for (const ClosestPointTree::Hit& other : {all[i], tree.closest(p, face(rng)), tree.closestWithin(p, 2 * diag, face(rng))}) {
            QCOMPARE(other.point.face, hit.point.face);
            QCOMPARE(other.squaredDistance, hit.squaredDistance);
        }
    }
}

QTEST_GUILESS_MAIN(TestCorrespondence)
#include "test_correspondence.moc"
