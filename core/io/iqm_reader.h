#pragma once
// Internal to core/io: RigTransfer's own reader for Inter-Quake Model files (.iqm, version 2). Assimp 5.2
// reads IQM's meshes but drops its joints, weights and clips.
#include <string>

#include "core/mesh/character.h"

namespace rt::detail {

/// Meshes (one per IQM mesh, named by its material, vertex order kept), the joint hierarchy at the base
/// pose, skin weights (up to 4 per vertex) and one clip per animation (a key per frame for every joint).
/// IQM is Z up: the result is turned Y up (x, y, z) → (x, z, -y), as Assimp does, and `upAxis` is 'Z'.
/// Every offset and count is checked against the file's size before it is read.
/// \throws InputError naming the file and the problem.
Character readIqm(const std::string& path);

}  // namespace rt::detail
