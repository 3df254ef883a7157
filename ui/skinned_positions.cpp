#include "ui/skinned_positions.h"

#include <cstring>

#include "core/mesh/skinning.h"

namespace rt::ui {

void SkinnedPositions::build(const Character& character) {
    m_source = &character;
    m_vertexCount = character.vertexCount();
    m_bind.resize(3 * static_cast<size_t>(m_vertexCount));
    m_first.assign(1, 0);
    m_joint.clear();
    m_weight.clear();
    size_t v = 0;
    for (const Mesh& mesh : character.meshes) {
        for (int i = 0; i < mesh.vertexCount(); ++i, ++v) {
            for (int k = 0; k < 3; ++k) m_bind[3 * v + k] = static_cast<float>(mesh.V(i, k));
            if (!mesh.skin.isEmpty())
                for (const Influence& inf : mesh.skin.weights[i]) {
                    m_joint.push_back(inf.joint);
                    m_weight.push_back(static_cast<float>(inf.weight));
                }
            m_first.push_back(static_cast<int>(m_joint.size()));
        }
    }
}

void SkinnedPositions::pose(const Character& character, int clip, double seconds, float* out) const {
    const Skeleton& sk = character.skeleton;
    const bool animated = clip >= 0 && clip < static_cast<int>(character.animations.size());
    if (sk.isEmpty() || m_joint.empty()) {
        std::memcpy(out, m_bind.data(), m_bind.size() * sizeof(float));
        return;
    }
    const Matrix4dList local = animated ? sampleLocalPose(sk, character.animations[clip], seconds) : bindLocalPose(sk);
    const Matrix4dList skin = skinningMatrices(sk, globalPose(sk, local));
    m_skin.resize(12 * skin.size());
    for (size_t j = 0; j < skin.size(); ++j)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m_skin[12 * j + 4 * r + c] = static_cast<float>(skin[j](r, c));
    const int jointCount = static_cast<int>(skin.size());
    for (int v = 0; v < m_vertexCount; ++v) {
        const float* p = &m_bind[3 * static_cast<size_t>(v)];
        float* q = out + 3 * static_cast<size_t>(v);
        const int a = m_first[v], b = m_first[v + 1];
        if (a == b) {  // no weights: the rest position (as skinMesh)
            q[0] = p[0], q[1] = p[1], q[2] = p[2];
            continue;
        }
        float x = 0, y = 0, z = 0;
        for (int i = a; i < b; ++i) {
            const int j = m_joint[i];
            if (j < 0 || j >= jointCount) continue;
            const float* m = &m_skin[12 * static_cast<size_t>(j)];
            const float w = m_weight[i];
            x += w * (m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3]);
            y += w * (m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7]);
            z += w * (m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]);
        }
        q[0] = x, q[1] = y, q[2] = z;
    }
}

}  // namespace rt::ui
