#pragma once
// Internal to core/io: RigTransfer's own Wavefront OBJ reader. Assimp expands OBJ faces to one vertex
// per corner, so counts and vertex order of the file are lost; a static target's vertex order matters
// (it is the order of the artist's file, shared with the rigged version of the same character).
#include <string>

#include "core/mesh/character.h"

namespace rt::detail {

/// Reads `path` as OBJ: one mesh per (object, material) run, polygons fan-triangulated. When every
/// face corner uses one index for position, UV and normal (as exporters that write per-vertex data
/// do), the vertices are exactly the file's `v` lines in order; otherwise one vertex per distinct
/// (v, vt, vn) triple in order of first use. Materials come from the `mtllib` file (Kd, map_Kd).
/// \throws InputError naming the file and the line.
Character readObj(const std::string& path);

}  // namespace rt::detail
