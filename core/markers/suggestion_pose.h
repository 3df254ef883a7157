#pragma once
// The pose fit of suggestMarkers (suggest_markers.h), internal to core/markers: the source's proxy posed onto
// the target's in stages from each close alignment flip, through the limb search (limb_search.h) where a
// limb lies beyond the fit's reach, and the source posed as the fit found it.
#include <string>
#include <vector>

#include "core/correspondence/closest_point.h"
#include "core/markers/flip_alignment.h"
#include "core/markers/suggest_markers.h"
#include "core/rig/joint_symmetry.h"

namespace rt::suggestion {

/// Mirror images are sought within this × the diagonal of each side's reflection (the skin's mirror
/// tolerance, findWeightSymmetry): the pairs' mirror images (step 6) and the mirror poses of the limb
/// search (SuggestMarkersParams::symmetricSearch).
constexpr double kMirrorTolerance = 0.005;

/// A runner-up within this factor of the winner's distance makes the alignment ambiguous (a warning); the
/// placements (suggest_markers.cpp, addAsPlaced) take their turns from the flips within it of the best.
constexpr double kAmbiguousReach = 1.2;

/// The mesh vertex of `p`'s face nearest `p` (its largest barycentric).
inline int nearestCorner(const TriMesh& m, const SurfacePoint& p) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
        if (p.bary[i] > p.bary[k]) k = i;
    return m.F(p.face, k);
}

/// The source posed by the fit, in target space: positions, normals, each vertex's dominant joint, a tree.
struct PosedSource {
    TriMesh mesh;
    Eigen::MatrixX3d N;
    std::vector<int> joint;
    ClosestPointTree tree;
};

/// `source` posed by `fit` (its skinning, then its similarity).
PosedSource posedSource(const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                        const ArticulatedPrefitResult& fit, int J);

/// The source posed as the suggestion found it: by its start poses, then by its fit.
PosedSource posedBySuggestion(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                              const MarkerSuggestion& s);

// The pose fit's inputs: the proxies of both sides (fs with its weights fw, ft), their trees, the samples of
// the surface distance and the target diagonal.
struct FitInputs {
    const Skeleton& skeleton;
    const TriMesh& fs;
    const std::vector<std::vector<Influence>>& fw;
    const TriMesh& ft;
    const SuggestMarkersParams& params;
    double diag;
    int J;
    ClosestPointTree fsTree, ftTree;
    std::vector<int> srcFine, dstFine;  // samples of the fine surface distance
    Eigen::MatrixX3d ftN;               // ft's vertex normals (the limb search's)
    JointSymmetry symmetry;             // the rig's mirror pairs and plane (findJointSymmetry)
    bool sourceMirrored = false;        // fs is symmetric about that plane (SuggestMarkersParams::symmetricSearch)
};

/// Step 2 of suggestMarkers, the pose: the articulated pre-fit in stages, started from the alignment flips
/// (`refined` of them refined; the close ones tried). Sets out.fit, out.startPoses, out.alignment,
/// out.alignmentDistance, out.secondDistance and the fit's warnings.
void fitPose(const FitInputs& in, const std::vector<int>& heads, const std::vector<AlignmentFlip>& flips, int refined,
             int threads, MarkerSuggestion& out, const Progress& progress);

}  // namespace rt::suggestion
