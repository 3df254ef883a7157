#pragma once
#include "core/mesh/character.h"

namespace rt {

/// `mesh` refined without changing its surface: `midpointLevels` 1:4 midpoint subdivisions, then
/// `centroidSplits` 1:3 splits at the triangle centroids. Every new vertex interpolates its parents'
/// positions, normals (renormalised), texture coordinates and skin weights (averaged, merged by joint,
/// sorted by decreasing weight). The original vertices keep their indices (first), so a marker file of the
/// unrefined character still resolves by position. Used for the detailed benchmark and test pairs.
Mesh subdivideMesh(const Mesh& mesh, int midpointLevels, int centroidSplits = 0);

/// subdivideMesh on every mesh of `character` (skeleton, clips and materials unchanged).
Character subdivideCharacter(const Character& character, int midpointLevels, int centroidSplits = 0);

}  // namespace rt
