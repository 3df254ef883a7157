#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/mesh/tri_mesh.h"
#include "core/progress.h"

namespace rt {

class ClosestPointTree;

/// The affine map `A` (4×4, last row 0 0 0 1) applied to the point `p`.
inline Eigen::Vector3d applyTransform(const Eigen::Matrix4d& A, const Eigen::Vector3d& p) {
    return A.block<3, 3>(0, 0) * p + A.block<3, 1>(0, 3);
}

/// Every k-th of the indices 0..n-1, k = max(1, n / maxCount): about `maxCount` of them, in order.
std::vector<int> stridedIndices(int n, int maxCount);

/// Mean surface distance both ways under `A` (source → target), each sample's distance capped at `cap`
/// (× target diagonal `diag`; a part that one side lacks counts once, not without bound). The trees are
/// built over their meshes; the samples index their vertices.
double twoWayDistance(const TriMesh& source, const ClosestPointTree& sourceTree, const std::vector<int>& sourceSamples,
                      const TriMesh& target, const ClosestPointTree& targetTree, const std::vector<int>& targetSamples,
                      const Eigen::Matrix4d& A, double diag, double cap);

/// One turn of the global alignment (a similarity, source → target) and its surface distance.
struct AlignmentFlip {
    Eigen::Matrix4d A;
    double distance;
    bool placed = false;  ///< a placement (the identity, or it turned about the vertical; suggest_markers.cpp, addAsPlaced), not a flip
};

/// The angle (radians, 0 to π) of the turn in the similarity `A` (its 3×3 block divided by its scale).
double turnAngle(const Eigen::Matrix4d& A);

/// Flips whose surface distances (× target diagonal) differ by at most this are a tie: a surface symmetric
/// under the turn between them (a strip, a box, a bar) fits both alike, and only the rig tells them apart.
/// The smaller turn wins, so a target that stands as the source keeps the source's orientation.
constexpr double kFlipTie = 1e-4;

/// The index (below `count`) of the entry that wins among ties: `distance` sorted ascending; of the entries
/// within kFlipTie of the first, the one whose `turn` is smallest (the first of equal turns).
template <class Distance, class Turn>
int tieWinner(int count, Distance distance, Turn turn) {
    int best = 0;
    for (int i = 1; i < count && distance(i) <= distance(0) + kFlipTie; ++i)
        if (turn(i) < turn(best) - 1e-9) best = i;
    return best;
}

/// What the flip search needs: both surfaces, their trees, the fine distance samples, the target diagonal.
struct FlipSearch {
    const TriMesh& source;
    const ClosestPointTree& sourceTree;
    const TriMesh& target;
    const ClosestPointTree& targetTree;
    const std::vector<int>& sourceFine;  ///< samples of the refined flips' distance (stridedIndices)
    const std::vector<int>& targetFine;
    double diag;
    int samples = 1500;   ///< samples per side of the fine distance; a third of them score the 24 flips
    int refine = 4;       ///< the best flips refined by ICP (at least 1)
    /// The scale: the smaller of the spreads' ratio and the square root of the areas' ratio. Re-posing keeps a
    /// skinned surface's area (m_naked's re-poses of the test set: square root of the areas' ratio 0.998-1.023)
    /// but not its spread (arms level 1.150, T-pose with legs apart and spine bent 1.175); clothes add to both
    /// (m_robe: spreads 1.147, square root of the areas 1.349), so the smaller is the nearer. false: the
    /// spreads' ratio alone.
    bool scaleFromArea = true;
};

/// The global alignment of marker suggestion: principal axes (area-weighted), scale from the spreads and the
/// areas (FlipSearch::scaleFromArea), the 24 turns that map the source's axes onto the target's (any order and
/// sign, det +1), scored by twoWayDistance (cap 0.1); the best `search.refine` refined by ICP (refineAlignment,
/// side by side on `threads`) and scored on the fine samples. Returns the 24 flips, the `refined` first (sorted
/// by distance, except that a tie's winner, tieWinner, comes first), then the others (sorted by their coarse
/// distance). \throws InputError for a surface without area, Cancelled.
std::vector<AlignmentFlip> alignmentFlips(const FlipSearch& search, int threads, int& refined, const Progress& progress);

}  // namespace rt
