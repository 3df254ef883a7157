// A symmetric target keeps a symmetric skeleton (core/rig/skeleton_mirror.h): the sample's own rig is left
// exactly as it is, joints placed askew on one side are averaged with their mirrors, and a limb the target
// bends on one side only is left alone.
#include <QtTest>

#include "core/correspondence/closest_point.h"
#include "core/evaluation/target_maker.h"
#include "core/io/character_io.h"
#include "core/rig/skeleton_mirror.h"

using namespace rt;

namespace {

const std::string kSamples = RT_SAMPLES_DIR;

/// Every vertex matched to itself (a face using it, its corner's barycentric coordinate 1): the
/// correspondence of a target with the source's own topology.
CorrespondenceResult identityMatches(const TriMesh& mesh) {
    CorrespondenceResult corr;
    corr.targetToSource.resize(mesh.vertexCount());
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            SurfacePoint& sp = corr.targetToSource[mesh.F(f, k)];
            if (sp.isValid()) continue;
            sp.face = f;
            sp.bary = Eigen::Vector3d::Zero();
            sp.bary[k] = 1;
        }
    return corr;
}

std::vector<Eigen::Vector3d> jointPositions(const Skeleton& sk) {
    std::vector<Eigen::Vector3d> q;
    for (const Joint& j : sk.joints) q.push_back(j.globalBind.block<3, 1>(0, 3));
    return q;
}

struct Fixture {
    Character character;
    WeldedSurface surface;
    std::vector<std::vector<Influence>> weights;
    ClosestPointTree tree;
    explicit Fixture(const Character& c) : character(c), surface(weldSurface(c)), weights(weldedWeights(c, surface)) {
        tree.build(surface.mesh);
    }
};

}  // namespace

class TestSkeletonMirror : public QObject {
    Q_OBJECT
private slots:
    void ownRigIsLeftAsItIs();
    void askewJointsAreAveraged();
    void limbBentOnOneSideIsLeftAlone();
};

void TestSkeletonMirror::ownRigIsLeftAsItIs() {
    for (const char* name : {"m_naked", "horse_celtic"}) {
        const Fixture f(loadCharacter(kSamples + "/" + name + ".gltf"));
        const SkeletonMirror mirror = findSkeletonMirror(f.character.skeleton, f.weights, f.surface.mesh, f.surface.mesh, f.tree,
                                                         identityMatches(f.surface.mesh), {});
        QVERIFY2(!mirror.isEmpty(), name);
        int symmetric = 0, paired = 0;
        for (size_t j = 0; j < mirror.jointMirror.size(); ++j) {
            symmetric += mirror.symmetric[j];
            paired += mirror.jointMirror[j] != static_cast<int>(j);
        }
        qInfo("%s: %d of %zu joints symmetric, %d paired", name, symmetric, mirror.jointMirror.size(), paired);
        QString off;
        for (size_t j = 0; j < mirror.jointMirror.size(); ++j)
            if (!mirror.symmetric[j]) off += QString::fromStdString(f.character.skeleton.joints[j].name) + " ";
        qInfo("not symmetric: %s", qPrintable(off));
        QVERIFY(paired >= 10);
        QVERIFY(symmetric >= paired);
        // The limbs in particular (m_naked; the horse's legs but its thighs, whose artist weighted the two
        // sides' thighs differently).
        const std::vector<std::string> limbs = std::string(name) == "m_naked"
            ? std::vector<std::string>{"shoulder_L", "arm_L", "forearm_L", "hand_L", "thigh_L", "leg_L", "foot_L"}
            : std::vector<std::string>{"l_upperarm", "l_arm"};
        for (const std::string& limb : limbs) {
            const int j = f.character.skeleton.find(limb);
            QVERIFY2(j >= 0 && mirror.symmetric[j] && mirror.symmetric[mirror.jointMirror[j]] && mirror.jointMirror[j] != j,
                     limb.c_str());
        }
        std::vector<Eigen::Vector3d> q = jointPositions(f.character.skeleton);
        const std::vector<Eigen::Vector3d> before = q;
        symmetriseJoints(mirror, q);
        for (size_t j = 0; j < q.size(); ++j) QCOMPARE((q[j] - before[j]).norm(), 0.0);
    }
}

void TestSkeletonMirror::askewJointsAreAveraged() {
    const Fixture f(loadCharacter(kSamples + "/m_naked.gltf"));
    const Skeleton& sk = f.character.skeleton;
    const SkeletonMirror mirror =
        findSkeletonMirror(sk, f.weights, f.surface.mesh, f.surface.mesh, f.tree, identityMatches(f.surface.mesh), {});
    QVERIFY(!mirror.isEmpty());
    const double diagonal = boundingBoxDiagonal(f.surface.mesh.V);
    std::vector<Eigen::Vector3d> q = jointPositions(sk);
    const std::vector<Eigen::Vector3d> rest = q;
    // The left arm placed 2 % of the diagonal too high and 1 % too far out, as a transfer from pairs
    // suggested on one side may: each side moves halfway to the other's reflection, less the dead zone
    // (0.25 % of the diagonal), the right one reflected (out becomes out on its own side).
    const Eigen::Vector3d off(0.01 * diagonal, 0.02 * diagonal, 0);
    for (const char* name : {"arm_L", "forearm_L", "hand_L"}) q[sk.find(name)] += off;
    symmetriseJoints(mirror, q);
    const Eigen::Vector3d n = mirror.normal, reflected = off - 2 * off.dot(n) * n;
    const double step = 0.5 * off.norm() - 0.0025 * diagonal;
    for (const char* side : {"arm", "forearm", "hand"}) {
        const int l = sk.find(std::string(side) + "_L"), r = sk.find(std::string(side) + "_R");
        QVERIFY(mirror.symmetric[l] && mirror.symmetric[r]);
        const Eigen::Vector3d left = q[l] - rest[l], right = q[r] - rest[r];
        const Eigen::Vector3d wantLeft = off - step * off.normalized(), wantRight = step * reflected.normalized();
        QVERIFY2((left - wantLeft).norm() < 1e-6 * diagonal && (right - wantRight).norm() < 1e-6 * diagonal,
                 qPrintable(QString("%1: left (%2 %3 %4), right (%5 %6 %7) of the diagonal")
                                .arg(side).arg(left.x() / diagonal).arg(left.y() / diagonal).arg(left.z() / diagonal)
                                .arg(right.x() / diagonal).arg(right.y() / diagonal).arg(right.z() / diagonal)));
        QVERIFY(right.x() < 0);  // out on the right side is −x
    }
    for (const char* name : {"thigh_L", "leg_L", "chest", "head"}) QCOMPARE((q[sk.find(name)] - rest[sk.find(name)]).norm(), 0.0);
}

void TestSkeletonMirror::limbBentOnOneSideIsLeftAlone() {
    // The left fingers bent 60° in the target: their vertices have no mirror on the other side, so the
    // fingers' joints keep their own places while the legs, alike on both sides, are still averaged. (Bent at
    // the elbow, more than a tenth of the surface has no mirror and nothing is averaged.)
    const Character source = loadCharacter(kSamples + "/m_naked.gltf");
    const Fixture f(reposeCharacter(source, {{"finger_L", Eigen::Vector3d::UnitZ(), 60.0}}));
    const Skeleton& sk = f.character.skeleton;
    const WeldedSurface rest = weldSurface(source);
    const SkeletonMirror mirror = findSkeletonMirror(source.skeleton, weldedWeights(source, rest), rest.mesh, f.surface.mesh,
                                                     f.tree, identityMatches(f.surface.mesh), {});
    QVERIFY(!mirror.isEmpty());
    for (const char* name : {"finger_L", "finger_R", "fingertip_L", "fingertip_R"})
        QVERIFY2(!mirror.symmetric[sk.find(name)], name);
    for (const char* name : {"thigh_L", "leg_L", "foot_R", "hip"}) QVERIFY2(mirror.symmetric[sk.find(name)], name);
    std::vector<Eigen::Vector3d> q = jointPositions(sk);
    const std::vector<Eigen::Vector3d> placed = q;
    q[sk.find("leg_L")] += Eigen::Vector3d(0, 0.02 * boundingBoxDiagonal(f.surface.mesh.V), 0);
    q[sk.find("fingertip_L")] += Eigen::Vector3d(0, 0.02 * boundingBoxDiagonal(f.surface.mesh.V), 0);
    const std::vector<Eigen::Vector3d> moved = q;
    symmetriseJoints(mirror, q);
    QCOMPARE((q[sk.find("fingertip_L")] - moved[sk.find("fingertip_L")]).norm(), 0.0);
    QCOMPARE((q[sk.find("fingertip_R")] - moved[sk.find("fingertip_R")]).norm(), 0.0);
    QVERIFY((q[sk.find("leg_R")] - placed[sk.find("leg_R")]).norm() > 0);
}

QTEST_APPLESS_MAIN(TestSkeletonMirror)
#include "test_skeleton_mirror.moc"
