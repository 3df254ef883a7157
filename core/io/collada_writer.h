#pragma once
// Internal to core/io: RigTransfer's own Collada 1.4.1 writer (Assimp 5.2's exporter gives every
// clip's sources the same ids and ignores the tick rate, so clips do not survive a round trip).
#include <string>

#include "core/io/character_io.h"

namespace rt::detail {

/// Writes meshes, materials, a skin controller per skinned mesh, the joint hierarchy and one
/// <animation> + <animation_clip> per clip (local joint matrices at the union of key times).
void writeCollada(const Character& character, const std::string& path, const std::string& outputDir,
                  const ExportOptions& options);

/// The name of mesh `mesh`'s node: its name ("mesh<i>" when empty), with "_mesh" added while a joint has it
/// (readers find bones by node name: a mesh node called like a joint took the joint's place). Shared by the
/// writers.
std::string meshNodeName(const Character& character, size_t mesh);

/// Texture path as seen from `outputDir` (absolute source-relative paths resolved); shared by the writers.
std::string textureUriFor(const Character& character, const std::string& texture, const std::string& outputDir);

}  // namespace rt::detail
