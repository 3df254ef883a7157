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

struct LimbSearchParams {
    bool enabled = true;
    /// Joints that carry at least this fraction of the skin weight themselves are searched (parents first),
    /// each on its own segment (the vertices it dominates): a clavicle must not lift the whole arm because
    /// the arm lies higher, the upper arm then turns by itself.
    double minMass = 0.02;
    /// A sample's residual r (× target diagonal) costs min(1, (r/σ)²) ...
    double robustScale = 0.03;
    /// ... and 1 when the normals at it differ by more than this (degrees): an arm pressed into the torso lies
    /// near the torso's surface but faces the wrong way on one side.
    double maxNormalAngle = 60.0;
    /// A joint is searched only when its segment's mean cost is at least this (it lies off the target): one
    /// that mostly fits is left to the local fit (a clavicle turned a little to fit the blend at the shoulder
    /// of a raised arm carries the arm with it).
    double minCost = 0.05;
    /// A joint keeps the best turn when it lowers its segment's score by at least this fraction ...
    double minGain = 0.25;
    /// ... and only when the segment then lies on the target: its mean cost at most this (a robe far from
    /// the body fits no turn well, and some large turn always fits a few of its samples by chance).
    double maxCost = 0.5;
    /// Of turns that cost about the same, the smaller wins: this much cost per radian of turn is added (a
    /// segment's twist about its bone hardly changes its cost).
    double anglePenalty = 0.02;
    /// The turns tried: about 13 axes (the cube's faces, edges and corners) by ± each angle, then about the
    /// same axes by ± `refineAngle` from the best (degrees).
    std::vector<double> angles = {30.0, 60.0, 90.0, 120.0};
    double refineAngle = 15.0;
    int passes = 1;     ///< passes over the joints (2: a parent searched again once its children turned; no better, docs/quality.md)
    int samples = 200;  ///< per joint, its own segment's vertices evenly strided
    /// The target samples (and twice as many posed source samples) of the score's other side: a turn also
    /// pays for the target it leaves unexplained by the posed source (what it newly explains is not counted:
    /// that may be its children's to reach).
    int coverSamples = 300;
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
/// then leaves unexplained.
LimbSearchResult searchLimbTurns(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                                 const Eigen::Matrix4d& alignment, const TriMesh& target, const ClosestPointTree& targetTree,
                                 const Eigen::MatrixX3d& targetN, const LimbSearchParams& params = {});

/// `source` posed by per-joint skinning matrices (linear blend skinning).
TriMesh poseBySkinning(const TriMesh& source, const std::vector<std::vector<Influence>>& weights, const Matrix4dList& skinning);

/// `sk` with its joints moved by their `motion` (the posed pose becoming the bind pose).
Skeleton poseSkeleton(const Skeleton& sk, const Matrix4dList& motion);

}  // namespace rt
