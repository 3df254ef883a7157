#include "core/mesh/character_transform.h"

#include <cmath>

#include "core/error.h"

namespace rt {

Eigen::Matrix4d similarityTransform(double scale, const Eigen::Vector3d& axis, double degrees,
                                    const Eigen::Vector3d& translation) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d a = axis.norm() > 0 ? axis.normalized() : Eigen::Vector3d::UnitY();
    M.block<3, 3>(0, 0) = scale * Eigen::AngleAxisd(degrees * M_PI / 180.0, a).toRotationMatrix();
    M.block<3, 1>(0, 3) = translation;
    return M;
}

Character transformCharacter(const Character& character, const Eigen::Matrix4d& similarity) {
    const Eigen::Matrix3d A = similarity.block<3, 3>(0, 0);
    const double det = A.determinant();
    if (!(det > 0)) throw InputError(character.sourcePath, "the transform is not a similarity with positive scale");
    const double s = std::cbrt(det);
    const Eigen::Matrix3d R = A / s;
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6)
        throw InputError(character.sourcePath, "the transform is not a similarity (shear or unequal scales)");
    const Eigen::Vector3d t = similarity.block<3, 1>(0, 3);
    Character out = character;
    for (Mesh& m : out.meshes) {
        for (int v = 0; v < m.vertexCount(); ++v) m.V.row(v) = (A * m.V.row(v).transpose() + t).transpose();
        if (m.N.rows() == m.V.rows())
            for (int v = 0; v < m.vertexCount(); ++v) m.N.row(v) = (R * m.N.row(v).transpose()).transpose();
    }
    if (out.skeleton.isEmpty()) return out;
    // Frames stay rigid: G' = [R·G_rot, s·R·G_pos + t]. With S = diag(s, s, s, 1) that is [R t]·S·G·S⁻¹ =
    // P'·(S·L·S⁻¹) for a root (G = P·L, P = rootParent) with P' = [R t]·S·P·S⁻¹, which is rigid: the turn and
    // the move go above the skeleton, as the skeleton transfer puts the alignment, so every local keeps its
    // rotation and scales its translation by s, and the clips' keys do the same.
    Eigen::Matrix4d Rt = Eigen::Matrix4d::Identity(), S = Eigen::Matrix4d::Identity();
    Rt.block<3, 3>(0, 0) = R;
    Rt.block<3, 1>(0, 3) = t;
    S.block<3, 3>(0, 0) *= s;
    out.skeleton.rootParent = Rt * S * character.skeleton.rootParent * S.inverse();
    for (Joint& j : out.skeleton.joints) {
        const Eigen::Matrix4d G = j.globalBind;
        j.globalBind.block<3, 3>(0, 0) = R * G.block<3, 3>(0, 0);
        j.globalBind.block<3, 1>(0, 3) = s * R * G.block<3, 1>(0, 3) + t;
    }
    out.skeleton.updateLocalsFromGlobals();
    for (Animation& clip : out.animations)
        for (JointTrack& track : clip.tracks)
            for (auto& k : track.translation) k.value *= s;
    return out;
}

}  // namespace rt
