#include "core/rig/joint_placement.h"

#include "core/error.h"
#include "core/rig/animation_transfer.h"
#include "core/rig/skeleton_transfer.h"

namespace rt {

double legLengthRatio(const Skeleton& source, const Skeleton& target, const Character& sourceCharacter) {
    const int J = source.jointCount();
    std::vector<bool> drives(J, false);
    for (const Mesh& m : sourceCharacter.meshes)
        for (const auto& w : m.skin.weights)
            for (const Influence& inf : w)
                if (inf.joint >= 0 && inf.joint < J && inf.weight > 0.5) drives[inf.joint] = true;
    return chainLengthRatio(source, target, drives);
}

Character placeJoints(const Character& rig, const Character& source, const std::vector<JointPlacement>& placements) {
    if (rig.skeleton.jointCount() != source.skeleton.jointCount())
        throw InputError("<rig>", "the rig's skeleton does not match the source's (" + std::to_string(rig.skeleton.jointCount()) +
                                      " joints against " + std::to_string(source.skeleton.jointCount()) + ")");
    // Placements name the source's joints: errors name the source file.
    const std::string where = source.sourcePath.empty() ? "<rig>" : source.sourcePath;
    Character out = rig;
    Skeleton& sk = out.skeleton;
    for (const JointPlacement& p : placements) {
        const int j = sk.find(p.joint);
        if (j < 0) throw InputError(where, "has no joint named '" + p.joint + "' to place");
        if (!p.position.allFinite()) throw InputError(where, "joint '" + p.joint + "' placed at a non-finite position");
        const Eigen::Vector3d delta = p.position - sk.joints[j].globalBind.block<3, 1>(0, 3);
        sk.joints[j].globalBind.block<3, 1>(0, 3) = p.position;
        // A root moves its frame above along, so the clips' root translations keep their meaning.
        if (sk.joints[j].parent < 0) sk.rootParent.block<3, 1>(0, 3) += delta;
    }
    sk.updateLocalsFromGlobals();
    out.animations = transferAnimations(source.skeleton, sk, source.animations, legLengthRatio(source.skeleton, sk, source));
    return out;
}

}  // namespace rt
