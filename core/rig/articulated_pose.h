#pragma once
// The pose model of the articulated pre-fit (core/rig/articulated_prefit.h): linear blend skinning of a
// source under per-joint turns and bone-length factors, with the lever arms its Gauss–Newton steps need.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/mesh/character.h"
#include "core/mesh/skinning.h"

namespace rt {

/// Per joint: its own skin weight summed over every vertex.
inline std::vector<double> jointWeights(const Skeleton& sk, const std::vector<std::vector<Influence>>& weights) {
    const int J = sk.jointCount();
    std::vector<double> mass(J, 0.0);
    for (const auto& list : weights)
        for (const Influence& inf : list)
            if (inf.joint >= 0 && inf.joint < J) mass[inf.joint] += inf.weight;
    return mass;
}

/// Per joint: the skin weight summed over every vertex, of the joint and all joints below it (how much
/// geometry moves when it turns).
inline std::vector<double> subtreeWeights(const Skeleton& sk, const std::vector<std::vector<Influence>>& weights) {
    const int J = sk.jointCount();
    std::vector<double> mass = jointWeights(sk, weights);
    for (int j = J - 1; j >= 0; --j)  // topological order: children after their parents
        if (sk.joints[j].parent >= 0) mass[sk.joints[j].parent] += mass[j];
    return mass;
}

/// Per joint its bone axis (bind space): towards its child with the most geometry below it, else from its
/// parent; zero for a root with no child apart. The pose fit's twist prior is on the turn about it.
inline std::vector<Eigen::Vector3d> boneAxes(const Skeleton& sk, const std::vector<std::vector<Influence>>& weights) {
    const int J = sk.jointCount();
    std::vector<Eigen::Vector3d> axis(J, Eigen::Vector3d::Zero());
    const std::vector<double> below = subtreeWeights(sk, weights);
    const auto pos = [&](int j) { return Eigen::Vector3d(sk.joints[j].globalBind.block<3, 1>(0, 3)); };
    for (int j = 0; j < J; ++j) {
        int best = -1;
        for (int c : sk.children(j))
            if ((pos(c) - pos(j)).norm() > 0 && (best < 0 || below[c] > below[best])) best = c;
        const int p = sk.joints[j].parent;
        const Eigen::Vector3d d = best >= 0 ? Eigen::Vector3d(pos(best) - pos(j))
                                            : (p >= 0 ? Eigen::Vector3d(pos(j) - pos(p)) : Eigen::Vector3d::Zero());
        if (d.norm() > 0) axis[j] = d.normalized();
    }
    return axis;
}

/// The pose: per joint a turn D_j about its bind position c_j (relative to its parent) and a length factor
/// f_j = e^ℓ_j of the bone from its parent. The joint's rigid motion is E_j = E_p ∘ T_j ∘ Rot_{c_j}(D_j), T_j
/// the translation by (f_j − 1)(c_j − c_p); its skinning matrix is M_j = E_j ∘ St_j, St_j the stretch of the
/// joint's own vertices along each child bone by that child's factor, about c_j (the model of rescaleBones,
/// core/rig/target_maker.h).
class ArticulatedPose {
public:
    ArticulatedPose(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
              bool lengths)
        : m_sk(sk), m_source(source), m_weights(weights) {
        const int J = sk.jointCount();
        m_turn.assign(J, Eigen::Matrix3d::Identity());
        m_logLen.assign(J, 0.0);
        m_motion.assign(J, Eigen::Matrix4d::Identity());
        m_skin.assign(J, Eigen::Matrix4d::Identity());
        m_bindPos.resize(J);
        m_children.assign(J, {});
        for (int j = 0; j < J; ++j) {
            m_bindPos[j] = sk.joints[j].globalBind.block<3, 1>(0, 3);
            if (sk.joints[j].parent >= 0) m_children[sk.joints[j].parent].push_back(j);
        }
        // A joint is free when geometry moves with it (some weight in its subtree) and it is not a root.
        const std::vector<double> mass = subtreeWeights(sk, weights);
        double size = 0;
        for (int j = 0; j < J; ++j) size = std::max(size, (m_bindPos[j] - m_bindPos[0]).norm());
        m_var.assign(J, -1);
        m_lenVar.assign(J, -1);
        for (int j = 0; j < J; ++j) {
            const int p = sk.joints[j].parent;
            if (p < 0 || mass[j] <= 0) continue;
            m_var[j] = m_freeCount++;
            m_freeJoints.push_back(j);
            if (lengths && (m_bindPos[j] - m_bindPos[p]).norm() > 1e-6 * size) m_lenVar[j] = m_lengthCount++;
        }
        update();
    }

    int freeCount() const { return m_freeCount; }
    int lengthCount() const { return m_lengthCount; }
    const std::vector<int>& freeJoints() const { return m_freeJoints; }
    int varOf(int joint) const { return m_var[joint]; }
    int lengthVarOf(int joint) const { return m_lenVar[joint]; }
    const Matrix4dList& motion() const { return m_motion; }
    const Matrix4dList& skinning() const { return m_skin; }
    void set(const std::vector<Eigen::Matrix3d>& turns, const std::vector<double>& logLengths) {
        m_turn = turns;
        m_logLen = logLengths;
        update();
    }

    /// Posed position (source space) of vertex v and its lever arms: per free ancestor k of its joints
    /// y_k = Σ_{j ∈ sub(k)} w_j (M_j v − c'_k) (the vertex moves by ω × y_k when joint k turns by ω) and per
    /// bone with a length unknown the motion z_k per unit of ℓ_k (posed space).
    Eigen::Vector3d pose(int v, std::vector<std::pair<int, Eigen::Vector3d>>* lever,
                         std::vector<std::pair<int, Eigen::Vector3d>>* lengthLever = nullptr) const {
        const Eigen::Vector3d p0 = m_source.V.row(v).transpose();
        const Eigen::Vector4d h(p0.x(), p0.y(), p0.z(), 1.0);
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        double sum = 0;
        if (lever) lever->clear();
        if (lengthLever) lengthLever->clear();
        const auto accumulate = [](std::vector<std::pair<int, Eigen::Vector3d>>& list, int key, const Eigen::Vector3d& y) {
            auto it = std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == key; });
            if (it == list.end()) list.emplace_back(key, y);
            else it->second += y;
        };
        for (const Influence& inf : m_weights[v]) {
            const int j = inf.joint;
            if (j < 0 || j >= m_sk.jointCount() || inf.weight <= 0) continue;
            const Eigen::Vector3d xj = (m_skin[j] * h).head<3>();
            x += inf.weight * xj;
            sum += inf.weight;
            if (lever)
                for (int k = j; k >= 0; k = m_sk.joints[k].parent)
                    if (m_var[k] >= 0) accumulate(*lever, m_var[k], inf.weight * (xj - posedJoint(k)));
            if (!lengthLever) continue;
            for (int k = j; k >= 0; k = m_sk.joints[k].parent) {
                if (m_lenVar[k] < 0) continue;
                const int p = m_sk.joints[k].parent;
                const Eigen::Vector3d bone = m_bindPos[k] - m_bindPos[p];
                accumulate(*lengthLever, m_lenVar[k], inf.weight * std::exp(m_logLen[k]) * (rotationOfMotion(p) * bone));
            }
            for (int c : m_children[j]) {
                if (m_lenVar[c] < 0) continue;
                const Eigen::Vector3d u = (m_bindPos[c] - m_bindPos[j]).normalized();
                accumulate(*lengthLever, m_lenVar[c],
                           inf.weight * std::exp(m_logLen[c]) * u.dot(p0 - m_bindPos[j]) * (rotationOfMotion(j) * u));
            }
        }
        if (sum <= 0) return p0;
        for (auto* list : {lever, lengthLever})
            if (list)
                for (auto& e : *list) e.second /= sum;
        return x / sum;
    }
    Eigen::Matrix3d blendedRotation(int v) const {
        Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
        for (const Influence& inf : m_weights[v])
            if (inf.joint >= 0 && inf.joint < m_sk.jointCount()) L += inf.weight * m_motion[inf.joint].block<3, 3>(0, 0);
        return L.norm() > 0 ? L : Eigen::Matrix3d::Identity();
    }
    /// Rotation part of the parent's motion (the frame in which a joint's turn is expressed).
    Eigen::Matrix3d parentRotation(int j) const {
        const int p = m_sk.joints[j].parent;
        return p >= 0 ? rotationOfMotion(p) : Eigen::Matrix3d::Identity();
    }

private:
    Eigen::Matrix3d rotationOfMotion(int j) const { return m_motion[j].block<3, 3>(0, 0); }
    Eigen::Vector3d posedJoint(int j) const { return m_motion[j].block<3, 3>(0, 0) * m_bindPos[j] + m_motion[j].block<3, 1>(0, 3); }
    void update() {
        const int J = m_sk.jointCount();
        for (int j = 0; j < J; ++j) {
            const int p = m_sk.joints[j].parent;
            Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
            local.block<3, 3>(0, 0) = m_turn[j];
            local.block<3, 1>(0, 3) = m_bindPos[j] - m_turn[j] * m_bindPos[j];
            if (p >= 0) local.block<3, 1>(0, 3) += (std::exp(m_logLen[j]) - 1.0) * (m_bindPos[j] - m_bindPos[p]);
            m_motion[j] = (p >= 0 ? m_motion[p] : Eigen::Matrix4d::Identity()) * local;
        }
        for (int j = 0; j < J; ++j) {
            Eigen::Matrix4d stretch = Eigen::Matrix4d::Identity();
            for (int c : m_children[j]) {
                if (m_lenVar[c] < 0 || m_logLen[c] == 0.0) continue;
                const Eigen::Vector3d u = (m_bindPos[c] - m_bindPos[j]).normalized();
                Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
                S.block<3, 3>(0, 0) += (std::exp(m_logLen[c]) - 1.0) * u * u.transpose();
                S.block<3, 1>(0, 3) = m_bindPos[j] - S.block<3, 3>(0, 0) * m_bindPos[j];
                stretch = S * stretch;
            }
            m_skin[j] = m_motion[j] * stretch;
        }
    }

    const Skeleton& m_sk;
    const TriMesh& m_source;
    const std::vector<std::vector<Influence>>& m_weights;
    std::vector<Eigen::Matrix3d> m_turn;
    std::vector<double> m_logLen;
    Matrix4dList m_motion, m_skin;
    std::vector<Eigen::Vector3d> m_bindPos;
    std::vector<std::vector<int>> m_children;
    std::vector<int> m_var, m_lenVar, m_freeJoints;
    int m_freeCount = 0, m_lengthCount = 0;
};

}  // namespace rt
