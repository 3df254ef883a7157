#include "core/evaluation/target_maker.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.h"
#include "core/mesh/skinning.h"
#include "core/rig/joint_renaming.h"
#include "core/rig/skin_transfer.h"
#include "core/rig/weight_touchup.h"

namespace rt {

namespace {

/// A name's side and words, separators and case dropped: "arm_L", "Arm.L", "arm.L.01", "LeftArm",
/// "mixamorig:LeftArm" and "Bip01 L Arm" all read "leftarm" (and "sheath_01_R" as "rightsheath01", as
/// Mixamo's "RightSheath01" does).
std::string styleFreeKey(const std::string& name) {
    std::string key = renamedJoint(name, NamingStyle::LeftRightWord);
    for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return key;
}

/// The joint `name` of `character` (any style), or InputError naming the character.
int jointOf(const Character& character, const std::string& name) {
    const int j = findJointInAnyStyle(character.skeleton, name, character.sourcePath);
    if (j < 0) throw InputError(character.sourcePath, "has no joint '" + name + "'");
    return j;
}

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

int findJointInAnyStyle(const Skeleton& skeleton, const std::string& name, const std::string& path) {
    const int exact = skeleton.find(name);
    if (exact >= 0) return exact;
    const std::string key = styleFreeKey(name);
    int found = -1;
    for (int j = 0; j < skeleton.jointCount(); ++j) {
        if (styleFreeKey(skeleton.joints[j].name) != key) continue;
        if (found >= 0)
            throw InputError(path, "joints '" + skeleton.joints[found].name + "' and '" + skeleton.joints[j].name +
                                       "' both read as '" + name + "'");
        found = j;
    }
    return found;
}

Character reposeCharacter(const Character& character, const std::vector<JointTurn>& turns) {
    if (!character.isRigged()) throw InputError(character.sourcePath, "is not rigged");
    const Skeleton& sk = character.skeleton;
    Matrix4dList global;
    for (const auto& j : sk.joints) global.push_back(j.globalBind);
    for (const JointTurn& turn : turns) {
        const int j = jointOf(character, turn.joint);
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
        const int j = jointOf(character, name);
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

Character splitCharacter(const Character& character, const std::vector<std::string>& partRoots, bool ownSideWeights) {
    if (!character.isRigged()) throw InputError(character.sourcePath, "is not rigged");
    const Skeleton& sk = character.skeleton;
    std::vector<bool> inPart(sk.jointCount(), false);
    for (const std::string& name : partRoots) {
        const int j = jointOf(character, name);
        const std::vector<bool> sub = subtree(sk, j);
        for (int k = 0; k < sk.jointCount(); ++k) inPart[k] = inPart[k] || sub[k];
    }
    Character out = character;
    out.meshes.clear();
    for (const Mesh& mesh : character.meshes) {
        std::vector<bool> vertexInPart(mesh.vertexCount(), false);
        if (!mesh.skin.isEmpty())
            for (int v = 0; v < mesh.vertexCount(); ++v) {
                int best = -1;
                double bw = -1;
                for (const Influence& w : mesh.skin.weights[v])
                    if (w.weight > bw) bw = w.weight, best = w.joint;
                vertexInPart[v] = best >= 0 && inPart[best];
            }
        std::vector<int> faceOf[2];
        for (int f = 0; f < mesh.faceCount(); ++f) {
            int n = 0;
            for (int k = 0; k < 3; ++k) n += vertexInPart[mesh.F(f, k)];
            faceOf[n >= 2 ? 1 : 0].push_back(f);
        }
        if (faceOf[0].empty() || faceOf[1].empty()) {
            out.meshes.push_back(mesh);
            continue;
        }
        for (int part = 0; part < 2; ++part) {
            std::vector<int> newIndex(mesh.vertexCount(), -1), old;
            for (int f : faceOf[part])
                for (int k = 0; k < 3; ++k)
                    if (newIndex[mesh.F(f, k)] < 0) newIndex[mesh.F(f, k)] = static_cast<int>(old.size()), old.push_back(mesh.F(f, k));
            Mesh m;
            m.name = mesh.name + "." + std::to_string(part + 1);
            m.material = mesh.material;
            const int n = static_cast<int>(old.size());
            m.V.resize(n, 3);
            if (mesh.N.rows() == mesh.vertexCount()) m.N.resize(n, 3);
            if (mesh.UV.rows() == mesh.vertexCount()) m.UV.resize(n, 2);
            if (!mesh.skin.isEmpty()) m.skin.weights.resize(n);
            for (int i = 0; i < n; ++i) {
                m.V.row(i) = mesh.V.row(old[i]);
                if (m.N.rows() == n) m.N.row(i) = mesh.N.row(old[i]);
                if (m.UV.rows() == n) m.UV.row(i) = mesh.UV.row(old[i]);
                if (mesh.skin.isEmpty()) continue;
                m.skin.weights[i] = mesh.skin.weights[old[i]];
                if (!ownSideWeights) continue;
                std::vector<Influence> own;
                for (const Influence& w : m.skin.weights[i])
                    if (inPart[w.joint] == (part == 1)) own.push_back(w);
                if (!own.empty()) m.skin.weights[i] = own;
            }
            if (ownSideWeights) m.skin.normalize();
            m.F.resize(static_cast<int>(faceOf[part].size()), 3);
            for (size_t i = 0; i < faceOf[part].size(); ++i)
                for (int k = 0; k < 3; ++k) m.F(static_cast<int>(i), k) = newIndex[mesh.F(faceOf[part][i], k)];
            out.meshes.push_back(std::move(m));
        }
    }
    return out;
}

Character layerCharacters(const Character& base, const Character& layer) {
    const std::string file = layer.sourcePath.empty() ? "<layer>" : layer.sourcePath;
    if (base.skeleton.isEmpty() || layer.skeleton.isEmpty()) throw InputError(file, "both characters must be rigged to be layered");
    const int J = layer.skeleton.jointCount();
    std::vector<int> jointOf(J, -1);
    for (int j = 0; j < J; ++j) jointOf[j] = base.skeleton.find(layer.skeleton.joints[j].name);
    Character out = base;
    const int materialOffset = static_cast<int>(out.materials.size());
    out.materials.insert(out.materials.end(), layer.materials.begin(), layer.materials.end());
    for (Mesh m : layer.meshes) {
        if (m.material >= 0) m.material += materialOffset;
        for (auto& list : m.skin.weights)
            for (Influence& inf : list) {
                const bool known = inf.joint >= 0 && inf.joint < J;
                const int j = known ? jointOf[inf.joint] : -1;
                if (j < 0 && inf.weight > 0)
                    throw InputError(file, known ? "the layer's joint '" + layer.skeleton.joints[inf.joint].name + "' is not in the base"
                                                 : "a weight names joint " + std::to_string(inf.joint) + ", beyond the layer's skeleton");
                inf.joint = std::max(j, 0);
            }
        m.name = "layer_" + m.name;
        out.meshes.push_back(std::move(m));
    }
    return out;
}

std::vector<JointTurn> tPoseTurns(const Character& biped) {
    const Skeleton& sk = biped.skeleton;
    const auto position = [&](const std::string& name) -> Eigen::Vector3d {
        return sk.joints[jointOf(biped, name)].globalBind.block<3, 1>(0, 3);
    };
    const auto own = [&](const std::string& name) { return sk.joints[jointOf(biped, name)].name; };
    // Angle below the horizontal, in the frontal (XY) plane, of the bone a → b on the side whose outward
    // direction is x (+1 left, −1 right).
    const auto below = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double x) {
        return std::atan2(a.y() - b.y(), x * (b.x() - a.x())) * 180.0 / M_PI;
    };
    std::vector<JointTurn> turns;
    for (const auto& [side, x] : {std::pair<std::string, double>{"L", 1.0}, {"R", -1.0}}) {
        const Eigen::Vector3d arm = position("arm_" + side), fore = position("forearm_" + side), hand = position("hand_" + side);
        const double upper = below(arm, fore, x), lower = below(fore, hand, x);
        // The left arm rises by turning about +Z, the right about −Z; the forearm then lies at lower − upper.
        turns.push_back({own("arm_" + side), Eigen::Vector3d::UnitZ(), x * upper});
        turns.push_back({own("forearm_" + side), Eigen::Vector3d::UnitZ(), x * (lower - upper)});
    }
    return turns;
}

namespace {

/// The vertex of `mesh` nearest `position`, and its position (vertex 0 for a non-finite position).
void snapToNearest(const TriMesh& mesh, int& index, Eigen::Vector3d& position) {
    index = std::max(0, nearestVertex(mesh.V, position));
    position = mesh.V.row(index).transpose();
}

}  // namespace

MarkerSet snapMarkerTargets(const MarkerSet& markers, const TriMesh& target) {
    MarkerSet m = markers;
    for (MarkerPair& p : m.pairs) snapToNearest(target, p.target, p.targetPosition);
    return m;
}

MarkerSet snapMarkerSources(const MarkerSet& markers, const TriMesh& source) {
    MarkerSet m = markers;
    for (MarkerPair& p : m.pairs) snapToNearest(source, p.source, p.sourcePosition);
    return m;
}

MarkerSet moveMarkerTargets(const MarkerSet& markers, const TriMesh& movedTarget) {
    MarkerSet out = markers;
    for (MarkerPair& p : out.pairs)
        if (p.target >= 0 && p.target < movedTarget.vertexCount()) p.targetPosition = movedTarget.V.row(p.target).transpose();
    return out;
}

Character symmetrisedRig(const Character& character, int* mirrored) {
    if (!character.isRigged()) throw InputError(character.sourcePath, "is not rigged");
    const WeldedSurface surface = weldSurface(character);
    const WeightSymmetry symmetry = findWeightSymmetry(surface.mesh, character.skeleton);
    if (symmetry.isEmpty()) throw InputError(character.sourcePath, "has no mirror symmetry (mesh and skeleton)");
    // Each welded vertex's mirror's weights, joints swapped for their mirrors (the weight tools' mirror).
    VertexWeights mirror = weldedWeights(character, surface);
    mirrorWeights(mirror, symmetry.vertexMirror, symmetry.jointMirror, std::vector<char>(mirror.size(), 1));
    Character out = character;
    int count = 0;
    for (size_t m = 0; m < out.meshes.size(); ++m) {
        Mesh& mesh = out.meshes[m];
        if (mesh.skin.weights.size() != static_cast<size_t>(mesh.vertexCount())) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            const int w = surface.welded(static_cast<int>(m), v);
            if (w < 0 || symmetry.vertexMirror[w] < 0) continue;
            std::vector<Influence>& own = mesh.skin.weights[v];
            for (Influence& inf : own) inf.weight *= 0.5;
            for (const Influence& inf : mirror[w]) own.push_back({inf.joint, 0.5 * inf.weight});
            ++count;
        }
        mesh.skin.limitInfluences(8);  // repeated joints merged, sorted by weight and renormalised
    }
    if (mirrored) *mirrored = count;
    return out;
}

}  // namespace rt
