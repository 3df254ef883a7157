#pragma once
#include <vector>

#include "core/mesh/tri_mesh.h"

namespace rt {

/// A welded surface joined again across its contacts: coincident vertices of touching parts (kept apart by
/// weldSurface so each keeps its own weights) become one vertex. The correspondence fits on this surface
/// (a flap lying on a tunic is fitted and faired as attached, as the shapes are), the weights are read per
/// part afterwards.
struct ContactWeld {
    TriMesh mesh;             ///< joined vertices in order of their first copy, at its position; faces that
                              ///< became degenerate are dropped
    std::vector<int> joined;  ///< #input V: vertex of `mesh`
    bool changed = false;     ///< some vertices were joined (else `mesh` is the input)
};

/// Joins vertices closer than `relTolerance` × bounding-box diagonal (weldSurface's tolerance).
ContactWeld weldContacts(const TriMesh& mesh, double relTolerance = 1e-7);

}  // namespace rt
