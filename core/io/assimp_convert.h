#pragma once
// Internal to core/io: conversions between Assimp and Eigen types. Include only from .cpp files.
#include <assimp/matrix4x4.h>
#include <assimp/quaternion.h>
#include <assimp/vector3.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rt::detail {

inline Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
    Eigen::Matrix4d r;
    for (unsigned i = 0; i < 4; ++i)
        for (unsigned j = 0; j < 4; ++j) r(i, j) = m[i][j];
    return r;
}

inline aiMatrix4x4 toAssimp(const Eigen::Matrix4d& m) {
    aiMatrix4x4 r;
    for (unsigned i = 0; i < 4; ++i)
        for (unsigned j = 0; j < 4; ++j) r[i][j] = static_cast<ai_real>(m(i, j));
    return r;
}

inline Eigen::Vector3d toEigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }
inline aiVector3D toAssimp(const Eigen::Vector3d& v) {
    return aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()), static_cast<ai_real>(v.z()));
}
inline Eigen::Quaterniond toEigen(const aiQuaternion& q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }
inline aiQuaternion toAssimp(const Eigen::Quaterniond& q) {
    return aiQuaternion(static_cast<ai_real>(q.w()), static_cast<ai_real>(q.x()), static_cast<ai_real>(q.y()),
                        static_cast<ai_real>(q.z()));
}

}  // namespace rt::detail
