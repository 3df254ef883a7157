#include "core/rig/target_maker.h"

#include "core/error.h"
#include "core/rig/skinning.h"

namespace rt {

namespace {

/// Rebinds `character` to the new global joint transforms: mesh posed by LBS with `skinGlobal` (the
/// joints' transforms as they deform the mesh, possibly with a stretch), skeleton rebound to `global`.
Character rebind(const Character& character, const Matrix4dList& global, const Matrix4dList& skinGlobal) {
    Character out = character;
    const Matrix4dList skin = skinningMatrices(character.skeleton, skinGlobal);
    for (size_t m = 0; m < out.meshes.size(); ++m) {
        Mesh& mesh = out.meshes[m];
        mesh.V = skinMesh(character.meshes[m], skin);
        if (mesh.N.rows() == mesh.V.rows()) {
            // Rotate normals with the blended linear part.
            for (int v = 0; v < mesh.vertexCount(); ++v) {
                if (mesh.skin.isEmpty() || mesh.skin.weights[v].empty()) continue;
                Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
                for (const Influence& w : mesh.skin.weights[v]) L += w.weight * skin[w.joint].block<3, 3>(0, 0);
                const Eigen::Vector3d n = L.inverse().transpose() * mesh.N.row(v).transpose();
                if (n.norm() > 0) mesh.N.row(v) = n.normalized().transpose();
            }
        }
    }
    for (int j = 0; j < out.skeleton.jointCount(); ++j) out.skeleton.joints[j].globalBind = global[j];
    out.skeleton.updateLocalsFromGlobals();
    return out;
}

Character rebind(const Character& character, const Matrix4dList& global) { return rebind(character, global, global); }

std::vector<bool> subtree(const Skeleton& sk, int root) {
    std::vector<bool> in(sk.jointCount(), false);
    in[root] = true;
    for (int j = root + 1; j < sk.jointCount(); ++j)
        if (sk.joints[j].parent >= 0 && in[sk.joints[j].parent]) in[j] = true;
    return in;
}

}  // namespace

Character reposeCharacter(const Character& character, const std::vector<JointTurn>& turns) {
    if (!character.isRigged()) throw InputError(character.sourcePath, "is not rigged");
    const Skeleton& sk = character.skeleton;
    Matrix4dList global;
    for (const auto& j : sk.joints) global.push_back(j.globalBind);
    for (const JointTurn& turn : turns) {
        const int j = sk.find(turn.joint);
        if (j < 0) throw InputError(character.sourcePath, "has no joint '" + turn.joint + "'");
        const Eigen::Vector3d pivot = global[j].block<3, 1>(0, 3);
        Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
        M.block<3, 3>(0, 0) = Eigen::AngleAxisd(turn.degrees * M_PI / 180.0, turn.axis.normalized()).toRotationMatrix();
        M.block<3, 1>(0, 3) = pivot - M.block<3, 3>(0, 0) * pivot;
        const std::vector<bool> in = subtree(sk, j);
        for (int k = 0; k < sk.jointCount(); ++k)
            if (in[k]) global[k] = M * global[k];
    }
    return rebind(character, global);
}

Character rescaleBones(const Character& character, const std::vector<std::pair<std::string, double>>& factors) {
    if (!character.isRigged()) throw InputError(character.sourcePath, "is not rigged");
    const Skeleton& bind = character.skeleton;
    Skeleton sk = bind;
    // The stretch of each changed bone, in bind space: a scale by f along the bone's axis, about its
    // parent joint. The parent's own vertices get it (a longer thigh is a longer thigh, not a stretched
    // knee), and at the child joint it agrees with the child's translation, so the blend stays seamless.
    std::vector<Eigen::Matrix4d> stretch(bind.jointCount(), Eigen::Matrix4d::Identity());
    for (const auto& [name, f] : factors) {
        const int j = sk.find(name);
        if (j < 0) throw InputError(character.sourcePath, "has no joint '" + name + "'");
        sk.joints[j].localBind.block<3, 1>(0, 3) *= f;
        const int p = bind.joints[j].parent;
        if (p < 0) continue;
        const Eigen::Vector3d a = bind.joints[p].globalBind.block<3, 1>(0, 3);
        const Eigen::Vector3d d = bind.joints[j].globalBind.block<3, 1>(0, 3) - a;
        if (d.norm() <= 0) continue;
        const Eigen::Vector3d u = d.normalized();
        Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
        S.block<3, 3>(0, 0) += (f - 1.0) * u * u.transpose();
        S.block<3, 1>(0, 3) = a - S.block<3, 3>(0, 0) * a;
        stretch[p] = S * stretch[p];
    }
    sk.updateGlobalsFromLocals();
    Matrix4dList global, skinGlobal;
    for (int j = 0; j < sk.jointCount(); ++j) {
        global.push_back(sk.joints[j].globalBind);
        // Moved rigidly with the joint, after the bind-space stretch: G' · B⁻¹ · S · B.
        skinGlobal.push_back(sk.joints[j].globalBind * bind.joints[j].globalBind.inverse() * stretch[j] * bind.joints[j].globalBind);
    }
    return rebind(character, global, skinGlobal);
}

std::vector<JointTurn> standardReposeTurns() {
    // Biped (0 A.D.) names; the character faces +Z, its left (+X) arm lowers by turning about -Z.
    return {{"arm_L", Eigen::Vector3d::UnitZ(), -15.0},
            {"arm_R", Eigen::Vector3d::UnitZ(), 15.0},
            {"thigh_L", Eigen::Vector3d::UnitZ(), 12.0},
            {"thigh_R", Eigen::Vector3d::UnitZ(), -12.0}};
}

std::vector<std::pair<std::string, double>> standardBoneFactors() {
    // The factor applies to the bone ending at the named joint.
    return {{"forearm_L", 1.25}, {"forearm_R", 1.25},  // upper arms
            {"hand_L", 0.85},    {"hand_R", 0.85},     // forearms
            {"leg_L", 1.2},      {"leg_R", 1.2},       // thighs
            {"foot_L", 0.85},    {"foot_R", 0.85}};    // shins
}

MarkerSet moveMarkerTargets(const MarkerSet& markers, const TriMesh& movedTarget) {
    MarkerSet out = markers;
    for (MarkerPair& p : out.pairs)
        if (p.target >= 0 && p.target < movedTarget.vertexCount()) p.targetPosition = movedTarget.V.row(p.target).transpose();
    return out;
}

}  // namespace rt
