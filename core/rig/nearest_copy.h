#pragma once
#include "core/markers/marker_set.h"
#include "core/mesh/character.h"

namespace rt {

/// What the nearest-copy baseline did.
struct NearestCopyResult {
    Character character;  ///< the target with the moved source skeleton, copied weights and the clips
    Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();  ///< the marker similarity (source → target)
    int copiedVertices = 0;  ///< welded target vertices that took a source vertex's weights
};

/// The second baseline of issue 12, "a nearest-vertex copy that keeps the source skeleton": the source
/// skeleton and clips moved only by the marker similarity (markerSimilarity; transformCharacter: frames
/// stay rigid, bone lengths scale), and every welded target vertex copies the weights of the nearest
/// welded source vertex after the same similarity (no fit, no trust test, no inpainting).
/// Markers index the welded surfaces (weldSurface). \throws InputError (source not rigged, target
/// empty, fewer than 3 or degenerate markers, marker index out of range).
NearestCopyResult nearestCopyTransfer(const Character& source, const Character& target, const MarkerSet& markers);

}  // namespace rt
