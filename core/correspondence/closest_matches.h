#pragma once
#include <vector>

#include "core/correspondence/closest_point.h"

namespace rt {

/// Closest point on `surface` (the mesh `tree` was built over) of every vertex of `query`, with near-ties
/// between the surface's parts broken. A part is a connected component of the welded surface: parts that
/// touch (a flap lying on a tunic, the boxes of a box character) keep their coincident vertices apart, so at
/// a contact two parts are equally close and the plain closest point picks either, with the other part's
/// normal (the trust test then fails) or weights. Where parts lie within `tieDistance` × the surface's
/// bounding-box diagonal of the closest distance, the vertex takes the part whose interpolated vertex normal
/// agrees best with its own; among parts that agree equally (coincident sides of a cylinder), the one its
/// own part's unambiguous vertices land on most. Then a query part whose unambiguous vertices land mostly
/// (more than half) on one surface part, its partner, stays on it where the partner is nearly as close
/// (within the 90th percentile of the part's match distances) with a normal agreeing at least as well: where
/// the surfaces do not coincide (another tessellation) a vertex at the contact is otherwise closer to the
/// other part by the fit's error there. Within a part the plain closest point stays: on a surface of one
/// part this is exactly ClosestPointTree::closest for every vertex.
/// Units: `Hit::squaredDistance` in the surface's units. \pre tree built over `surface`.
std::vector<ClosestPointTree::Hit> closestMatches(const ClosestPointTree& tree, const TriMesh& surface,
                                                  const TriMesh& query, double tieDistance = 1e-4);

}  // namespace rt
