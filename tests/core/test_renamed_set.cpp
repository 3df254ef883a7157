// Issue 12's "joint renames into each naming style" as the test set makes them (tools/test_set.cpp, group
// naming): the makers (core/evaluation/target_maker.h) find their Biped / horse joints on a character renamed into
// any NamingStyle and make the same mesh, and a renamed source and reference, written and loaded as the set
// does, score exactly as the unrenamed pair under evaluateRig. (That the transferred weights themselves do
// not change with the names is test_joint_symmetry's transferIgnoresNames.)
#include <QTemporaryDir>
#include <QtTest>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/rig/joint_renaming.h"
#include "core/evaluation/rig_evaluation.h"
#include "core/evaluation/target_maker.h"

using namespace rt;

Q_DECLARE_METATYPE(rt::NamingStyle)

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

/// "" when both characters have the same meshes (positions and normals) and bind poses, bit for bit.
QString geometryMismatch(const Character& a, const Character& b) {
    if (a.meshes.size() != b.meshes.size()) return "mesh counts differ";
    for (size_t m = 0; m < a.meshes.size(); ++m) {
        if (a.meshes[m].V != b.meshes[m].V) return QString("mesh %1: positions differ").arg(m);
        if (a.meshes[m].N != b.meshes[m].N)
            return QString("mesh %1: normals differ by %2")
                .arg(m)
                .arg((a.meshes[m].N - b.meshes[m].N).cwiseAbs().maxCoeff());
    }
    if (a.skeleton.jointCount() != b.skeleton.jointCount()) return "joint counts differ";
    for (int j = 0; j < a.skeleton.jointCount(); ++j)
        if (a.skeleton.joints[j].globalBind != b.skeleton.joints[j].globalBind)
            return QString("joint %1: bind poses differ by %2")
                .arg(QString::fromStdString(b.skeleton.joints[j].name))
                .arg((a.skeleton.joints[j].globalBind - b.skeleton.joints[j].globalBind).cwiseAbs().maxCoeff());
    return {};
}

/// `character` written as glTF and loaded again (the set's way of handing a renamed character to the CLI).
Character roundTrip(const Character& character, const QTemporaryDir& dir, const std::string& name) {
    const std::string path = dir.filePath(QString::fromStdString(name + ".gltf")).toStdString();
    saveCharacter(character, path);
    return loadCharacter(path);
}

void addStyleRows(const std::vector<NamingStyle>& styles) {
    QTest::addColumn<NamingStyle>("style");
    for (NamingStyle s : styles) QTest::newRow(namingStyleName(s).c_str()) << s;
}

}  // namespace

class TestRenamedSet : public QObject {
    Q_OBJECT
private slots:
    void makersFindRenamedJoints_data();
    void makersFindRenamedJoints();
    void jointLookupRefusesAmbiguityAndUnknowns();
    void renamedPairScoresAsOriginal_data();
    void renamedPairScoresAsOriginal();
};

void TestRenamedSet::makersFindRenamedJoints_data() { addStyleRows(allNamingStyles()); }

/// Every maker the set uses, with its tables in 0 A.D. names, gives the renamed character exactly the
/// original's result (the names aside).
void TestRenamedSet::makersFindRenamedJoints() {
    QFETCH(NamingStyle, style);
    const Character human = loadCharacter(kSamples + "/m_naked.gltf");
    const Character renamed = renameJoints(human, style);
    if (style != NamingStyle::SuffixUnderscore) QCOMPARE(renamed.skeleton.find("arm_L"), -1);  // really renamed
    const int arm = human.skeleton.find("arm_L");
    QCOMPARE(findJointInAnyStyle(renamed.skeleton, "arm_L"), arm);
    QCOMPARE(findJointInAnyStyle(renamed.skeleton, renamedJoint("arm_L", NamingStyle::Biped)), arm);
    // "sheath_01_R" reads as Mixamo's "RightSheath01": separators inside the words do not matter.
    QCOMPARE(findJointInAnyStyle(renamed.skeleton, "sheath_01_R"), human.skeleton.find("sheath_01_R"));

    QCOMPARE(geometryMismatch(reposeCharacter(renamed, standardReposeTurns()),
                              reposeCharacter(human, standardReposeTurns())),
             QString());
    const std::vector<JointTurn> arms = {{"arm_L", Eigen::Vector3d::UnitZ(), 45},
                                         {"arm_R", Eigen::Vector3d::UnitZ(), -45}};
    const Character armsUp = reposeCharacter(renamed, arms);
    QCOMPARE(geometryMismatch(armsUp, reposeCharacter(human, arms)), QString());
    QCOMPARE(armsUp.skeleton.joints[arm].name, renamed.skeleton.joints[arm].name);  // the names stay the renamed ones
    QCOMPARE(geometryMismatch(rescaleBones(renamed, standardBoneFactors()), rescaleBones(human, standardBoneFactors())),
             QString());
    const std::vector<JointTurn> tpose = tPoseTurns(renamed), tposeOriginal = tPoseTurns(human);
    QCOMPARE(tpose.size(), tposeOriginal.size());
    for (size_t i = 0; i < tpose.size(); ++i) {
        QCOMPARE(tpose[i].joint, renamed.skeleton.joints[human.skeleton.find(tposeOriginal[i].joint)].name);
        QCOMPARE(tpose[i].degrees, tposeOriginal[i].degrees);
    }
    QCOMPARE(geometryMismatch(reposeCharacter(renamed, tpose), reposeCharacter(human, tposeOriginal)), QString());
    const Character split = splitCharacter(renamed, {"thigh_L", "thigh_R"}, true),
                    splitOriginal = splitCharacter(human, {"thigh_L", "thigh_R"}, true);
    QCOMPARE(geometryMismatch(split, splitOriginal), QString());
    for (size_t m = 0; m < split.meshes.size(); ++m)
        QCOMPARE(split.meshes[m].skin.weights.size(), splitOriginal.meshes[m].skin.weights.size());

    const Character horse = loadCharacter(kSamples + "/horse_celtic.gltf");
    const Character renamedHorse = renameJoints(horse, style);
    const std::vector<JointTurn> legs = {{"l_upperarm", Eigen::Vector3d::UnitX(), -30},
                                         {"r_thigh", Eigen::Vector3d::UnitX(), 30},
                                         {"neck", Eigen::Vector3d::UnitX(), -30}};
    QCOMPARE(geometryMismatch(reposeCharacter(renamedHorse, legs), reposeCharacter(horse, legs)), QString());
    const std::vector<std::pair<std::string, double>> longer = {{"l_forearm", 1.4}, {"r_shin", 0.7}, {"head", 1.4}};
    QCOMPARE(geometryMismatch(rescaleBones(renamedHorse, longer), rescaleBones(horse, longer)), QString());
}

void TestRenamedSet::jointLookupRefusesAmbiguityAndUnknowns() {
    Skeleton sk;
    for (const char* n : {"hip", "Arm.L", "arm.L.01", "arm_R"}) {
        Joint j;
        j.name = n;
        j.parent = sk.jointCount() ? 0 : -1;
        sk.joints.push_back(j);
    }
    sk.updateLocalsFromGlobals();
    QCOMPARE(findJointInAnyStyle(sk, "Arm.L"), 1);               // an exact name wins
    QCOMPARE(findJointInAnyStyle(sk, "mixamorig:RightArm"), 3);  // else the one that reads alike
    QCOMPARE(findJointInAnyStyle(sk, "arm_M"), -1);              // a different word: none
    QCOMPARE(findJointInAnyStyle(sk, "l_leg"), -1);
    QVERIFY_THROWS_EXCEPTION(InputError, findJointInAnyStyle(sk, "arm_L"));  // two read as arm_L
    try {
        findJointInAnyStyle(sk, "LeftArm", "two_arms.gltf");
        QFAIL("no error for two joints reading alike");
    } catch (const InputError& e) {
        const QString what = e.what();
        QVERIFY2(what.contains("two_arms.gltf") && what.contains("Arm.L") && what.contains("arm.L.01"), e.what());
    }
    Character ch = loadCharacter(kSamples + "/m_naked.gltf");
    ch = renameJoints(ch, NamingStyle::Rigify);
    try {
        reposeCharacter(ch, {{"wing_L", Eigen::Vector3d::UnitZ(), 10}});
        QFAIL("no error for an unknown joint");
    } catch (const InputError& e) {
        QVERIFY2(QString(e.what()).contains("has no joint 'wing_L'"), e.what());
    }
}

void TestRenamedSet::renamedPairScoresAsOriginal_data() {
    addStyleRows({NamingStyle::Rigify, NamingStyle::Mixamo, NamingStyle::Biped});
}

/// The set's naming case m_naked → f_dress: source and reference renamed, each written as glTF and loaded
/// again, with the committed markers; evaluateRig gives the unrenamed pair's numbers (within 1e-9) and matches
/// every joint. The unrenamed pair goes through the same writer, so that the names are the only difference:
/// the writer rounds the bind poses of unweighted joints to float (6e-8; the set therefore renames the
/// samples' files in their text, tools/test_set.cpp). The round trip keeps the names, ':' and ' ' included.
void TestRenamedSet::renamedPairScoresAsOriginal() {
    QFETCH(NamingStyle, style);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Character sample = loadCharacter(kSamples + "/m_naked.gltf");
    const Character target = loadCharacter(kSamples + "/f_dress.obj");
    const Character artist = loadCharacter(kSamples + "/f_dress.gltf");
    const MarkerSet markers =
        loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(sample).mesh, weldSurface(target).mesh);
    const Character source = roundTrip(sample, dir, "m_naked"), reference = roundTrip(artist, dir, "f_dress");
    const RigEvaluation original = evaluateRig(transferRig(source, target, markers).character, reference);

    const std::string tag = namingStyleName(style);
    const Character renamedSource = roundTrip(renameJoints(sample, style), dir, "m_naked_" + tag);
    const Character renamedReference = roundTrip(renameJoints(artist, style), dir, "f_dress_" + tag);
    QCOMPARE(geometryMismatch(renamedSource, source), QString());
    QCOMPARE(geometryMismatch(renamedReference, reference), QString());
    for (int j = 0; j < source.skeleton.jointCount(); ++j)
        QCOMPARE(renamedSource.skeleton.joints[j].name, renamedJoint(source.skeleton.joints[j].name, style));
    const RigEvaluation renamed = evaluateRig(transferRig(renamedSource, target, markers).character, renamedReference);

    QCOMPARE(renamed.matchedJoints, original.matchedJoints);
    QCOMPARE(renamed.matchedJoints, artist.skeleton.jointCount());
    QCOMPARE(renamed.matchedVertices, original.matchedVertices);
    QCOMPARE(renamed.clips, original.clips);
    QCOMPARE(renamed.frames, original.frames);
    QVERIFY(original.frames > 0);
    const std::pair<const char*, double RigEvaluation::*> scores[] = {
        {"jointMean", &RigEvaluation::jointMean},
        {"jointMax", &RigEvaluation::jointMax},
        {"weightL1", &RigEvaluation::weightL1},
        {"weightL1Max", &RigEvaluation::weightL1Max},
        {"deformMean", &RigEvaluation::deformMean},
        {"deformMax", &RigEvaluation::deformMax},
        {"maxVertexMismatch", &RigEvaluation::maxVertexMismatch}};
    for (const auto& [what, score] : scores)
        QVERIFY2(std::abs(renamed.*score - original.*score) <= 1e-9, qPrintable(QString("%1: %2 renamed, %3 original")
                                                                                    .arg(what)
                                                                                    .arg(renamed.*score, 0, 'g', 17)
                                                                                    .arg(original.*score, 0, 'g', 17)));
    QVERIFY(original.deformMean > 0);  // a real comparison, not two zeros
}

QTEST_GUILESS_MAIN(TestRenamedSet)
#include "test_renamed_set.moc"
