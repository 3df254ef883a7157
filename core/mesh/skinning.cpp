#include "core/mesh/skinning.h"

#include <algorithm>

#include "core/error.h"

namespace rt {

namespace {

template <typename T, typename Lerp>
T sampleTrack(const std::vector<Key<T>>& keys, double time, Lerp lerp) {
    if (time <= keys.front().time) return keys.front().value;
    if (time >= keys.back().time) return keys.back().value;
    auto it = std::upper_bound(keys.begin(), keys.end(), time, [](double t, const Key<T>& k) { return t < k.time; });
    const Key<T>& b = *it;
    const Key<T>& a = *(it - 1);
    const double span = b.time - a.time;
    const double u = span > 0 ? (time - a.time) / span : 0.0;
    return lerp(a.value, b.value, u);
}

}  // namespace

void decompose(const Eigen::Matrix4d& m, Eigen::Vector3d& t, Eigen::Quaterniond& r, Eigen::Vector3d& s) {
    t = m.block<3, 1>(0, 3);
    Eigen::Matrix3d a = m.block<3, 3>(0, 0);
    for (int k = 0; k < 3; ++k) s[k] = a.col(k).norm();
    if (a.determinant() < 0) s[0] = -s[0];
    for (int k = 0; k < 3; ++k)
        if (s[k] != 0) a.col(k) /= s[k];
    // Re-orthonormalise against round-off before converting.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d rot = svd.matrixU() * svd.matrixV().transpose();
    r = Eigen::Quaterniond(rot).normalized();
}

Eigen::Matrix4d compose(const Eigen::Vector3d& t, const Eigen::Quaterniond& r, const Eigen::Vector3d& s) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = r.normalized().toRotationMatrix() * s.asDiagonal();
    m.block<3, 1>(0, 3) = t;
    return m;
}

Matrix4dList bindLocalPose(const Skeleton& skeleton) {
    Matrix4dList out;
    out.reserve(skeleton.joints.size());
    for (const auto& j : skeleton.joints) out.push_back(j.localBind);
    return out;
}

Matrix4dList sampleLocalPose(const Skeleton& skeleton, const Animation& clip, double time) {
    Matrix4dList local = bindLocalPose(skeleton);
    for (const auto& track : clip.tracks) {
        if (track.joint < 0 || track.joint >= skeleton.jointCount()) continue;
        Eigen::Vector3d t, s;
        Eigen::Quaterniond r;
        decompose(local[track.joint], t, r, s);
        if (!track.translation.empty())
            t = sampleTrack(track.translation, time,
                            [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) { return (1 - u) * a + u * b; });
        if (!track.rotation.empty())
            r = sampleTrack(track.rotation, time, [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) {
                return a.slerp(u, b);
            });
        if (!track.scale.empty())
            s = sampleTrack(track.scale, time,
                            [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) { return (1 - u) * a + u * b; });
        local[track.joint] = compose(t, r, s);
    }
    return local;
}

Matrix4dList globalPose(const Skeleton& skeleton, const Matrix4dList& local) {
    Matrix4dList global(local.size());
    for (int i = 0; i < skeleton.jointCount(); ++i) {
        const int p = skeleton.joints[i].parent;
        global[i] = (p >= 0 ? global[p] : skeleton.rootParent) * local[i];
    }
    return global;
}

Matrix4dList skinningMatrices(const Skeleton& skeleton, const Matrix4dList& global) {
    Matrix4dList out(global.size());
    for (int i = 0; i < skeleton.jointCount(); ++i) out[i] = global[i] * skeleton.joints[i].inverseBind;
    return out;
}

Eigen::MatrixX3d skinMesh(const Mesh& mesh, const Matrix4dList& skinning) {
    if (mesh.skin.isEmpty()) return mesh.V;
    Eigen::MatrixX3d out(mesh.V.rows(), 3);
    for (int v = 0; v < mesh.vertexCount(); ++v) {
        const auto& list = mesh.skin.weights[v];
        const Eigen::Vector4d p(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2), 1.0);
        if (list.empty()) {
            out.row(v) = mesh.V.row(v);
            continue;
        }
        Eigen::Vector4d q = Eigen::Vector4d::Zero();
        for (const auto& w : list) q += w.weight * (skinning[w.joint] * p);
        out.row(v) = q.head<3>().transpose();
    }
    return out;
}

std::vector<Eigen::MatrixX3d> poseCharacter(const Character& character, int clip, double time) {
    const Skeleton& sk = character.skeleton;
    const Matrix4dList local = clip >= 0 ? sampleLocalPose(sk, character.animations.at(clip), time) : bindLocalPose(sk);
    const Matrix4dList skin = skinningMatrices(sk, globalPose(sk, local));
    std::vector<Eigen::MatrixX3d> out;
    for (const auto& m : character.meshes) out.push_back(skinMesh(m, skin));
    return out;
}

Character poseCharacterBind(const Character& character, const Matrix4dList& motion, const Matrix4dList& skinning) {
    Character out = character;
    const int J = character.skeleton.jointCount();
    if (static_cast<int>(motion.size()) != J || static_cast<int>(skinning.size()) != J)
        throw InputError(character.sourcePath, "pose does not match the skeleton");
    for (Mesh& mesh : out.meshes) {
        if (mesh.skin.isEmpty()) continue;
        mesh.V = skinMesh(mesh, skinning);
        if (mesh.N.rows() != mesh.V.rows()) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
            for (const Influence& w : mesh.skin.weights[v])
                if (w.joint >= 0 && w.joint < J) L += w.weight * skinning[w.joint].block<3, 3>(0, 0);
            if (std::abs(L.determinant()) <= 1e-300) continue;
            const Eigen::Vector3d n = L.inverse().transpose() * mesh.N.row(v).transpose();
            if (n.norm() > 0) mesh.N.row(v) = n.normalized().transpose();
        }
    }
    for (int j = 0; j < J; ++j) out.skeleton.joints[j].globalBind = motion[j] * character.skeleton.joints[j].globalBind;
    out.skeleton.updateLocalsFromGlobals();
    return out;
}

}  // namespace rt
