// The transfer's local fits and trust tests: cloth standing off the body does not move a joint
// (core/rig/joint_kernel_fit.h), a moved limb does, and on a real dressed sample the joints land nearer the
// artist's; a match where the surfaces touch is trusted at a crease (SkinTransferParams::touchDistance).
#include <QtTest>

#include <cmath>

#include "core/evaluation/rig_evaluation.h"
#include "core/evaluation/target_maker.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/rig/joint_kernel_fit.h"
#include "tests/support/sample_pair.h"

using namespace rt;

namespace {

/// A limb: samples on a cylinder of radius 0.25 about the y axis, y in [0.4, 1.6], all driven by joint 0 at
/// (0, 1, 0); each sample moved by `shift`, and the ones in front (z > 0) also `cloth` along their normal (a
/// garment standing off the front of the leg).
JointSamples limbSamples(const Eigen::Vector3d& shift, double cloth) {
    JointSamples s;
    const int rings = 13, segments = 24;
    for (int r = 0; r < rings; ++r)
        for (int k = 0; k < segments; ++k) {
            const double a = 2 * M_PI * k / segments, y = 0.4 + 1.2 * r / (rings - 1);
            const Eigen::Vector3d n(std::cos(a), 0, std::sin(a));
            const Eigen::Vector3d p = Eigen::Vector3d(0, y, 0) + 0.25 * n;
            s.s.push_back(p);
            s.n.push_back(n);
            s.x.push_back(p + shift + (n.z() > 1e-9 ? cloth : 0.0) * n);
            s.r.push_back(1.0);
        }
    s.W = Eigen::MatrixXd::Ones(s.count(), 1);
    return s;
}

Eigen::Vector3d fitted(const JointSamples& samples, double tangential) {
    SkeletonTransferParams p;
    p.tangentialTranslation = tangential;
    p.kernelNeighbours = 64;
    const JointPositionFit f = fitJointPosition(samples, 0, {}, Eigen::Vector3d(0, 1, 0), p, 1.0);
    return f.placed ? f.position : Eigen::Vector3d::Constant(1e9);
}

}  // namespace

class TestJointFit : public QObject {
    Q_OBJECT
private slots:
    void clothOffTheBodyDoesNotMoveTheJoint();
    void dressedSampleGetsTheArtistsJoints();
    void touchingMatchesAreTrustedAtACrease();
};

void TestJointFit::clothOffTheBodyDoesNotMoveTheJoint() {
    const Eigen::Vector3d joint(0, 1, 0), shift(0.05, 0.1, -0.02);
    const double tangential = SkeletonTransferParams().tangentialTranslation;
    QVERIFY(tangential > 0);
    // A moved limb moves its joint, by either fit, exactly.
    QVERIFY((fitted(limbSamples(shift, 0.0), tangential) - (joint + shift)).norm() < 1e-9);
    QVERIFY((fitted(limbSamples(shift, 0.0), 0.0) - (joint + shift)).norm() < 1e-9);
    // Cloth 0.05 off the front (a fifth of the radius): the full fit takes the joint forward, the fit along
    // the surface keeps it where the limb went.
    const Eigen::Vector3d full = fitted(limbSamples(shift, 0.05), 0.0), along = fitted(limbSamples(shift, 0.05), tangential);
    const double fullError = (full - (joint + shift)).norm(), alongError = (along - (joint + shift)).norm();
    QVERIFY2(fullError > 0.01 && full.z() > joint.z() + shift.z(), qPrintable(QString("full fit off by %1").arg(fullError)));
    QVERIFY2(alongError < 0.05 * fullError, qPrintable(QString("along the surface off by %1 (full %2)").arg(alongError).arg(fullError)));
}

void TestJointFit::dressedSampleGetsTheArtistsJoints() {
    // m_naked onto f_dress (the same body under a dress; the artist's skeleton is the reference): the dress
    // standing off the body moved the joints; measured along the surface they land nearer the artist's
    // (quality set, docs/quality.md: joint mean 0.485 -> 0.416 %, deformation mean 0.382 -> 0.345 %).
    const test::SamplePair pair = test::loadSamplePair("f_dress");
    TransferParams p;
    const RigEvaluation along = evaluateRig(transferRig(pair.source, pair.target, pair.markers, p).character, pair.reference);
    p.skeleton.tangentialTranslation = 0;
    const RigEvaluation full = evaluateRig(transferRig(pair.source, pair.target, pair.markers, p).character, pair.reference);
    const QString text = QString("joint mean %1 -> %2 %, deformation mean %3 -> %4 %")
                             .arg(full.jointMean, 0, 'f', 3).arg(along.jointMean, 0, 'f', 3)
                             .arg(full.deformMean, 0, 'f', 3).arg(along.deformMean, 0, 'f', 3);
    QVERIFY2(along.jointMean < 0.9 * full.jointMean && along.deformMean < 0.95 * full.deformMean, qPrintable(text));
    QVERIFY2(along.jointMean < 0.45 && along.deformMean < 0.36, qPrintable(text));
}

void TestJointFit::touchingMatchesAreTrustedAtACrease() {
    // m_naked onto its own rig with the left knee bent 45 deg (the set's m_naked_knee45; known answer: the rig
    // moved). At the back of the bent knee the posed source and the target touch, but their normals there differ
    // by more than the 45 deg of the trust test: those vertices were inpainted, one of them 1.07 % off (max).
    const std::string samples = RT_SAMPLES_DIR, markers = RT_TEST_DATA_DIR "/markers";
    const Character source = loadCharacter(samples + "/m_naked.gltf");
    const Character reference = reposeCharacter(source, {{"leg_L", Eigen::Vector3d::UnitX(), 45}});
    const Character target = test::staticCopy(reference);
    const TriMesh src = weldSurface(source).mesh;
    const MarkerSet m = moveMarkerTargets(loadMarkers(markers + "/m_naked_to_m_naked.json", src, src), weldSurface(target).mesh);
    TransferParams p;
    const RigEvaluation touching = evaluateRig(transferRig(source, target, m, p).character, reference);
    p.skin.touchDistance = 0;
    const RigEvaluation strict = evaluateRig(transferRig(source, target, m, p).character, reference);
    const QString text = QString("max %1 % (touching trusted), %2 % (not)").arg(touching.deformMax).arg(strict.deformMax);
    QVERIFY2(touching.deformMax < 0.3 && strict.deformMax > 0.6, qPrintable(text));
    QVERIFY2(touching.deformMean <= strict.deformMean + 1e-6, qPrintable(text));
}

QTEST_GUILESS_MAIN(TestJointFit)
#include "test_joint_fit.moc"
