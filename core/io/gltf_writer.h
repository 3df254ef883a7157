#pragma once
// Internal to core/io: RigTransfer's own glTF 2.0 writer (Assimp's exporter re-welds vertices and
// drops unweighted joints from the skin, which breaks round trips and export-side vertex maps).
#include <string>

#include "core/io/character_io.h"

namespace rt::detail {

/// Writes `.glb` (binary) when `binary`, else `.gltf` with an embedded base64 buffer.
/// Texture URIs are rewritten relative to `outputDir`.
void writeGltf(const Character& character, const std::string& path, const std::string& outputDir, bool binary,
               const ExportOptions& options);

}  // namespace rt::detail
