// Left/right joints from the skeleton's mirror symmetry (findJointSymmetry), whatever their names: the samples
// under every naming style, turned, moved and scaled; skeletons without a mirror; findWeightSymmetry and a
// whole transfer unchanged by renaming; the renaming helper.
#include <QtTest>
#include <map>
#include <random>
#include <set>

#include "core/correspondence/closest_point.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/rig/joint_renaming.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/skin_transfer.h"
#include "core/rig/weight_inpainting.h"

using namespace rt;

Q_DECLARE_METATYPE(rt::NamingStyle)

namespace {

const std::string kSamples = RT_SAMPLES_DIR;
const std::string kMarkers = RT_TEST_DATA_DIR "/markers";

/// The known answer: the pairs the sample's own names state (`_L`/`_R` suffixes on the bipeds, `l_`/`r_`
/// prefixes on the horse); joints without a counterpart are their own mirror.
std::vector<int> pairsByOriginalNames(const Skeleton& sk) {
    std::vector<int> out(sk.jointCount());
    for (int j = 0; j < sk.jointCount(); ++j) {
        const std::string& n = sk.joints[j].name;
        std::string other = n;
        const size_t e = n.size();
        if (e > 2 && n[e - 2] == '_' && (n[e - 1] == 'L' || n[e - 1] == 'R'))
            other[e - 1] = n[e - 1] == 'L' ? 'R' : 'L';
        else if (e > 2 && n[1] == '_' && (n[0] == 'l' || n[0] == 'r'))
            other[0] = n[0] == 'l' ? 'r' : 'l';
        const int k = other == n ? -1 : sk.find(other);
        out[j] = k >= 0 ? k : j;
    }
    return out;
}

/// The skin's joint pairs (WeightSymmetry::jointMirror) of a sample: its name pairs, the weightless props
/// that pair with nothing and lie off the plane unmatched (-1); every weighted joint must be matched.
std::vector<int> skinPairs(const Character& ch) {
    std::vector<int> out = pairsByOriginalNames(ch.skeleton);
    const JointSymmetry sym = findJointSymmetry(ch.skeleton);
    std::vector<char> weighted(ch.skeleton.jointCount(), 0);
    for (const Mesh& m : ch.meshes)
        for (const auto& w : m.skin.weights)
            for (const Influence& i : w)
                if (i.joint >= 0 && i.joint < ch.skeleton.jointCount() && i.weight > 0) weighted[i.joint] = 1;
    for (int j = 0; j < ch.skeleton.jointCount(); ++j)
        if (!sym.matched[j]) out[j] = weighted[j] ? -2 : -1;  // -2: never equal, a weighted joint left unmatched
    return out;
}

int pairCount(const std::vector<int>& mirror) {
    int n = 0;
    for (int j = 0; j < static_cast<int>(mirror.size()); ++j) n += mirror[j] > j;
    return n;
}

/// "" when equal, else the joints whose mirrors differ ("name: got X, expected Y").
QString mirrorMismatch(const Skeleton& sk, const std::vector<int>& got, const std::vector<int>& want) {
    if (got.size() != want.size()) return QString("%1 mirrors for %2 joints").arg(got.size()).arg(want.size());
    QStringList bad;
    for (size_t j = 0; j < got.size(); ++j)
        if (got[j] != want[j])
            bad << QString("%1: got %2, expected %3")
                       .arg(QString::fromStdString(sk.joints[j].name), QString::fromStdString(sk.joints[got[j]].name),
                            QString::fromStdString(sk.joints[want[j]].name));
    return bad.join("; ");
}

/// The skeleton moved by the transform `T` (a similarity: turned, scaled, translated).
Skeleton transformed(const Skeleton& sk, const Eigen::Matrix4d& T) {
    Skeleton out = sk;
    out.rootParent = T * sk.rootParent;
    for (Joint& j : out.joints) j.globalBind = T * j.globalBind;
    out.updateLocalsFromGlobals();
    return out;
}

Eigen::Matrix4d similarity(double scale, const Eigen::Vector3d& axis, double degrees, const Eigen::Vector3d& shift) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = scale * Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
    T.topRightCorner<3, 1>() = shift;
    return T;
}

/// The skeleton without `joint` and everything below it.
Skeleton withoutSubtree(const Skeleton& sk, int joint) {
    Skeleton out;
    out.rootParent = sk.rootParent;
    std::vector<int> newIndex(sk.jointCount(), -1);
    for (int j = 0; j < sk.jointCount(); ++j) {
        const int p = sk.joints[j].parent;
        if (j == joint || (p >= 0 && newIndex[p] < 0)) continue;
        Joint copy = sk.joints[j];
        copy.parent = p >= 0 ? newIndex[p] : -1;
        newIndex[j] = out.jointCount();
        out.joints.push_back(copy);
    }
    out.updateLocalsFromGlobals();
    return out;
}

std::vector<int> subtreeOf(const Skeleton& sk, int joint) {
    std::vector<int> out{joint};
    for (int j = joint + 1; j < sk.jointCount(); ++j)
        if (std::find(out.begin(), out.end(), sk.joints[j].parent) != out.end()) out.push_back(j);
    return out;
}

/// `joint` and everything below it turned by `degrees` about `axis` through its parent.
Skeleton bent(const Skeleton& sk, int joint, const Eigen::Vector3d& axis, double degrees) {
    Skeleton out = sk;
    const Eigen::Vector3d pivot = sk.joints[sk.joints[joint].parent].globalBind.block<3, 1>(0, 3);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
    T.topRightCorner<3, 1>() = pivot - T.topLeftCorner<3, 3>() * pivot;
    for (int j : subtreeOf(sk, joint)) out.joints[j].globalBind = T * sk.joints[j].globalBind;
    out.updateLocalsFromGlobals();
    return out;
}

/// The skeleton under a new root joint "offset_root" at `at` (every old root becomes its child).
Skeleton underRootAt(const Skeleton& sk, const Eigen::Vector3d& at) {
    Skeleton out;
    out.rootParent = sk.rootParent;
    Joint root;
    root.name = "offset_root";
    root.globalBind.block<3, 1>(0, 3) = at;
    out.joints.push_back(root);
    for (Joint j : sk.joints) {
        j.parent = j.parent >= 0 ? j.parent + 1 : 0;
        out.joints.push_back(j);
    }
    out.updateLocalsFromGlobals();
    return out;
}

double skeletonSize(const Skeleton& sk) {
    Eigen::AlignedBox3d box;
    for (const Joint& j : sk.joints) box.extend(Eigen::Vector3d(j.globalBind.block<3, 1>(0, 3)));
    return box.diagonal().norm();
}

}  // namespace

class TestJointSymmetry : public QObject {
    Q_OBJECT
private slots:
    void unmatchedJointsAreNotAveraged();
    void samplesPairAsTheirNamesSay_data();
    void samplesPairAsTheirNamesSay();
    void pairsSurviveTurningMovingAndScaling_data();
    void pairsSurviveTurningMovingAndScaling();
    void approximateSymmetryIsEnough();
    void bentOrMissingLimbsStayUnpaired();
    void jointsOffThePlaneDoNotHideWhatIsBelow();
    void noSymmetryNoPairs();
    void surfaceMustBeSymmetricToo();
    void weightSymmetryIgnoresNames();
    void weightSymmetryPairsByTheRig();
    void weightSymmetryTakesTheSurfacesPlane();
    void planeVerticesAreTheirOwnMirror();
    void planeMatchesBetweenSidesAreSymmetrised();
    void transferIgnoresNames();
    void renamesIntoEveryStyle();
    void parsesStyleNames();
};

void TestJointSymmetry::samplesPairAsTheirNamesSay_data() {
    QTest::addColumn<QString>("sample");
    QTest::addColumn<rt::NamingStyle>("style");
    QTest::addColumn<int>("pairs");
    for (const auto& [sample, pairs] : {std::pair<const char*, int>{"m_naked", 15}, {"horse_celtic", 14}})
        for (NamingStyle style : allNamingStyles())
            QTest::newRow((std::string(sample) + " " + namingStyleName(style)).c_str()) << sample << style << pairs;
}

void TestJointSymmetry::samplesPairAsTheirNamesSay() {
    QFETCH(QString, sample);
    QFETCH(rt::NamingStyle, style);
    QFETCH(int, pairs);
    const Character original = loadCharacter(kSamples + "/" + sample.toStdString() + ".gltf");
    const std::vector<int> expected = pairsByOriginalNames(original.skeleton);
    QCOMPARE(pairCount(expected), pairs);  // the known answer itself: every _L/_R (l_/r_) joint has its namesake
    const Character renamed = renameJoints(original, style);
    QCOMPARE(renamed.skeleton.jointCount(), original.skeleton.jointCount());
    const JointSymmetry sym = findJointSymmetry(renamed.skeleton);
    QVERIFY(sym.found);
    const QString bad = mirrorMismatch(original.skeleton, sym.mirror, expected);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QCOMPARE(sym.pairs, pairs);
    // Both samples are modelled symmetric about x = 0.
    QVERIFY2(std::abs(sym.normal.x()) > 0.9999, qPrintable(QString("normal x %1").arg(sym.normal.x())));
    QVERIFY(std::abs(sym.point.x()) < 1e-3 * skeletonSize(original.skeleton));
    // A paired joint's mirrored position lands on its pair.
    for (int j = 0; j < renamed.skeleton.jointCount(); ++j) {
        const Eigen::Vector3d p = renamed.skeleton.joints[j].globalBind.block<3, 1>(0, 3);
        const Eigen::Vector3d q = renamed.skeleton.joints[sym.mirror[j]].globalBind.block<3, 1>(0, 3);
        if (sym.isPaired(j)) QVERIFY((sym.reflect(p) - q).norm() < 0.01 * skeletonSize(original.skeleton));
    }
}

void TestJointSymmetry::pairsSurviveTurningMovingAndScaling_data() {
    QTest::addColumn<QString>("sample");
    QTest::addColumn<double>("scale");
    QTest::addColumn<double>("degrees");
    for (const char* sample : {"m_naked", "horse_celtic"})
        for (double scale : {0.01, 1.0, 100.0})
            for (double degrees : {37.0, 123.0, -90.0})
                QTest::newRow(QString("%1 x%2 %3 deg").arg(sample).arg(scale).arg(degrees).toUtf8().constData())
                    << sample << scale << degrees;
}

void TestJointSymmetry::pairsSurviveTurningMovingAndScaling() {
    QFETCH(QString, sample);
    QFETCH(double, scale);
    QFETCH(double, degrees);
    const Character original = loadCharacter(kSamples + "/" + sample.toStdString() + ".gltf");
    const std::vector<int> expected = pairsByOriginalNames(original.skeleton);
    const Eigen::Vector3d axis(0.3, -0.8, 0.52), shift(12.5, -3.0, 70.0);
    const Eigen::Matrix4d T = similarity(scale, axis, degrees, scale * shift);
    const Character renamed = renameJoints(original, NamingStyle::Rigify);
    const JointSymmetry sym = findJointSymmetry(transformed(renamed.skeleton, T));
    QVERIFY(sym.found);
    const QString bad = mirrorMismatch(original.skeleton, sym.mirror, expected);
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    // The plane turned with the skeleton: its normal is the turned x axis, its point on the turned plane x = 0.
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>() / scale;
    QVERIFY2(std::abs(sym.normal.dot(R.col(0))) > 0.9999,
             qPrintable(QString("normal . Rx = %1").arg(sym.normal.dot(R.col(0)))));
    const Eigen::Vector3d back = (T.inverse() * sym.point.homogeneous()).head<3>();
    QVERIFY(std::abs(back.x()) < 1e-3 * skeletonSize(original.skeleton));
}

void TestJointSymmetry::approximateSymmetryIsEnough() {
    // Every joint moved at random (normal, per coordinate, × skeleton size; 10 seeds), then one knee placed 1 %
    // of the size off: the pairs stay those of the names.
    for (const auto& [sample, sigma] : {std::pair<const char*, double>{"m_naked", 0.0005}, {"horse_celtic", 0.002}}) {
        const Character ch = loadCharacter(kSamples + "/" + sample + ".gltf");
        const std::vector<int> expected = pairsByOriginalNames(ch.skeleton);
        const double size = skeletonSize(ch.skeleton);
        for (int seed = 0; seed < 10; ++seed) {
            std::mt19937 rng(seed);
            std::normal_distribution<double> g(0.0, sigma * size);
            Skeleton sk = ch.skeleton;
            for (Joint& j : sk.joints) j.globalBind.block<3, 1>(0, 3) += Eigen::Vector3d(g(rng), g(rng), g(rng));
            const int knee = sk.find(std::string(sample) == "m_naked" ? "leg_L" : "l_leg");
            sk.joints[knee].globalBind.block<3, 1>(0, 3) += 0.01 * size * Eigen::Vector3d(0.6, 0.0, 0.8);
            sk.updateLocalsFromGlobals();
            const JointSymmetry sym =
                findJointSymmetry(transformed(sk, similarity(0.01, {1, 2, 3}, 71.0, {0.1, 0, 0})));
            QVERIFY(sym.found);
            const QString bad = mirrorMismatch(sk, sym.mirror, expected);
            QVERIFY2(bad.isEmpty(), qPrintable(QString("%1 seed %2: %3").arg(sample).arg(seed).arg(bad)));
        }
    }
}

void TestJointSymmetry::bentOrMissingLimbsStayUnpaired() {
    // Known answer: the name pairs, except that the joints of the broken limb and their counterparts have no
    // mirror (their own); everything else keeps its pair.
    struct Case {
        const char* sample;
        const char* joint;
        bool remove;  // else bent by 70 degrees about the forward axis
    };
    for (const Case& c :
         {Case{"m_naked", "arm_L", false}, Case{"m_naked", "thigh_R", true}, Case{"m_naked", "shoulder_L", true},
          Case{"horse_celtic", "l_femur", true}, Case{"horse_celtic", "r_upperarm", false}}) {
        const Character ch =
            renameJoints(loadCharacter(kSamples + "/" + c.sample + ".gltf"), NamingStyle::SuffixUnderscore);
        const Skeleton& sk = ch.skeleton;
        const int j = sk.find(renamedJoint(c.joint, NamingStyle::SuffixUnderscore));
        QVERIFY(j >= 0);
        const Skeleton broken = c.remove ? withoutSubtree(sk, j) : bent(sk, j, Eigen::Vector3d::UnitZ(), 70.0);
        std::vector<int> expected = pairsByOriginalNames(broken);
        if (!c.remove) {
            const std::vector<int> names = pairsByOriginalNames(sk);
            for (int k : subtreeOf(sk, j)) expected[k] = k, expected[names[k]] = names[k];
        }
        QVERIFY(pairCount(expected) >= 7);  // the rest of the skeleton still pairs
        const JointSymmetry sym = findJointSymmetry(broken);
        QVERIFY(sym.found);
        const QString bad = mirrorMismatch(broken, sym.mirror, expected);
        QVERIFY2(bad.isEmpty(), qPrintable(QString("%1 without %2: %3").arg(c.sample, c.joint, bad)));
    }
}

void TestJointSymmetry::jointsOffThePlaneDoNotHideWhatIsBelow() {
    // A root at the file's origin beside the character, the hip pushed sideways alone: both are unpaired, all
    // else pairs as the names say.
    for (const char* sample : {"m_naked", "horse_celtic"}) {
        const Character ch = renameJoints(loadCharacter(kSamples + "/" + sample + ".gltf"), NamingStyle::Mixamo);
        const double size = skeletonSize(ch.skeleton);
        Skeleton pushed = ch.skeleton;
        pushed.joints[0].globalBind(0, 3) += 0.2 * size;
        pushed.updateLocalsFromGlobals();
        for (const Skeleton& sk : {underRootAt(ch.skeleton, size * Eigen::Vector3d(0.6, -0.1, 0.3)), pushed}) {
            Character named;
            named.skeleton = sk;
            const std::vector<int> expected =
                pairsByOriginalNames(renameJoints(named, NamingStyle::SuffixUnderscore).skeleton);
            const JointSymmetry sym = findJointSymmetry(sk);
            QVERIFY(sym.found);
            const QString bad = mirrorMismatch(sk, sym.mirror, expected);
            QVERIFY2(bad.isEmpty(), qPrintable(QString("%1: %2").arg(sample, bad)));
            QCOMPARE(sym.pairs,
                     pairCount(pairsByOriginalNames(loadCharacter(kSamples + "/" + sample + ".gltf").skeleton)));
        }
    }
}

void TestJointSymmetry::noSymmetryNoPairs() {
    // A random tree (fixed seed): no plane, every joint its own mirror.
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Skeleton sk;
    for (int j = 0; j < 40; ++j) {
        Joint joint;
        joint.name = "joint_" + std::to_string(j) + (j % 2 ? "_L" : "_R");  // names that would pair
        joint.parent = j == 0 ? -1 : static_cast<int>(rng() % j);
        joint.globalBind.block<3, 1>(0, 3) = Eigen::Vector3d(u(rng), u(rng), u(rng));
        sk.joints.push_back(joint);
    }
    sk.updateLocalsFromGlobals();
    const JointSymmetry sym = findJointSymmetry(sk);
    QVERIFY(!sym.found);
    QCOMPARE(sym.pairs, 0);
    for (int j = 0; j < sk.jointCount(); ++j) QCOMPARE(sym.mirror[j], j);
    // A cloud of random points under one root: mirrored points land near others by chance, but not closely.
    Skeleton cloud;
    for (int j = 0; j < 200; ++j) {
        Joint joint;
        joint.parent = j == 0 ? -1 : 0;
        joint.globalBind.block<3, 1>(0, 3) = Eigen::Vector3d(u(rng), u(rng), u(rng));
        cloud.joints.push_back(joint);
    }
    cloud.updateLocalsFromGlobals();
    QVERIFY(!findJointSymmetry(cloud).found);
    // Halves that disagree (the upper body turned about the hip, leg chains and props moved apart): whatever
    // pairs are found are true ones.
    const Character ch = loadCharacter(kSamples + "/m_naked.gltf");
    Skeleton crooked = bent(ch.skeleton, ch.skeleton.find("spine"), Eigen::Vector3d(0.2, 0.3, 1.0), 65.0);
    for (const char* side : {"thigh_L", "thigh_R", "sheath_01_R", "sheath_02_R", "quiver_R", "knee_L", "elbow_L"}) {
        const int k = crooked.find(side);
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        T.block<3, 1>(0, 3) = Eigen::Vector3d(0.37, -0.6, 0.45) * (1 + k % 3);
        for (int d : subtreeOf(crooked, k)) crooked.joints[d].globalBind = T * crooked.joints[d].globalBind;
    }
    crooked.updateLocalsFromGlobals();
    const JointSymmetry none = findJointSymmetry(crooked);
    const std::vector<int> names = pairsByOriginalNames(crooked);
    for (int j = 0; j < crooked.jointCount(); ++j)
        QVERIFY2(none.mirror[j] == j || none.mirror[j] == names[j],
                 qPrintable(QString("%1 paired with %2")
                                .arg(QString::fromStdString(crooked.joints[j].name),
                                     QString::fromStdString(crooked.joints[none.mirror[j]].name))));
    // Degenerate skeletons.
    QVERIFY(findJointSymmetry(Skeleton{}).mirror.empty());
    Skeleton one;
    one.joints.resize(1);
    QCOMPARE(findJointSymmetry(one).mirror, std::vector<int>{0});
    QVERIFY(!findJointSymmetry(one).found);
}

void TestJointSymmetry::surfaceMustBeSymmetricToo() {
    const Character ch = loadCharacter(kSamples + "/m_naked.gltf");
    const TriMesh surface = weldSurface(ch).mesh;
    const JointSymmetry with = findJointSymmetry(ch.skeleton, &surface);
    QVERIFY(with.found);
    QVERIFY2(with.surfaceFraction > 0.9, qPrintable(QString("surface mirrored %1").arg(with.surfaceFraction)));
    QCOMPARE(with.mirror, findJointSymmetry(ch.skeleton).mirror);
    TriMesh lopsided = surface;
    for (int v = 0; v < lopsided.vertexCount(); ++v)
        if (lopsided.V(v, 0) > 0.05) lopsided.V(v, 2) += 0.1;
    const JointSymmetry without = findJointSymmetry(ch.skeleton, &lopsided);
    QVERIFY(!without.found);
    QCOMPARE(without.pairs, 0);
}

void TestJointSymmetry::unmatchedJointsAreNotAveraged() {
    // Joints 0 and 1 are a pair, joint 2 is left unmatched (a foot whose knee the source holds bent); vertices
    // 0 ↔ 1 and 2 ↔ 3 are mirrors. The pair's vertices average with their mirrors, joints swapped; vertex 2
    // (weighted to the unmatched joint) and vertex 3 (whose mirror is) keep theirs, where averaging blended a
    // left foot with the right one (m_naked_combo_a as the source onto m_naked, suggested pairs: 36.8 % max).
    WeightSymmetry symmetry;
    symmetry.vertexMirror = {1, 0, 3, 2};
    symmetry.jointMirror = {1, 0, -1};
    const std::vector<int> jointOf = {0, 1, 2};
    const std::map<int, int> column = {{0, 0}, {1, 1}, {2, 2}};
    Eigen::MatrixXd W(4, 3);
    W << 0.8, 0.2, 0.0,  //
        0.0, 1.0, 0.0,   //
        0.0, 0.3, 0.7,   //
        0.9, 0.1, 0.0;
    const Eigen::MatrixXd before = W;
    symmetriseRows(symmetry, jointOf, column, {0, 1, 2, 3}, W);
    QCOMPARE(W(0, 0), 0.9);  // (0.8 + mirror's 1.0) / 2
    QCOMPARE(W(0, 1), 0.1);
    QCOMPARE(W(1, 1), 0.9);
    QVERIFY(W.row(2).isApprox(before.row(2)));
    QVERIFY(W.row(3).isApprox(before.row(3)));
}

void TestJointSymmetry::weightSymmetryIgnoresNames() {
    const Character original = loadCharacter(kSamples + "/m_naked.gltf");
    const TriMesh mesh = weldSurface(original).mesh;
    const WeightSymmetry byOriginal = findWeightSymmetry(mesh, original.skeleton);
    QVERIFY(!byOriginal.isEmpty());
    int mirrored = 0;
    for (int m : byOriginal.vertexMirror) mirrored += m >= 0;
    QVERIFY2(mirrored >= 0.9 * mesh.vertexCount(),
             qPrintable(QString("%1 of %2").arg(mirrored).arg(mesh.vertexCount())));
    QCOMPARE(byOriginal.jointMirror, skinPairs(original));
    for (NamingStyle style : {NamingStyle::Rigify, NamingStyle::PrefixLower, NamingStyle::Biped}) {
        const WeightSymmetry renamed = findWeightSymmetry(mesh, renameJoints(original, style).skeleton);
        QCOMPARE(renamed.vertexMirror, byOriginal.vertexMirror);
        QCOMPARE(renamed.jointMirror, byOriginal.jointMirror);
    }
    // The horse's l_/r_ names were never read as sides: now its skin mirrors too.
    const Character horse = loadCharacter(kSamples + "/horse_celtic.gltf");
    const TriMesh horseMesh = weldSurface(horse).mesh;
    const WeightSymmetry horseSymmetry = findWeightSymmetry(horseMesh, horse.skeleton);
    QVERIFY(!horseSymmetry.isEmpty());
    QCOMPARE(horseSymmetry.jointMirror, skinPairs(horse));
    mirrored = 0;
    for (int m : horseSymmetry.vertexMirror) mirrored += m >= 0;
    QVERIFY2(mirrored >= 0.9 * horseMesh.vertexCount(),
             qPrintable(QString("horse: %1 of %2").arg(mirrored).arg(horseMesh.vertexCount())));
}

void TestJointSymmetry::weightSymmetryPairsByTheRig() {
    // The skin mirrors inpainted weights by the joint pairs of the source rig, not of the placed skeleton: a
    // transferred fingertip placed off its mirror position is still the other fingertip's pair. (With the
    // placed skeleton's pairs a left fingertip inpainted from the right one's weights kept fingertip_R:
    // m_naked_tpose with suggested markers, deformation max 55.1 %, now 3.3 %; docs/quality.md.)
    const Character original = loadCharacter(kSamples + "/m_naked.gltf");
    const TriMesh mesh = weldSurface(original).mesh;
    Skeleton placed = original.skeleton;
    const int tip = placed.find("fingertip_L");
    QVERIFY(tip >= 0);
    placed.joints[tip].globalBind(1, 3) += 0.3;  // 8 % of the diagonal off its mirror position
    const WeightSymmetry byPlaced = findWeightSymmetry(mesh, placed);
    QVERIFY(!byPlaced.isEmpty());
    QCOMPARE(byPlaced.jointMirror[tip], -1);  // the placed skeleton alone leaves it unmatched: no mirror
    const WeightSymmetry byRig = findWeightSymmetry(mesh, placed, 0.005, 0.9, nullptr, nullptr, &original.skeleton);
    QCOMPARE(byRig.jointMirror, skinPairs(original));
    QCOMPARE(byRig.vertexMirror, byPlaced.vertexMirror);
}

void TestJointSymmetry::weightSymmetryTakesTheSurfacesPlane() {
    // A skeleton placed a little askew (a transfer's, from suggested pairs: its plane 1.2° off on f_dress
    // bent forward, so only 251 of 470 vertices found a mirror and the skirt's centre line went to one shin,
    // max 15.8 %) still mirrors the surface by the surface's own plane.
    const Character original = loadCharacter(kSamples + "/m_naked.gltf");
    const TriMesh mesh = weldSurface(original).mesh;
    const WeightSymmetry upright = findWeightSymmetry(mesh, original.skeleton);
    QVERIFY(!upright.isEmpty() && upright.hasPlane);
    Skeleton askew = original.skeleton;
    const Eigen::Vector3d hip = askew.joints[askew.find("hip")].globalBind.block<3, 1>(0, 3);
    const double diagonal = boundingBoxDiagonal(mesh.V);
    Eigen::Affine3d turn = Eigen::Translation3d(hip + Eigen::Vector3d(0.004 * diagonal, 0, 0)) *
                           Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-hip);
    for (Joint& j : askew.joints) j.globalBind = turn.matrix() * j.globalBind;
    const JointSymmetry plane = findJointSymmetry(askew);
    QVERIFY(plane.found);
    // The premise: the askew plane alone mirrors too few vertices for a symmetric mesh.
    ClosestPointTree tree;
    tree.build(mesh);
    int mirroredByJoints = 0;
    for (int v = 0; v < mesh.vertexCount(); ++v)
        mirroredByJoints += tree.closestWithin(plane.reflect(mesh.V.row(v).transpose()), 0.005 * diagonal).point.isValid();
    QVERIFY2(mirroredByJoints < 0.9 * mesh.vertexCount(),
             qPrintable(QString("the askew plane mirrors %1 of %2").arg(mirroredByJoints).arg(mesh.vertexCount())));
    const WeightSymmetry fromSurface = findWeightSymmetry(mesh, askew);
    QVERIFY(!fromSurface.isEmpty());
    const double degrees = std::acos(std::min(1.0, std::abs(fromSurface.planeNormal.dot(upright.planeNormal)))) * 180 / M_PI;
    QVERIFY2(degrees < 0.1, qPrintable(QString("the refined plane is %1 deg off").arg(degrees)));
    QVERIFY(std::abs((fromSurface.planePoint - upright.planePoint).dot(upright.planeNormal)) < 1e-3 * diagonal);
    // The mirrors are the upright skeleton's, but where two vertices lie within the tolerance of each other
    // (the mesh has near-coincident ones) either is a mirror.
    int differ = 0, mirrored = 0;
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const int a = fromSurface.vertexMirror[v], b = upright.vertexMirror[v];
        mirrored += a >= 0;
        if (a == b) continue;
        ++differ;
        QVERIFY2(a >= 0 && b >= 0 && (mesh.V.row(a) - mesh.V.row(b)).norm() <= 0.005 * diagonal,
                 qPrintable(QString("vertex %1: mirror %2, the upright skeleton's %3").arg(v).arg(a).arg(b)));
    }
    qInfo("askew skeleton: %d of %d vertices mirrored (the askew plane alone: %d), %d by a near-coincident vertex",
          mirrored, mesh.vertexCount(), mirroredByJoints, differ);
    QCOMPARE(mirrored, mesh.vertexCount());
    QVERIFY(differ <= 0.02 * mesh.vertexCount());
    QCOMPARE(fromSurface.jointMirror, upright.jointMirror);
}

void TestJointSymmetry::planeVerticesAreTheirOwnMirror() {
    // The horse made taller (×1.6): the plane's tolerance (0.5 % of the diagonal) then reaches the vertex
    // pairs either side of the chest's centre line between the forelegs (0.04 from it). They are each
    // other's mirrors, not plane vertices: made their own mirror (as in horse_celtic_prop14) they were given
    // the average of both forelegs' weights, max 5.3 %.
    const Character horse = loadCharacter(kSamples + "/horse_celtic.gltf");
    TriMesh tall = weldSurface(horse).mesh;
    tall.V.col(1) *= 1.6;
    Skeleton skeleton = horse.skeleton;
    for (Joint& j : skeleton.joints) j.globalBind(1, 3) *= 1.6;
    WeightSymmetry symmetry = findWeightSymmetry(tall, skeleton);
    QVERIFY(!symmetry.isEmpty() && symmetry.hasPlane);
    const Eigen::Vector3d n = symmetry.planeNormal, p = symmetry.planePoint;
    const double tolerance = 0.005 * boundingBoxDiagonal(tall.V);
    const auto reflect = [&](int v) -> Eigen::Vector3d {
        const Eigen::Vector3d x = tall.V.row(v).transpose();
        return x - 2 * (x - p).dot(n) * n;
    };
    // Nearest vertex to v's reflection other than v, and its distance.
    const auto nearestOther = [&](int v) {
        const Eigen::Vector3d y = reflect(v);
        double best = std::numeric_limits<double>::infinity();
        for (int u = 0; u < tall.vertexCount(); ++u)
            if ((tall.V.row(u) - tall.V.row(v)).norm() > 1e-9) best = std::min(best, (tall.V.row(u).transpose() - y).norm());
        return best;
    };
    int pairsNearThePlane = 0;
    for (int v = 0; v < tall.vertexCount(); ++v) {
        const double off = std::abs((tall.V.row(v).transpose() - p).dot(n));
        if (off <= tolerance && off > 0.25 * tolerance && nearestOther(v) < 0.1 * off) ++pairsNearThePlane;
    }
    QVERIFY2(pairsNearThePlane > 0, "the premise: vertex pairs within the plane's tolerance");
    addSymmetricPlane(weldSurface(horse).mesh, horse.skeleton, tall, skeleton, CorrespondenceResult{}, symmetry);
    QVERIFY(symmetry.symmetricPlane);
    int onPlane = 0;
    for (int v = 0; v < tall.vertexCount(); ++v) {
        if (symmetry.vertexMirror[v] != v) continue;
        ++onPlane;
        const double own = (reflect(v) - tall.V.row(v).transpose()).norm();
        QVERIFY2(nearestOther(v) >= own - 1e-12,
                 qPrintable(QString("vertex %1 is its own mirror, %2 off the plane, with another vertex nearer its reflection")
                                .arg(v).arg(own / 2)));
    }
    QVERIFY(onPlane > 10);
}

void TestJointSymmetry::planeMatchesBetweenSidesAreSymmetrised() {
    // m_naked's crotch has no vertex on the plane: two vertices 0.011 either side of it, each weighted to
    // its own thigh. m_hero_tunic's crotch vertex on the plane (x = 0) matches within the plane's tolerance,
    // on a face of those two. Read as it was, it took one thigh's weights (thigh_R 0.99; the artist has
    // 0.52 / 0.48, 11 % max error); its weights come from off-plane vertices, so it is symmetrised.
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Character target = loadCharacter(kSamples + "/m_hero_tunic.obj");
    const WeldedSurface src = weldSurface(source);
    const auto sourceWeights = weldedWeights(source, src);
    const int thighL = source.skeleton.find("thigh_L"), thighR = source.skeleton.find("thigh_R");
    QVERIFY(thighL >= 0 && thighR >= 0);
    const auto weightOf = [](const std::vector<Influence>& w, int joint) {
        double sum = 0;
        for (const Influence& inf : w) sum += inf.joint == joint ? inf.weight : 0.0;
        return sum;
    };
    int oneSided = 0;  // the premise: the source's crotch vertices near the plane are one-sided
    for (int v = 0; v < src.mesh.vertexCount(); ++v) {
        const Eigen::Vector3d x = src.mesh.V.row(v).transpose();
        if ((x - Eigen::Vector3d(0, 1.798, 0.008)).norm() > 0.02) continue;
        QVERIFY(std::abs(x.x()) > 0.005 && std::abs(x.x()) < 0.02);
        QVERIFY(std::max(weightOf(sourceWeights[v], thighL), weightOf(sourceWeights[v], thighR)) > 0.95);
        ++oneSided;
    }
    QCOMPARE(oneSided, 2);
    const MarkerSet markers =
        loadMarkers(kMarkers + "/m_naked_to_m_hero_tunic.json", src.mesh, weldSurface(target).mesh);
    const TransferResult result = transferRig(source, target, markers);
    const auto weights = weldedWeights(result.character, result.targetSurface);
    int crotch = 0;
    for (int t = 0; t < result.targetSurface.mesh.vertexCount(); ++t) {
        const Eigen::Vector3d x = result.targetSurface.mesh.V.row(t).transpose();
        if ((x - Eigen::Vector3d(0, 1.522, 0.006)).norm() > 1e-3) continue;
        ++crotch;
        const double l = weightOf(weights[t], thighL), r = weightOf(weights[t], thighR);
        QVERIFY2(l > 0.4 && r > 0.4 && std::abs(l - r) < 0.02,
                 qPrintable(QString("crotch vertex %1: thigh_L %2, thigh_R %3").arg(t).arg(l).arg(r)));
    }
    QCOMPARE(crotch, 1);
}

void TestJointSymmetry::transferIgnoresNames() {
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Character target = loadCharacter(kSamples + "/f_dress.obj");
    const MarkerSet markers =
        loadMarkers(kMarkers + "/m_naked_to_f_dress.json", weldSurface(source).mesh, weldSurface(target).mesh);
    const TransferResult byOriginal = transferRig(source, target, markers);
    QVERIFY(byOriginal.inpaintedVertices > 10);  // the mirroring has vertices to act on
    const auto weights = weldedWeights(byOriginal.character, byOriginal.targetSurface);
    const auto maxDifference = [&](const TransferResult& r) {
        const auto w = weldedWeights(r.character, r.targetSurface);
        if (w.size() != weights.size()) return 1e9;
        double worst = 0;
        for (size_t v = 0; v < w.size(); ++v) {
            std::map<int, double> diff;
            for (const Influence& i : weights[v]) diff[i.joint] += i.weight;
            for (const Influence& i : w[v]) diff[i.joint] -= i.weight;
            for (const auto& [joint, d] : diff) worst = std::max(worst, std::abs(d));
        }
        return worst;
    };
    // Without the mirroring the weights differ: the comparison below can see a lost symmetry.
    TransferParams unmirrored;
    unmirrored.mirrorWeights = false;
    const double mirroring = maxDifference(transferRig(source, target, markers, unmirrored));
    QVERIFY2(mirroring > 1e-3, qPrintable(QString("mirroring changed weights by %1").arg(mirroring)));
    for (NamingStyle style : {NamingStyle::Rigify, NamingStyle::Mixamo}) {
        const TransferResult renamed = transferRig(renameJoints(source, style), target, markers);
        QCOMPARE(renamed.character.skeleton.joints[source.skeleton.find("arm_L")].name, renamedJoint("arm_L", style));
        const double d = maxDifference(renamed);
        QVERIFY2(
            d <= 1e-9,
            qPrintable(QString("%1: weights differ by %2").arg(QString::fromStdString(namingStyleName(style))).arg(d)));
    }
}

void TestJointSymmetry::renamesIntoEveryStyle() {
    const std::vector<std::pair<NamingStyle, std::vector<std::string>>> known = {
        // arm_L, l_upperarm, sheath_01_R, spine1, weapon_bow
        {NamingStyle::SuffixUnderscore, {"arm_L", "upperarm_L", "sheath_01_R", "spine1", "weapon_bow"}},
        {NamingStyle::PrefixLower, {"l_arm", "l_upperarm", "r_sheath_01", "spine1", "weapon_bow"}},
        {NamingStyle::SuffixDot, {"Arm.L", "Upperarm.L", "Sheath_01.R", "Spine1", "Weapon_bow"}},
        {NamingStyle::Rigify, {"arm.L.01", "upperarm.L.01", "sheath_01.R.01", "spine1", "weapon_bow"}},
        {NamingStyle::LeftRightWord, {"LeftArm", "LeftUpperarm", "RightSheath01", "Spine1", "WeaponBow"}},
        {NamingStyle::Mixamo,
         {"mixamorig:LeftArm", "mixamorig:LeftUpperarm", "mixamorig:RightSheath01", "mixamorig:Spine1",
          "mixamorig:WeaponBow"}},
        {NamingStyle::Biped,
         {"Bip01 L Arm", "Bip01 L Upperarm", "Bip01 R Sheath01", "Bip01 Spine1", "Bip01 WeaponBow"}}};
    const std::vector<std::string> names = {"arm_L", "l_upperarm", "sheath_01_R", "spine1", "weapon_bow"};
    for (const auto& [style, want] : known)
        for (size_t i = 0; i < names.size(); ++i) QCOMPARE(renamedJoint(names[i], style), want[i]);
    // Other rigs' names are read too: their side survives a rename.
    QCOMPARE(renamedJoint("upper_arm.L.01", NamingStyle::SuffixUnderscore), std::string("upper_arm_L"));
    QCOMPARE(renamedJoint("thigh.R.001", NamingStyle::PrefixLower), std::string("r_thigh"));
    QCOMPARE(renamedJoint("mixamorig:LeftUpLeg", NamingStyle::SuffixUnderscore), std::string("up_leg_L"));
    QCOMPARE(renamedJoint("Bip01 R UpperArm", NamingStyle::Rigify), std::string("upper_arm.R.01"));
    QCOMPARE(renamedJoint("Leftover", NamingStyle::SuffixUnderscore), std::string("leftover"));

    // Whole characters: every style and back to _L/_R keeps each side (the pairs of the names), the indices,
    // the skins and the clips; names stay unique.
    for (const char* sample : {"m_naked", "horse_celtic"}) {
        const Character original = loadCharacter(kSamples + "/" + sample + ".gltf");
        const std::vector<int> expected =
            pairsByOriginalNames(renameJoints(original, NamingStyle::SuffixUnderscore).skeleton);
        QCOMPARE(pairCount(expected), pairCount(pairsByOriginalNames(original.skeleton)));
        for (NamingStyle style : allNamingStyles()) {
            const Character renamed = renameJoints(original, style);
            std::set<std::string> unique;
            for (int j = 0; j < renamed.skeleton.jointCount(); ++j) {
                unique.insert(renamed.skeleton.joints[j].name);
                QCOMPARE(renamed.skeleton.joints[j].parent, original.skeleton.joints[j].parent);
                QVERIFY(renamed.skeleton.joints[j].globalBind == original.skeleton.joints[j].globalBind);
            }
            QCOMPARE(static_cast<int>(unique.size()), original.skeleton.jointCount());
            QCOMPARE(pairsByOriginalNames(renameJoints(renamed, NamingStyle::SuffixUnderscore).skeleton), expected);
            QCOMPARE(renamed.animations.size(), original.animations.size());
            for (size_t a = 0; a < renamed.animations.size(); ++a)
                for (size_t t = 0; t < renamed.animations[a].tracks.size(); ++t)
                    QCOMPARE(renamed.animations[a].tracks[t].joint, original.animations[a].tracks[t].joint);
            QCOMPARE(renamed.meshes.size(), original.meshes.size());
            for (size_t m = 0; m < renamed.meshes.size(); ++m)
                QCOMPARE(renamed.meshes[m].skin.weights.size(), original.meshes[m].skin.weights.size());
        }
    }
    // Two names that become one: the second gets a number.
    Character twins;
    twins.skeleton.joints.resize(2);
    twins.skeleton.joints[0].name = "arm_L";
    twins.skeleton.joints[1].name = "arm.L";
    const Character renamed = renameJoints(twins, NamingStyle::Mixamo);
    QCOMPARE(renamed.skeleton.joints[0].name, std::string("mixamorig:LeftArm"));
    QCOMPARE(renamed.skeleton.joints[1].name, std::string("mixamorig:LeftArm_2"));
}

void TestJointSymmetry::parsesStyleNames() {
    for (NamingStyle style : allNamingStyles()) QCOMPARE(parseNamingStyle(namingStyleName(style)), style);
    QCOMPARE(parseNamingStyle("Rigify"), NamingStyle::Rigify);
    QCOMPARE(parseNamingStyle("MIXAMO"), NamingStyle::Mixamo);
    QCOMPARE(parseNamingStyle("left-right-word"), NamingStyle::LeftRightWord);
    QCOMPARE(parseNamingStyle("biped"), NamingStyle::Biped);
    try {
        parseNamingStyle("klingon");
        QFAIL("no error for an unknown style");
    } catch (const InputError& e) {
        QVERIFY(std::string(e.what()).find("klingon") != std::string::npos);
        QVERIFY(std::string(e.what()).find("rigify") != std::string::npos);
    }
}

QTEST_GUILESS_MAIN(TestJointSymmetry)
#include "test_joint_symmetry.moc"
