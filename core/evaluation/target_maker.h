#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/markers/marker_set.h"
#include "core/mesh/character.h"
#include "core/mesh/character_transform.h"

namespace rt {

/// The joint called `name` in `skeleton`, in any naming style (core/rig/joint_renaming.h): the joint of
/// that exact name, else the one joint whose name reads the same side and words (`arm_L` finds `arm.L.01`,
/// `mixamorig:LeftArm`, `Bip01 L Arm`; `sheath_01_R` finds `mixamorig:RightSheath01`). So the makers'
/// tables, written in one style, apply to a renamed character. -1 when none.
/// \throws InputError (naming `path`) when several joints read alike.
int findJointInAnyStyle(const Skeleton& skeleton, const std::string& name, const std::string& path = "<skeleton>");

/// A world-space rotation of one joint (and everything below it) about the joint's own position.
struct JointTurn {
    std::string joint;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    double degrees = 0;
};

/// The character re-posed by its own rig: the turns are applied in order, the mesh follows by linear
/// blend skinning and the posed skeleton becomes the new bind pose (weights and clips unchanged).
/// This is a target with a known answer: the result is the reference rig, staticCopy of it the target.
/// Joints are found by findJointInAnyStyle, so the turns may name them in another style.
/// \throws InputError if the character is not rigged or a joint name is unknown.
Character reposeCharacter(const Character& character, const std::vector<JointTurn>& turns);

/// The character with bone lengths changed: for every (joint, factor) the joint's offset from its parent
/// is scaled by `factor` (so the bone *ending* at `joint` changes length). The mesh follows by linear
/// blend skinning, with the parent joint's own vertices stretched by `factor` along the bone (scaled about
/// the parent joint), so the limb's geometry changes length with its bone; the new skeleton (rigid, no
/// scale) becomes the bind pose. Meant for limb bones, whose parent has that one child. Joints are found
/// by findJointInAnyStyle. \throws InputError if the character is not rigged or a joint name is unknown.
Character rescaleBones(const Character& character, const std::vector<std::pair<std::string, double>>& factors);

/// The standard known-answer targets of the quality table (Biped names, any style: findJointInAnyStyle).
std::vector<JointTurn> standardReposeTurns();                            ///< arms lowered 15°, legs apart 12°
std::vector<std::pair<std::string, double>> standardBoneFactors();        ///< limbs 0.8-1.3

/// Every mesh split in two along a seam: a face goes to the second part when most of its corners have
/// their dominant joint (largest weight) in the subtree of one of `partRoots`; each part is its own mesh
/// ("NAME.1", "NAME.2") with its own copy of the vertices it uses, so the seam's vertices are in both
/// (same position, normal, UV and weights). Meshes with one part left stay whole. With `ownSideWeights`,
/// every vertex of a part keeps only the weights of the joints on its own side (renormalised; one with no
/// weight on its side keeps all), so the seam's two copies differ in weight: touching parts whose
/// coincident vertices have different weights, as in layered or box characters.
/// Joints are found by findJointInAnyStyle.
/// \throws InputError if the character is not rigged or a joint name is unknown.
Character splitCharacter(const Character& character, const std::vector<std::string>& partRoots,
                         bool ownSideWeights = false);

/// The nearest mirror-symmetric rig to `character`'s: every vertex's weights averaged with its mirror vertex's,
/// each joint swapped for its mirror joint (findWeightSymmetry on the welded surface: the skeleton's mirror
/// plane refined on the surface, joints paired by geometry). Scored against `character` by evaluateRig, it says
/// how far any transfer that gives mirror vertices mirror weights must stay from the artist's rig (the artist's
/// own asymmetry). Vertices with no mirror keep their weights; `mirrored` (if given) counts those that have one.
/// \throws InputError if the character is not rigged or has no mirror symmetry.
Character symmetrisedRig(const Character& character, int* mirrored = nullptr);

/// `base` with the meshes of `layer` added over it (clothes over a body, armour over clothes): the layer's
/// weights go to `base`'s joints of the same names; its clips and skeleton are not kept. Both must be rigged
/// and every joint the layer's weights use must be in `base` by name.
/// \throws InputError otherwise, naming the layer's file.
Character layerCharacters(const Character& base, const Character& layer);

/// The turns that bring a Biped's upper arms and forearms level (T-pose), measured on `biped`'s own rest
/// pose (arm_L → forearm_L → hand_L and the right side, in any naming style) in the frontal plane; the
/// turns name `biped`'s own joints.
std::vector<JointTurn> tPoseTurns(const Character& biped);

/// Moves the target side of `markers` with a deformation of the target: each target index keeps its
/// index, its position becomes `movedTarget`'s vertex (same welded vertex set, moved).
MarkerSet moveMarkerTargets(const MarkerSet& markers, const TriMesh& movedTarget);

/// The target side of `markers` re-resolved on `target` by position: each pair takes the vertex nearest its
/// stored target position (a written and re-read file may order its vertices differently).
MarkerSet snapMarkerTargets(const MarkerSet& markers, const TriMesh& target);

/// The same for the source side: each pair takes the vertex of `source` nearest its stored source position.
MarkerSet snapMarkerSources(const MarkerSet& markers, const TriMesh& source);

}  // namespace rt
