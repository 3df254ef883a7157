#pragma once
// Rigid fits between two surfaces: the closest-point baseline correspondence, the ICP refinement of an
// alignment, and the overlap of two aligned surfaces.

#include "core/correspondence/closest_point.h"
#include "core/correspondence/correspondence.h"
#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt {

/// The closest-point baseline correspondence: the source is aligned to the target by markerSimilarity,
/// then every target vertex takes the closest point of the aligned source and every source vertex the
/// closest point of the target. targetResidual is the closest-point distance / target bbox diagonal.
CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers);

/// Same with an explicit source→target similarity `alignment`.
/// (`targetTree`: a tree already built over `target`, reused.)
CorrespondenceResult closestPointCorrespondence(const TriMesh& source, const TriMesh& target,
                                                const Eigen::Matrix4d& alignment, const ClosestPointTree* targetTree = nullptr);

/// How refineAlignment pairs and fits.
struct AlignmentRefinement {
    int rounds = 5;
    double keepDistance = 0.02;    ///< pairs closer than this (× target diagonal) are kept in the first round
    double minKeepDistance = 0;    ///< > 0: trimmed ICP, the kept distance shrinks by `shrink` per round down to this
    double shrink = 0.5;
    double maxNormalAngle = 45.0;  ///< degrees; pairs whose normals disagree more are dropped
    bool bothDirections = false;   ///< also pair every source vertex with its closest point on the target
    bool pointToPlane = false;     ///< point-to-plane steps (plus `pointWeight` × point-to-point), else Umeyama
    double pointWeight = 0.1;
    int maxTargetSamples = 4000;   ///< larger targets pair every k-th vertex only (0 = all)
};

/// Iterative closest point refinement of a source→target similarity: each round pairs every target vertex
/// with its closest point on the moved source (and, optionally, every source vertex with the target), keeps
/// pairs closer than the kept distance with agreeing normals, and refits the similarity. Returns the refined
/// alignment.
Eigen::Matrix4d refineAlignment(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment,
                                const AlignmentRefinement& params = {}, const ClosestPointTree* targetTree = nullptr);

/// Fraction of both surfaces (mean of: target vertices near the moved source, moved source vertices near the
/// target) within `tolerance` × target diagonal of the other under `alignment`.
/// Large surfaces are sampled (every k-th vertex, at most `maxSamples` each; 0 = all).
double surfaceOverlap(const TriMesh& source, const TriMesh& target, const Eigen::Matrix4d& alignment, double tolerance,
                      int maxSamples = 4000, const ClosestPointTree* targetTree = nullptr);

}  // namespace rt
