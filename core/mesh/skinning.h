#pragma once
#include <vector>

#include "core/mesh/character.h"

namespace rt {

using Matrix4dList = std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>>;

/// Local joint transforms of `clip` at `time` seconds (clamped to the clip); joints without a track,
/// or a track without keys of one kind, keep that part of their bind transform.
Matrix4dList sampleLocalPose(const Skeleton& skeleton, const Animation& clip, double time);
/// Local bind transforms (the rest pose).
Matrix4dList bindLocalPose(const Skeleton& skeleton);
/// Character-space joint transforms from local ones.
Matrix4dList globalPose(const Skeleton& skeleton, const Matrix4dList& local);
/// global × inverseBind per joint: what linear blend skinning applies.
Matrix4dList skinningMatrices(const Skeleton& skeleton, const Matrix4dList& global);
/// Linear blend skinning of one mesh; vertices without weights keep their rest position. #V×3.
Eigen::MatrixX3d skinMesh(const Mesh& mesh, const Matrix4dList& skinning);
/// Every mesh of `character` posed at (`clip`, `time`); clip -1 is the bind pose.
std::vector<Eigen::MatrixX3d> poseCharacter(const Character& character, int clip, double time);
/// The character posed by per-joint motions and skinning matrices (as the pose fit gives them,
/// core/rig/articulated_prefit.h), the posed pose becoming its bind pose: meshes skinned by `skinning` (normals
/// turned), joints' global binds = motion × bind; weights and clips unchanged (clips hold local rotations, so
/// the character moves as before, from another rest pose). \throws InputError if the pose does not match.
Character poseCharacterBind(const Character& character, const Matrix4dList& motion, const Matrix4dList& skinning);
/// Decomposes an affine matrix into translation, rotation, scale (no shear).
void decompose(const Eigen::Matrix4d& m, Eigen::Vector3d& t, Eigen::Quaterniond& r, Eigen::Vector3d& s);
Eigen::Matrix4d compose(const Eigen::Vector3d& t, const Eigen::Quaterniond& r, const Eigen::Vector3d& s);

}  // namespace rt
