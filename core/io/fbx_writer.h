#pragma once
// Internal to core/io: RigTransfer's own binary FBX 7.4 writer. Assimp 5.2's FBX exporter writes clip
// durations in the wrong time unit and a binary file its own reader refuses ("block offset is out of range").
#include <string>

#include "core/io/character_io.h"

namespace rt::detail {

/// Writes a binary FBX 7.4 file: one Model + Geometry + Material per mesh (vertex order kept as control
/// points), a LimbNode per joint under a Null "Armature", a Skin with one Cluster per weighted joint per mesh,
/// a BindPose, and an AnimationStack per clip (translation, Euler XYZ rotation and scale curves per track, the
/// file's keys). Units: metres (UnitScaleFactor 100), Y up.
void writeFbx(const Character& character, const std::string& path, const std::string& outputDir,
              const ExportOptions& options);

}  // namespace rt::detail
