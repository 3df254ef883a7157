// The articulated pre-fit (issue 12): the source posed by its own skeleton onto targets in other rest
// poses, with known answers (the source's own rig re-posed: the turns are the answer).
#include <QtTest>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/rig/articulated_prefit.h"
#include "core/rig/rig_evaluation.h"
#include "core/rig/target_maker.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

std::vector<JointTurn> turnsOf(const QString& name, const Character& c);

struct Case {
    Character source, reference, target;
    MarkerSet markers;
};

/// m_naked re-posed by `turns`: the reference (the rig moved), its static copy (the target) and the
/// self marker file with the target side moved along.
Case reposedNaked(const QString& pose) {
    Case c;
    c.source = loadCharacter(kSamples + "/m_naked.gltf");
    const std::vector<JointTurn> turns = turnsOf(pose, c.source);
    const TriMesh src = weldSurface(c.source).mesh;
    c.reference = reposeCharacter(c.source, turns);
    c.target = test::staticCopy(c.reference);
    const MarkerSet self = loadMarkers(kMarkers + "/m_naked_to_m_naked.json", src, src);
    c.markers = moveMarkerTargets(self, weldSurface(c.target).mesh);
    return c;
}

/// A swing of `joint` forward (towards +Z): about the axis across its bone and the facing direction.
JointTurn forwardSwing(const Character& c, const std::string& joint, const std::string& child, double degrees) {
    const Eigen::Vector3d a = c.skeleton.joints[c.skeleton.find(joint)].globalBind.block<3, 1>(0, 3);
    const Eigen::Vector3d b = c.skeleton.joints[c.skeleton.find(child)].globalBind.block<3, 1>(0, 3);
    return {joint, (b - a).cross(Eigen::Vector3d::UnitZ()).normalized(), -degrees};
}

std::vector<JointTurn> turnsOf(const QString& name, const Character& c) {
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), x = Eigen::Vector3d::UnitX();
    if (name == "arms raised 45") return {{"arm_L", z, 45}, {"arm_R", z, -45}};
    if (name == "arms lowered 60") return {{"arm_L", z, -60}, {"arm_R", z, 60}};
    if (name == "legs apart 30") return {{"thigh_L", z, 30}, {"thigh_R", z, -30}};
    if (name == "knee bent 45") return {{"leg_L", x, 45}};
    if (name == "spine bent 30") return {{"spine", x, 30}};
    if (name == "one arm forward") return {forwardSwing(c, "arm_R", "forearm_R", 40), forwardSwing(c, "forearm_R", "hand_R", 30)};
    return {};
}

}  // namespace

class TestPrefit : public QObject {
    Q_OBJECT
private slots:
    void recoversKnownPoses_data();
    void recoversKnownPoses();
    void keepsTheSourceOnItsOwnMesh();
};

void TestPrefit::recoversKnownPoses_data() {
    QTest::addColumn<QString>("pose");
    for (const char* n : {"arms raised 45", "arms lowered 60", "legs apart 30", "knee bent 45", "spine bent 30", "one arm forward"})
        QTest::newRow(n) << QString(n);
}

void TestPrefit::recoversKnownPoses() {
    QFETCH(QString, pose);
    const Case c = reposedNaked(pose);
    const WeldedSurface src = weldSurface(c.source), dst = weldSurface(c.target);
    const ArticulatedPrefitResult fit =
        fitArticulatedPose(c.source.skeleton, src.mesh, weldedWeights(c.source, src), dst.mesh, c.markers);
    QVERIFY(fit.posed);
    // The posed source lies on the target: every joint where the reference has it.
    const double diag = boundingBoxDiagonal(dst.mesh.V);
    const Character posed = poseCharacterBind(c.source, fit.motion, fit.skinning);
    double worst = 0;
    std::string worstJoint;
    for (int j = 0; j < posed.skeleton.jointCount(); ++j) {
        const Eigen::Vector3d a = fit.similarity.block<3, 3>(0, 0) * posed.skeleton.joints[j].globalBind.block<3, 1>(0, 3) +
                                  fit.similarity.block<3, 1>(0, 3);
        const double e = (a - c.reference.skeleton.joints[j].globalBind.block<3, 1>(0, 3)).norm() / diag;
        if (e > worst) worst = e, worstJoint = posed.skeleton.joints[j].name;
    }
    for (int j = 0; j < posed.skeleton.jointCount(); ++j)
        if (fit.turnDegrees[j] > 0) qInfo("  %s %.2f", posed.skeleton.joints[j].name.c_str(), fit.turnDegrees[j]);
    qInfo("%s: rms %.4f -> %.4f, worst joint %s %.3f %% of the diagonal, %d rounds", qPrintable(pose), fit.rmsBefore,
          fit.rmsAfter, worstJoint.c_str(), 100 * worst, fit.iterations);
    QVERIFY2(fit.rmsAfter < 0.2 * fit.rmsBefore, qPrintable(QString("rms %1 -> %2").arg(fit.rmsBefore).arg(fit.rmsAfter)));
    QVERIFY2(worst < 0.01, qPrintable(QString("%1 is %2 % off").arg(worstJoint.c_str()).arg(100 * worst)));
    // The whole transfer then animates like the reference.
    const RigEvaluation e = evaluateRig(transferRig(c.source, c.target, c.markers).character, c.reference);
    qInfo("%s: deform mean %.3f %% max %.3f %%, joints %.3f %%, L1 %.4f", qPrintable(pose), e.deformMean, e.deformMax,
          e.jointMean, e.weightL1);
    QVERIFY2(e.deformMean <= 0.5, qPrintable(QString::number(e.deformMean)));
}

void TestPrefit::keepsTheSourceOnItsOwnMesh() {
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const WeldedSurface src = weldSurface(source);
    const MarkerSet self = loadMarkers(kMarkers + "/m_naked_to_m_naked.json", src.mesh, src.mesh);
    const ArticulatedPrefitResult fit = fitArticulatedPose(source.skeleton, src.mesh, weldedWeights(source, src), src.mesh, self);
    // No joint turns: the source is used as it is.
    double largest = 0;
    for (double d : fit.turnDegrees) largest = std::max(largest, d);
    QCOMPARE(largest, 0.0);
    QVERIFY(!fit.posed);
}

QTEST_GUILESS_MAIN(TestPrefit)
#include "test_prefit.moc"
