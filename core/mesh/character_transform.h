#pragma once
// A character moved as a whole by a similarity (turned, moved, rescaled), with its skeleton and clips.
#include "core/mesh/character.h"

namespace rt {

/// A similarity x → s·R·x + t as a 4×4 matrix ([s·R t; 0 1]); `axis` need not be unit length.
Eigen::Matrix4d similarityTransform(double scale, const Eigen::Vector3d& axis, double degrees,
                                    const Eigen::Vector3d& translation);

/// The whole character moved by `similarity` ([s·R t; 0 1], s > 0): mesh positions and normals, the
/// skeleton (joint frames stay rigid: positions move by the similarity, orientations turn by R; every
/// bone length scales by s; the turn and the move go into Skeleton::rootParent, so every local joint
/// transform keeps its rotation) and the clips (translation keys scaled by s). Skin weights are unchanged.
/// A turned, moved or rescaled copy with a known answer.
/// \throws InputError if the matrix is not a similarity with positive scale.
Character transformCharacter(const Character& character, const Eigen::Matrix4d& similarity);

}  // namespace rt
