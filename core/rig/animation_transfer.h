#pragma once
#include <vector>

#include "core/mesh/character.h"

namespace rt {

/// The source's clips for the transferred skeleton (same joint order as the source): local rotations and
/// scales carried over unchanged; translations adapted to the target's bone lengths: a root joint moves by
/// `legLengthRatio` × the source's offset from its bind translation, any other joint by the ratio of its
/// target to source bone length. \pre target.jointCount() == source.jointCount().
std::vector<Animation> transferAnimations(const Skeleton& source, const Skeleton& target,
                                          const std::vector<Animation>& clips, double legLengthRatio);

}  // namespace rt
