#pragma once
#include <string>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

struct ResultCheckParams {
    double bindTolerance = 1e-4;       ///< bind pose vs target vertex, × the target's diagonal
    double weightSumTolerance = 1e-3;  ///< |Σ weights − 1| per vertex
    /// A joint may lie this far (× the target's diagonal) outside the bounding box of the vertices it
    /// drives (weight >= `drivenWeight`). Margin: result_check.cpp.
    double jointOutside = 0.15;
    double drivenWeight = 0.5;
};

/// What checkResult found; each failure is a sentence naming the mesh, vertex or joint.
struct ResultCheck {
    std::vector<std::string> failures;
    bool ok() const { return failures.empty(); }
};

/// The last look at a transfer result before it is written: (1) its bind pose (poseCharacter, clip -1)
/// reproduces `target`'s vertices (same meshes, same counts); (2) every vertex has weights on existing
/// joints, finite, non-negative and summing to 1; (3) every joint that drives vertices lies inside or near
/// them. Each kind of failure is reported once, with its worst case and how many are affected.
ResultCheck checkResult(const Character& result, const Character& target, const ResultCheckParams& params = {});

}  // namespace rt
