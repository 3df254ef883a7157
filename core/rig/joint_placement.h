#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

/// A joint the user placed by hand: its name and its bind position (character space).
struct JointPlacement {
    std::string joint;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// Moves the named joints of a transferred rig to the given bind positions, each alone: the mesh, every other
/// joint and every bone frame stay where they are, so the bind pose still reproduces the rest shape. The clips
/// are transferred again from `source` (transferAnimations) for the new bone lengths and leg length.
/// \throws InputError for a name the rig does not have, a non-finite position, or a rig whose skeleton does not
/// match the source's (joint count).
Character placeJoints(const Character& rig, const Character& source, const std::vector<JointPlacement>& placements);

/// Target / source length of the chain from the root to the lowest source joint that dominates a source
/// vertex (weight > 0.5): the root translation scale of transferAnimations.
double legLengthRatio(const Skeleton& source, const Skeleton& target, const Character& sourceCharacter);

}  // namespace rt
