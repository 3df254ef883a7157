#pragma once
// Within the suggestion's pose fit (suggestion_pose.h), after its first stage: each limb that lies off the
// target turned, by a discrete search, to where it lies on it. The local fit (Levenberg–Marquardt on closest
// points) stays in the basin of the bind pose: a T-posed target's arms lie 50–70° above an A-posed source's,
// beyond what any closest-point pairing reaches.
#include <Eigen/Core>
#include <vector>

#include "core/mesh/character.h"
#include "core/mesh/skinning.h"

namespace rt {

class ClosestPointTree;
struct JointSymmetry;

struct LimbSearchParams {
    bool enabled = true;
    /// Which joints: those that carry at least `minMass` of the skin weight themselves, parents first, each
    /// scored on its own segment (the vertices it dominates: a clavicle must not lift the whole arm because
    /// the arm lies higher; the upper arm then turns by itself), and only while that segment lies off the
    /// target, its mean cost at least `minCost` (one that mostly fits is left to the local fit: a clavicle
    /// turned a little for the blend at a raised arm's shoulder carries the arm with it).
    double minMass = 0.02;
    /// A subtree of joints each lighter than that (a tail, a ponytail; branched too, as a jaw with its lip),
    /// together at least `minMass`, whose parent's subtree holds a heavier joint: searched as one segment,
    /// turned rigidly at its top (a horse's tail: eight joints of 0-0.8 % each, 4 % together).
    bool lightChains = true;
    double minCost = 0.05;
    int passes = 1;              ///< passes over the joints (2: a parent searched again after its children; no better)
    int samples = 200;           ///< per joint, its own segment's vertices evenly strided
    /// The score of a turn: per segment sample min(1, (r/σ)²), r its residual (× target diagonal, σ =
    /// `robustScale`), 1 where the normals differ by more than `maxNormalAngle` degrees (an arm pressed into
    /// the torso lies near its surface but faces the wrong way on one side); plus what the turn leaves
    /// unexplained of `coverSamples` target samples, each by its nearest of twice as many posed source
    /// samples (what it newly explains is not counted: that may be its children's to reach); plus
    /// `anglePenalty` per radian (of turns that cost about the same the smaller wins: a twist about the
    /// bone hardly changes the cost).
    double robustScale = 0.03;
    double maxNormalAngle = 60.0;
    int coverSamples = 300;
    double anglePenalty = 0.02;
    /// Kept: the best turn when it lowers the score by at least `minGain` and the segment then lies on the
    /// target, its own mean cost at most `maxCost` (a robe far from the body fits no turn well, and some
    /// large turn always fits a few of its samples by chance).
    double minGain = 0.25;
    double maxCost = 0.5;
    /// The turns tried: 13 axes (a cube's faces, edges and corners) by ± each of `angles`, then the same
    /// axes by ± `refineAngle` from the best (degrees).
    std::vector<double> angles = {30.0, 60.0, 90.0, 120.0};
    double refineAngle = 15.0;
    int refineLevels = 1;  ///< refinements, each at half the angle of the one before (15, 7.5, 3.75 ...)
    /// A turn that pays (minGain) but leaves its segment just off the target (above maxCost) is refined this
    /// many more times, each at half the angle, before it is refused: the grid's coarseness leaves the end
    /// of a long segment (a tail raised 45°, found at 49.5°) beyond the robust scale. Only turns that would
    /// be refused change.
    int polishLevels = 2;
    /// With a mirror symmetry of the skeleton: after the pass, each joint whose mirror joint kept a turn
    /// tries that turn mirrored (then ± `refineAngle` about it), kept by the same rules. The greedy pass can
    /// settle one side in a poorer turn than the other (a T-posed target: one upper arm 30°, its elbow bent
    /// to make up, the other arm 105°).
    bool mirrorProposals = true;
    /// After the pass and the mirrored proposals, a joint with off-lying segments below it (its riders, the
    /// joints below it too light to be searched, and its searched children, each with a mean cost of at least
    /// `minCost`) is searched again, scored on its own segment and those together, unless its own segment lies
    /// off too and the pass turned it. The turn is kept when its own segment does not lie farther off than
    /// before (or stays below minCost); each of its searched children is then searched again. A head turned 40°
    /// about its neck lies nearly on itself: the grid's 30° and 60° fit its round segment worse than no turn,
    /// and only the ponytail, the eyes and the jaw show the turn clearly.
    bool parentCarries = true;
};

struct LimbSearchResult {
    /// Per joint: its turn relative to its parent, about its bind position, in bind space (ArticulatedPose's
    /// turns); identity where none was kept.
    std::vector<Eigen::Matrix3d> turns;
    std::vector<int> turned;  ///< the joints that kept a turn, in joint order
    Matrix4dList motion, skinning;  ///< per joint, of the turns (ArticulatedPose's)
};

/// Turns the joints of `sk` (the skinned `source` with `weights`) one at a time, parents first, to the turn
/// of a fixed set that lies the joint's own segment best on `target` (under `alignment`, source → target
/// space; `targetN` the target's vertex normals, `targetTree` built over it), counting also the target it
/// then leaves unexplained. `symmetry` (optional, of `sk`'s joints; its plane in `sk`'s space): the mirror
/// joints' turns are also tried mirrored (LimbSearchParams::mirrorProposals). `pinned` (optional, source
/// vertices: the markers'): a joint is not searched when a pinned vertex is dominated by it or by a joint
/// below it (the markers place that chain). `symmetricTarget` (with `symmetry` and `mirrorProposals`): the
/// source and the target are both symmetric, so each limb's mirror joints also try either side's turns
/// mirrored, kept where that lies both sides' segments nearer the target (SuggestMarkersParams::symmetricSearch).
LimbSearchResult searchLimbTurns(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                                 const Eigen::Matrix4d& alignment, const TriMesh& target, const ClosestPointTree& targetTree,
                                 const Eigen::MatrixX3d& targetN, const LimbSearchParams& params = {},
                                 const JointSymmetry* symmetry = nullptr, const std::vector<int>* pinned = nullptr,
                                 bool symmetricTarget = false);

/// `source` posed by per-joint skinning matrices (linear blend skinning).
TriMesh poseBySkinning(const TriMesh& source, const std::vector<std::vector<Influence>>& weights, const Matrix4dList& skinning);

/// `sk` with its joints moved by their `motion` (the posed pose becoming the bind pose).
Skeleton poseSkeleton(const Skeleton& sk, const Matrix4dList& motion);

}  // namespace rt
