#pragma once
// After the pose fit (prepareSource): a limb that no marker reaches and that the fit left off the target (a
// tail raised 45° against the source's hanging one lies beyond any closest-point pairing) is turned by the
// limb search of marker suggestion (core/markers/limb_search.h), and the pose fit runs again from there.
#include <string>
#include <utility>
#include <vector>

#include "core/markers/limb_search.h"
#include "core/markers/marker_set.h"
#include "core/mesh/character.h"
#include "core/progress.h"
#include "core/rig/articulated_prefit.h"

namespace rt {

class ClosestPointTree;

struct UnmarkedLimbParams {
    bool enabled = true;
    /// The search: every joint whose subtree holds no marker's source vertex (LimbSearchParams' rules).
    LimbSearchParams search;
    /// The fit from the searched pose is kept when it ends at least this fraction nearer the target (mean
    /// surface distance both ways) than the first fit: a body built differently fits some turned limb a
    /// little better by chance (SuggestMarkersParams::searchMargin, the same 10 %).
    double margin = 0.10;
    /// A marker pair the first fit leaves farther off than this (× target diagonal) frees its limb: the chain
    /// from its vertex's dominant joint up to the joint below the first one with two weighted branches (a leg
    /// under a dress, from the foot to the thigh) and everything below, when that carries less than half the
    /// weight. After the limbs no marker reaches, the freed limbs are searched alone (every vertex outside them
    /// pins), and the fit from there is kept only when it also brings those pairs within the pose fit's trust
    /// distance (RMS; under a robe the surface says little, and a thigh turned 25° out where it is 12° fits the
    /// cloth about as well as the right turn). 0: off (as before session 20).
    double farPair = 0.05;
};

/// The source as the pose fit left it: the character posed (its bind pose the fitted pose), its welded
/// surface with the posed positions, and the fit.
struct PosedFit {
    Character character;
    WeldedSurface surface;
    ArticulatedPrefitResult fit;
};

/// `surface` with the positions of `posed` (same welded vertex order; posed from the character it welds).
void takePosedPositions(WeldedSurface& surface, const Character& posed);

/// Searches the limbs no marker reaches on `posed` and fits again from the turned pose; then, alone, the limbs
/// whose pairs the fit left far off (UnmarkedLimbParams::farPair). Each of the two that is kept replaces `posed`
/// and its joints come back with their search turn in degrees (a joint may appear in both, the second turn
/// measured from the first's pose); one not kept (nothing turned, no nearer, the far pairs not brought near, or
/// the fit refused) leaves `posed` as it was. The kept fit reads as one fit from the unposed source: motions
/// composed (exact), turns and lengths from them, skinning matrices composed (exact for a vertex of one
/// influence; at blends the character and surface, skinned three times in a row, are the authoritative pose),
/// and the second fit's trust per joint: a turn the search made is judged from the turned pose (it was kept
/// because the whole source then lies nearer the target) and is not sent back to the bind rotation. `weights`
/// index the welded surface; `targetTree` is built over `target`. \throws Cancelled.
std::vector<std::pair<std::string, double>> searchUnmarkedLimbs(PosedFit& posed, const Skeleton& unposedSkeleton,
                                                                const std::vector<std::vector<Influence>>& weights,
                                                                const TriMesh& target, const ClosestPointTree& targetTree,
                                                                const MarkerSet& markers, const ArticulatedPrefitParams& prefit,
                                                                const UnmarkedLimbParams& params, const Progress& progress = {});

}  // namespace rt
