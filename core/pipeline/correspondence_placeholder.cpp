// TEMPORARY until branch `corr` lands core/correspondence/correspondence.cpp: computeCorrespondence falls
// back to the closest-point correspondence so the pipeline links. Removed on merging `corr`.
#include "core/correspondence/correspondence.h"
#include "core/rig/closest_point.h"

namespace rt {
CorrespondenceResult computeCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                           const CorrespondenceParams&, const Progress&) {
    CorrespondenceResult r = closestPointCorrespondence(source, target, markers);
    r.warnings.push_back("fitted correspondence not available in this build: closest point used");
    return r;
}
}  // namespace rt
