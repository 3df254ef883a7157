// The articulated pre-fit (issue 12): the source posed by its own skeleton onto targets in other rest
// poses, with known answers (the source's own rig re-posed: the turns are the answer).
#include <QtTest>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/markers/suggest_markers.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/rig/articulated_prefit.h"
#include "core/evaluation/rig_evaluation.h"
#include "core/evaluation/target_maker.h"
#include "tests/support/shapes.h"

using namespace rt;

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

std::vector<JointTurn> turnsOf(const QString& name, const Character& c);

struct Scores {
    RigEvaluation method, closest, nearest;
};

/// The method and both baselines of issue 12 (closest point; nearest-vertex copy keeping the skeleton).
Scores scoreAll(const Character& source, const Character& target, const Character& reference, const MarkerSet& m) {
    Scores s;
    TransferParams p;
    s.method = evaluateRig(transferRig(source, target, m, p).character, reference);
    p.baseline = true;
    s.closest = evaluateRig(transferRig(source, target, m, p).character, reference);
    p.baseline = false;
    p.nearestCopyBaseline = true;
    s.nearest = evaluateRig(transferRig(source, target, m, p).character, reference);
    return s;
}

/// Issue 12's bounds for one case: mean <= 0.5 %, max <= 5 %, joint mean <= 0.5 %, weight L1 <= 0.15, and
/// lower mean and max than both baselines.
QString missedBounds(const Scores& s) {
    QStringList miss;
    const RigEvaluation& m = s.method;
    if (m.deformMean > 0.5) miss << QString("mean %1").arg(m.deformMean);
    if (m.deformMax > 5) miss << QString("max %1").arg(m.deformMax);
    if (m.jointMean > 0.5) miss << QString("joint %1").arg(m.jointMean);
    if (m.weightL1 > 0.15) miss << QString("L1 %1").arg(m.weightL1);
    for (const RigEvaluation* b : {&s.closest, &s.nearest})
        if (!(m.deformMean < b->deformMean && m.deformMax < b->deformMax))
            miss << QString("baseline %1/%2").arg(b->deformMean).arg(b->deformMax);
    return miss.join(", ");
}

struct Case {
    Character source, reference, target;
    MarkerSet markers;
};

/// The sample `name` (loaded as `source`) re-posed by `turns`: the reference (the rig moved), its static copy
/// (the target) and the sample's self marker file with the target side moved along.
Case reposedSample(const Character& source, const std::string& name, const std::vector<JointTurn>& turns) {
    Case c;
    c.source = source;
    const TriMesh src = weldSurface(c.source).mesh;
    c.reference = reposeCharacter(c.source, turns);
    c.target = test::staticCopy(c.reference);
    const MarkerSet self = loadMarkers(kMarkers + "/" + name + "_to_" + name + ".json", src, src);
    c.markers = moveMarkerTargets(self, weldSurface(c.target).mesh);
    return c;
}

/// m_naked re-posed by the turns named `pose` (turnsOf).
Case reposedNaked(const QString& pose) {
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    return reposedSample(source, "m_naked", turnsOf(pose, source));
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
    void reposedHorseMeetsTheBounds_data();
    void reposedHorseMeetsTheBounds();
    void posedHumansBeatTheBaselines_data();
    void posedHumansBeatTheBaselines();
    void anotherBreedMeetsTheBounds();
    void recoversBoneLengthsNotAScale_data();
    void recoversBoneLengthsNotAScale();
    void keepsBoneLengthsOnAnotherOutfit();
    void hiddenLegsKeepLengthsBothSidesAgreeOn();
    void hiddenLegsTurnAtTheirTop();
    void armSwingIsNotSpreadOverTheSpine();
    void manyPairsStillPullTheLimbs();
    void farPairsFreeTheirLimbForTheSearch();
    void droppedTurnsAreMadeUpFor_data();
    void droppedTurnsAreMadeUpFor();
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

void TestPrefit::reposedHorseMeetsTheBounds_data() {
    QTest::addColumn<QString>("pose");
    QTest::newRow("hind legs back 30") << "hind";
    QTest::newRow("neck raised 30") << "neck up";
    QTest::newRow("neck lowered 30") << "neck down";
    // No marker on the tail (the committed pairs have none): the fit alone left it hanging, its end took
    // tail4's weights, max 17.9 %; the limb search for the limbs no marker reaches raises it first.
    QTest::newRow("tail raised 45") << "tail up";
}

void TestPrefit::reposedHorseMeetsTheBounds() {
    QFETCH(QString, pose);
    const Character horse = loadCharacter(kSamples + "/horse_celtic.gltf");
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    std::vector<JointTurn> turns;
    if (pose == "hind") turns = {{"l_thigh", x, 30}, {"r_thigh", x, 30}};
    if (pose == "neck up") turns = {{"neck", x, -30}};
    if (pose == "neck down") turns = {{"neck", x, 30}};
    if (pose == "tail up") turns = {{"tail_base", x, 45}};
    const Case c = reposedSample(horse, "horse_celtic", turns);
    const Character &reference = c.reference, &target = c.target;
    const MarkerSet& markers = c.markers;
    const Scores s = scoreAll(horse, target, reference, markers);
    qInfo("%s: %.3f / %.3f %%, joints %.3f %%, L1 %.4f; closest %.3f / %.3f, nearest %.3f / %.3f", qPrintable(pose),
          s.method.deformMean, s.method.deformMax, s.method.jointMean, s.method.weightL1, s.closest.deformMean,
          s.closest.deformMax, s.nearest.deformMean, s.nearest.deformMax);
    const QString miss = missedBounds(s);
    QVERIFY2(miss.isEmpty(), qPrintable(miss));
    if (pose != "tail up") return;
    TransferParams without;
    without.unmarkedLimbs.enabled = false;
    const TransferResult r = transferRig(horse, target, markers, without), with = transferRig(horse, target, markers);
    const RigEvaluation e = evaluateRig(r.character, reference);
    qInfo("without the search: %.3f / %.3f %%", e.deformMean, e.deformMax);
    QVERIFY(e.deformMax > 10.0);
    QVERIFY(std::abs(with.prefit.turnDegrees[horse.skeleton.find("tail_base")] - 45.0) < 10.0);
    bool said = false;
    for (const std::string& w : with.warnings) said = said || w.find("first fit left far off, first (degrees): tail_base") != std::string::npos;
    QVERIFY(said);
}

void TestPrefit::droppedTurnsAreMadeUpFor_data() {
    QTest::addColumn<QString>("pose");
    QTest::newRow("m_naked arms 60 below level") << "arms 60 below level";
    QTest::newRow("m_naked arms raised 45") << "arms raised 45";
    QTest::newRow("horse_celtic hind legs back 30") << "hind";
}

/// The turns within the dead zone are dropped before the last refinement, so the joints below them make up
/// for them (ArticulatedPrefitParams::refitAfterZones). Dropped only at the end, a small turn the fit gave a
/// clavicle or a pelvis left what it carries that much off: the arms lowered 60 deg played 0.30 % mean, the
/// horse's hind legs swung back 30 deg 2.6 % max (the test set's cases; here with the same markers).
void TestPrefit::droppedTurnsAreMadeUpFor() {
    QFETCH(QString, pose);
    Case c;
    if (pose == "hind") {
        const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
        c = reposedSample(loadCharacter(kSamples + "/horse_celtic.gltf"), "horse_celtic", {{"l_thigh", x, 30}, {"r_thigh", x, 30}});
    } else if (pose == "arms 60 below level") {  // the test set's arms_down60: from the T-pose, lowered straight
        const Character source = loadCharacter(kSamples + "/m_naked.gltf");
        std::vector<JointTurn> turns = tPoseTurns(source);
        turns.push_back({"arm_L", Eigen::Vector3d::UnitZ(), -60});
        turns.push_back({"arm_R", Eigen::Vector3d::UnitZ(), 60});
        c = reposedSample(source, "m_naked", turns);
    } else {
        c = reposedNaked(pose);
    }
    TransferParams atTheEnd;
    atTheEnd.prefit.refitAfterZones = false;
    const RigEvaluation a = evaluateRig(transferRig(c.source, c.target, c.markers).character, c.reference);
    const RigEvaluation b = evaluateRig(transferRig(c.source, c.target, c.markers, atTheEnd).character, c.reference);
    qInfo("%s: %.3f / %.3f %% (refined after the zones), %.3f / %.3f %% (zones at the end)", qPrintable(pose), a.deformMean,
          a.deformMax, b.deformMean, b.deformMax);
    QVERIFY(a.deformMean < 0.7 * b.deformMean);
    QVERIFY(a.deformMax < b.deformMax);
}

void TestPrefit::posedHumansBeatTheBaselines_data() { recoversKnownPoses_data(); }

void TestPrefit::posedHumansBeatTheBaselines() {
    QFETCH(QString, pose);
    const Case c = reposedNaked(pose);
    const QString miss = missedBounds(scoreAll(c.source, c.target, c.reference, c.markers));
    QVERIFY2(miss.isEmpty(), qPrintable(miss));
}

void TestPrefit::anotherBreedMeetsTheBounds() {
    // horse_celtic onto horse_tessalian (the artist's own rig of the same skeleton is the reference): the
    // frames of the spine (several children, zero-length femur bones) used to turn 17°, mean 1.58 %.
    const Character source = loadCharacter(kSamples + "/horse_celtic.gltf");
    const Character target = loadCharacter(kSamples + "/horse_tessalian.obj");
    const Character reference = loadCharacter(kSamples + "/horse_tessalian.gltf");
    const MarkerSet markers = loadMarkers(kMarkers + "/horse_celtic_to_horse_tessalian.json", weldSurface(source).mesh,
                                          weldSurface(target).mesh);
    const Scores s = scoreAll(source, target, reference, markers);
    qInfo("horse_tessalian: %.3f / %.3f %%, joints %.3f %%, L1 %.4f; closest %.3f / %.3f, nearest %.3f / %.3f",
          s.method.deformMean, s.method.deformMax, s.method.jointMean, s.method.weightL1, s.closest.deformMean,
          s.closest.deformMax, s.nearest.deformMean, s.nearest.deformMax);
    QVERIFY2(s.method.deformMean <= 0.05, qPrintable(QString::number(s.method.deformMean)));
    QVERIFY2(s.method.deformMax <= 1.0, qPrintable(QString::number(s.method.deformMax)));
    QVERIFY(s.method.jointMean <= 0.5 && s.method.weightL1 <= 0.15);
    QVERIFY(s.method.deformMean < s.closest.deformMean && s.method.deformMax < s.closest.deformMax);
}

void TestPrefit::recoversBoneLengthsNotAScale_data() {
    QTest::addColumn<QString>("sample");
    QTest::addColumn<double>("factor");
    QTest::newRow("m_naked limbs and torso x0.7") << "m_naked" << 0.7;
    QTest::newRow("m_naked limbs and torso x1.4") << "m_naked" << 1.4;
    QTest::newRow("horse_celtic legs and neck x0.7") << "horse_celtic" << 0.7;
}

void TestPrefit::recoversBoneLengthsNotAScale() {
    // Some bones rescaled (the rest, hands, feet, pelvis, neck or hooves, kept): under the strong prior the
    // similarity's scale takes up most of the change (posed nothing before the lengths were probed: joints
    // 2.5 % off, mean 0.56 %). The probed lengths are the answer, the similarity stays a rigid motion.
    QFETCH(QString, sample);
    QFETCH(double, factor);
    const Character source = loadCharacter(kSamples + "/" + sample.toStdString() + ".gltf");
    const std::vector<std::string> bones =
        sample == "m_naked" ? std::vector<std::string>{"forearm_L", "forearm_R", "hand_L", "hand_R", "leg_L", "leg_R",
                                                       "foot_L", "foot_R", "spine1", "chest"}
                            : std::vector<std::string>{"l_forearm", "l_hand", "r_forearm", "r_hand", "neck1", "neck2"};
    std::vector<std::pair<std::string, double>> factors;
    for (const std::string& b : bones) factors.emplace_back(b, factor);
    const Character reference = rescaleBones(source, factors);
    const Character target = test::staticCopy(reference);
    const TriMesh src = weldSurface(source).mesh;
    const std::string self = kMarkers + "/" + sample.toStdString() + "_to_" + sample.toStdString() + ".json";
    const MarkerSet markers = moveMarkerTargets(loadMarkers(self, src, src), weldSurface(target).mesh);
    const WeldedSurface ws = weldSurface(source), wt = weldSurface(target);
    const ArticulatedPrefitResult fit =
        fitArticulatedPose(source.skeleton, ws.mesh, weldedWeights(source, ws), wt.mesh, markers);
    const double scale = std::cbrt(fit.similarity.block<3, 3>(0, 0).determinant());
    qInfo("similarity scale %.4f", scale);
    QVERIFY2(std::abs(scale - 1) < 0.01, qPrintable(QString::number(scale)));
    for (int j = 0; j < source.skeleton.jointCount(); ++j) {
        const std::string& name = source.skeleton.joints[j].name;
        const bool changed = std::find(bones.begin(), bones.end(), name) != bones.end();
        const double expected = changed ? factor : 1.0;
        QVERIFY2(std::abs(fit.lengthFactor[j] - expected) < 0.02 * expected,
                 qPrintable(QString("%1: %2, expected %3").arg(name.c_str()).arg(fit.lengthFactor[j]).arg(expected)));
    }
    const Scores s = scoreAll(source, target, reference, markers);
    qInfo("%.3f / %.3f %%, joints %.3f %%, L1 %.4f", s.method.deformMean, s.method.deformMax, s.method.jointMean,
          s.method.weightL1);
    const QString miss = missedBounds(s);
    QVERIFY2(miss.isEmpty(), qPrintable(miss));
}

void TestPrefit::keepsBoneLengthsOnAnotherOutfit() {
    // f_dress and m_robe share m_naked's skeleton (the artists' rigs have its bone lengths): the different
    // body (a woman's shoulders, a robe) must not read as other bones. Probed lengths that explain little
    // of the residual, one by one or all together, are dropped.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const WeldedSurface ws = weldSurface(source);
    for (const char* name : {"f_dress", "m_robe", "f_armor_dress", "m_hero_tunic"}) {
        const Character target = loadCharacter(kSamples + "/" + name + ".obj");
        const WeldedSurface wt = weldSurface(target);
        const MarkerSet markers = loadMarkers(kMarkers + "/m_naked_to_" + name + ".json", ws.mesh, wt.mesh);
        const ArticulatedPrefitResult fit =
            fitArticulatedPose(source.skeleton, ws.mesh, weldedWeights(source, ws), wt.mesh, markers);
        for (int j = 0; j < source.skeleton.jointCount(); ++j)
            QVERIFY2(fit.lengthFactor[j] == 1.0,
                     qPrintable(QString("%1 %2: %3").arg(name).arg(source.skeleton.joints[j].name.c_str()).arg(fit.lengthFactor[j])));
    }
}

void TestPrefit::hiddenLegsKeepLengthsBothSidesAgreeOn() {
    // f_dress's legs x1.4 (its artist's rig, thighs and shins): under the skirt the legs' own geometry is not
    // on the target, so only the markers (hips, knees, heels, toes) say how long they are. Both sides agree:
    // the lengths are kept (the rule before session 7, `lengthTrust`, dropped them: joints 3 % off). A wrong
    // pair on one side (the left knee's target on the left heel) is not mirrored: that side's thigh does
    // not take the wrong length.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Character artist = loadCharacter(kSamples + "/f_dress.gltf");
    const std::vector<std::string> legs = {"leg_L", "leg_R", "foot_L", "foot_R"};
    std::vector<std::pair<std::string, double>> factors;
    for (const std::string& b : legs) factors.emplace_back(b, 1.4);
    const Character target = test::staticCopy(rescaleBones(artist, factors));
    const WeldedSurface ws = weldSurface(source), wt = weldSurface(target);
    const MarkerSet markers = moveMarkerTargets(
        loadMarkers(kMarkers + "/m_naked_to_f_dress.json", ws.mesh, weldSurface(artist).mesh), wt.mesh);
    const auto factorOf = [&](const ArticulatedPrefitResult& fit, const std::string& bone) {
        return fit.lengthFactor[source.skeleton.find(bone)];
    };
    const std::vector<std::vector<Influence>> weights = weldedWeights(source, ws);
    const ArticulatedPrefitResult fit = fitArticulatedPose(source.skeleton, ws.mesh, weights, wt.mesh, markers);
    for (const std::string& b : legs) {
        qInfo("%s: %.3f", b.c_str(), factorOf(fit, b));
        QVERIFY2(std::abs(factorOf(fit, b) - 1.4) < 0.1, qPrintable(QString("%1: %2").arg(b.c_str()).arg(factorOf(fit, b))));
    }
    ArticulatedPrefitParams strict;
    strict.lengthTrust = true;
    const ArticulatedPrefitResult old = fitArticulatedPose(source.skeleton, ws.mesh, weights, wt.mesh, markers, strict);
    for (const std::string& b : legs) QCOMPARE(factorOf(old, b), 1.0);

    MarkerSet wrong = markers;
    int knee = -1, heel = -1;
    for (int m = 0; m < wrong.size(); ++m) {
        if (wrong.pairs[m].name == "knee_L") knee = m;
        if (wrong.pairs[m].name == "heel_L") heel = m;
    }
    QVERIFY(knee >= 0 && heel >= 0);
    wrong.pairs[knee].target = wrong.pairs[heel].target;
    wrong.pairs[knee].targetPosition = wrong.pairs[heel].targetPosition;
    const ArticulatedPrefitResult bad = fitArticulatedPose(source.skeleton, ws.mesh, weights, wt.mesh, wrong);
    qInfo("wrong left knee pair: thigh_L %.3f, thigh_R %.3f", factorOf(bad, "leg_L"), factorOf(bad, "leg_R"));
    QVERIFY(factorOf(bad, "leg_L") < 1.5);
}

void TestPrefit::hiddenLegsTurnAtTheirTop() {
    // f_dress's own rig with the legs apart 12 deg each (thighs; its feet below the skirt move out with them),
    // m_naked's committed pairs moved along. The thighs' and shins' own geometry is under the skirt, so the trust
    // test undoes their turns, and the feet then lie off their pairs: ArticulatedPrefitParams::hiddenChainTop
    // turns the thighs again (the tops of the hidden chains), with the shins at their bind rotations and the
    // skirt's residuals left out, so the feet's pairs and surface say the turn.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Character artist = loadCharacter(kSamples + "/f_dress.gltf");
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Character reference = reposeCharacter(artist, {{"thigh_L", z, 12.0}, {"thigh_R", z, -12.0}});
    const Character target = test::staticCopy(reference);
    const WeldedSurface ws = weldSurface(source), wt = weldSurface(target);
    const MarkerSet markers = moveMarkerTargets(
        loadMarkers(kMarkers + "/m_naked_to_f_dress.json", ws.mesh, weldSurface(artist).mesh), wt.mesh);
    const std::vector<std::vector<Influence>> weights = weldedWeights(source, ws);
    const auto turn = [&](const ArticulatedPrefitResult& fit, const std::string& joint) {
        return fit.turnDegrees[source.skeleton.find(joint)];
    };
    ArticulatedPrefitParams on = transferPrefit(), off = on;
    QVERIFY(on.hiddenChainTop);
    off.hiddenChainTop = false;
    const ArticulatedPrefitResult with = fitArticulatedPose(source.skeleton, ws.mesh, weights, wt.mesh, markers, on);
    const ArticulatedPrefitResult without = fitArticulatedPose(source.skeleton, ws.mesh, weights, wt.mesh, markers, off);
    for (const char* j : {"thigh_L", "thigh_R", "leg_L", "leg_R"})
        qInfo("%s: %.1f deg (%.1f without the rule)", j, turn(with, j), turn(without, j));
    for (const char* j : {"thigh_L", "thigh_R"}) {
        QVERIFY2(std::abs(turn(with, j) - 12.0) < 1.5, j);
        QCOMPARE(turn(without, j), 0.0);
    }
    for (const char* j : {"leg_L", "leg_R"}) QCOMPARE(turn(with, j), 0.0);

    // The whole transfer: lower mean deformation and joint error against the artist's rig moved the same way.
    TransferParams p;
    const RigEvaluation a = evaluateRig(transferRig(source, target, markers, p).character, reference);
    p.prefit.hiddenChainTop = false;
    const RigEvaluation b = evaluateRig(transferRig(source, target, markers, p).character, reference);
    qInfo("deformation mean %.3f / %.3f %%, joints %.3f / %.3f %% (with / without the rule)", a.deformMean, b.deformMean,
          a.jointMean, b.jointMean);
    QVERIFY(a.deformMean < 0.8 * b.deformMean);
    QVERIFY(a.jointMean < b.jointMean);
}

void TestPrefit::armSwingIsNotSpreadOverTheSpine() {
    // Both upper arms swung 60 deg forward, nothing else: the answer turns the upper arms alone. A strong
    // prior at the selection (1e-2, before session 7) spread the swing over the spine and the shoulders
    // (spine1 12 deg, chest 12 deg, upper arms 55 deg): two joints turned by half cost half as much.
    Case c;
    c.source = loadCharacter(kSamples + "/m_naked.gltf");
    // As the set's m_naked_arms_fwd60 (tools/test_set.cpp): about the body's left-right axis.
    c.reference = reposeCharacter(c.source, {{"arm_L", Eigen::Vector3d::UnitX(), -60}, {"arm_R", Eigen::Vector3d::UnitX(), -60}});
    c.target = test::staticCopy(c.reference);
    const TriMesh srcMesh = weldSurface(c.source).mesh;
    c.markers = moveMarkerTargets(loadMarkers(kMarkers + "/m_naked_to_m_naked.json", srcMesh, srcMesh),
                                  weldSurface(c.target).mesh);
    const WeldedSurface src = weldSurface(c.source), dst = weldSurface(c.target);
    const std::vector<std::vector<Influence>> weights = weldedWeights(c.source, src);
    const auto turn = [&](const ArticulatedPrefitResult& fit, const char* joint) {
        return fit.turnDegrees[c.source.skeleton.find(joint)];
    };
    const ArticulatedPrefitResult fit = fitArticulatedPose(c.source.skeleton, src.mesh, weights, dst.mesh, c.markers);
    qInfo("spine %.1f spine1 %.1f chest %.1f arm_L %.1f arm_R %.1f", turn(fit, "spine"), turn(fit, "spine1"),
          turn(fit, "chest"), turn(fit, "arm_L"), turn(fit, "arm_R"));
    for (const char* j : {"spine", "spine1", "chest"}) QVERIFY2(turn(fit, j) < 3, j);
    // Not yet the answer: the upper arms reach 56.5 deg (the twist prior; docs/quality.md).
    for (const char* j : {"arm_L", "arm_R"}) QVERIFY2(turn(fit, j) > 50 && turn(fit, j) < 65, j);
    ArticulatedPrefitParams strong;  // the settings before session 7
    strong.selectionPrior = 1e-2;
    strong.twistPrior = 1e-3;
    strong.pruneRounds = 0;
    strong.refitAfterZones = false;
    const ArticulatedPrefitResult spread = fitArticulatedPose(c.source.skeleton, src.mesh, weights, dst.mesh, c.markers, strong);
    qInfo("before: spine1 %.1f chest %.1f forearm_L %.1f", turn(spread, "spine1"), turn(spread, "chest"), turn(spread, "forearm_L"));
    QVERIFY(turn(spread, "spine1") + turn(spread, "chest") > 10);
}

/// The marker term is a mean over the pairs. Suggested pairs are spread over the whole body (the horse with
/// its front legs swung 30 deg forward, as the set's horse_celtic_front_fwd30: 109), so each pair on the
/// legs weighed a quarter of what a hand-placed set of 28 gives it, and the legs turned less than the pairs say.
/// With the mean over at most 50 pairs (transferPrefit's markerMeanCap) the suggested transfer comes nearer
/// (the suggest set: 0.300 -> 0.214 % mean on this case; the committed markers' transfer scores 0.300 %).
/// Since the turns dropped by the dead zone are made up for (session 15) both come near the answer, the
/// cap still nearer: 0.020 / 0.141 % over all pairs, 0.013 / 0.091 % over at most 50.
void TestPrefit::manyPairsStillPullTheLimbs() {
    const Character source = loadCharacter(kSamples + "/horse_celtic.gltf");
    const Character reference =
        reposeCharacter(source, {{"l_upperarm", Eigen::Vector3d::UnitX(), -30}, {"r_upperarm", Eigen::Vector3d::UnitX(), -30}});
    const Character target = test::staticCopy(reference);
    const MarkerSet pairs = suggestMarkers(source, target).markers();
    QVERIFY(pairs.size() > 50);  // the premise: more pairs than the cap
    QCOMPARE(transferPrefit().markerMeanCap, 50.0);
    TransferParams mean;
    mean.prefit.markerMeanCap = 0;
    const RigEvaluation all = evaluateRig(transferRig(source, target, pairs, mean).character, reference);
    const RigEvaluation capped = evaluateRig(transferRig(source, target, pairs).character, reference);
    qInfo("%d suggested pairs: deformation mean %.3f %% max %.3f %% (mean over all pairs), %.3f %% / %.3f %% (over at most 50)",
          pairs.size(), all.deformMean, all.deformMax, capped.deformMean, capped.deformMax);
    QVERIFY(capped.deformMean < all.deformMean);
    QVERIFY(capped.deformMax < all.deformMax);
    QVERIFY(capped.deformMean < 0.05);
}

void TestPrefit::farPairsFreeTheirLimbForTheSearch() {
    // f_armor_dress with the legs apart 30° each, suggested pairs only (as `transfer` without --markers): the
    // legs are hidden by the dress down to the ankles, so the pose fit from the source's rest pose turned the
    // feet 68° towards the pairs on them, 22 % of the diagonal away, instead of the thighs (deformation mean
    // 2.98 %). The pairs the fit leaves farther off than UnmarkedLimbParams::farPair no longer pin their leg:
    // the limb search turns the thighs 30° and the fit from there ends near the committed markers' result.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Character reference = reposeCharacter(loadCharacter(kSamples + "/f_armor_dress.gltf"),
                                                 {{"thigh_L", Eigen::Vector3d::UnitZ(), 30}, {"thigh_R", Eigen::Vector3d::UnitZ(), -30}});
    const Character target = test::staticCopy(reference);
    const MarkerSet pairs = suggestMarkers(source, target).markers();
    TransferParams pinned;
    pinned.unmarkedLimbs.farPair = 0;
    const TransferResult before = transferRig(source, target, pairs, pinned), after = transferRig(source, target, pairs);
    const RigEvaluation eb = evaluateRig(before.character, reference), ea = evaluateRig(after.character, reference);
    const int thigh = source.skeleton.find("thigh_L"), foot = source.skeleton.find("foot_L");
    qInfo("%d suggested pairs: every pair pinning %.3f / %.3f %% (thigh_L %.1f, foot_L %.1f deg); far pairs free "
          "%.3f / %.3f %% (thigh_L %.1f, foot_L %.1f deg)",
          pairs.size(), eb.deformMean, eb.deformMax, before.prefit.turnDegrees[thigh], before.prefit.turnDegrees[foot],
          ea.deformMean, ea.deformMax, after.prefit.turnDegrees[thigh], after.prefit.turnDegrees[foot]);
    QVERIFY(eb.deformMean > 1.0);  // the premise
    QVERIFY(std::abs(after.prefit.turnDegrees[thigh] - 30.0) < 5.0);
    QVERIFY(after.prefit.turnDegrees[foot] < 10.0);
    QVERIFY(ea.deformMean < 0.6);
}

QTEST_GUILESS_MAIN(TestPrefit)
#include "test_prefit.moc"
