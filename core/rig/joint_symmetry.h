#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

struct JointSymmetryParams {
    /// Two joints are mirror candidates when one lies within `boneTolerance` × their reference length (the
    /// longest bone at either joint: to its parent or to a child) plus `sizeTolerance` × the skeleton's size
    /// (bounding-box diagonal of the joints) of the other's mirrored position; a joint is on the plane when it
    /// is its own mirror by the same test ...
    double boneTolerance = 0.25;
    double sizeTolerance = 0.02;
    /// ... and, once a plane is found, when it lies within `noiseFactor` × the median error of the matched
    /// joints (the rig's own asymmetry), but at least `minTolerance` × size, plus `minBoneTolerance` × the
    /// reference length (one joint placed a little off keeps its pair): a prop on one hand is not paired with
    /// a different prop on the other.
    double noiseFactor = 3.0;
    double minTolerance = 0.004;
    double minBoneTolerance = 0.05;
    /// A symmetry needs at least this fraction of the joints paired or on the plane (and one pair) ...
    double minMatchedFraction = 0.5;
    /// ... matched with a mean error of at most this × their candidate tolerance (joints paired by chance, as in
    /// a cloud of random points, scatter over the whole tolerance: mean about 0.75; the samples' rigs < 0.01).
    double maxMeanError = 0.35;
    /// ... and of at most this × the joints' typical spacing (median distance to the nearest other joint): in a
    /// dense crowd of joints a mirrored position always lands near some joint (600 random sibling joints: 1.2;
    /// the samples: < 0.02, with every joint moved at random by 0.5 % of the size: up to 0.5).
    double maxSpacingError = 0.6;
    /// With a surface: at least `minSurfaceFraction` of its vertices (up to 2 000, every k-th) must have their
    /// mirrored position within `surfaceTolerance` × its bounding-box diagonal of the surface.
    double surfaceTolerance = 0.01;
    double minSurfaceFraction = 0.8;
};

/// A bilateral (mirror) symmetry of a skeleton: the plane and every joint's mirror joint.
struct JointSymmetry {
    std::vector<int> mirror;                            ///< #joints: mirror joint; itself on the plane or unpaired
    std::vector<char> matched;                          ///< #joints: 1 when paired or on the plane (found only)
    Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit normal of the mirror plane
    Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< on the plane: the mean midpoint of the pairs
    bool found = false;                                 ///< false: no plane; every joint its own mirror
    int pairs = 0;                                      ///< left/right pairs, each counted once
    int onPlane = 0;                                    ///< joints that are their own mirror on the plane
    double meanError = 0.0;                             ///< of the matched joints, × their candidate tolerance
    double surfaceFraction = 0.0;                       ///< with a surface: fraction of vertices mirrored onto it

    /// `x` reflected in the plane.
    Eigen::Vector3d reflect(const Eigen::Vector3d& x) const { return x - 2 * (x - point).dot(normal) * normal; }
    bool isPaired(int joint) const { return mirror[joint] != joint; }
};

/// Pairs left and right joints by the mirror symmetry of the skeleton's bind pose, not by their names.
/// Plane hypotheses come from joints of equal depth and similar bone length (normal along their difference,
/// through their midpoint); for each, the hierarchy is matched from the roots down: the children of a joint
/// on the plane are paired among themselves (or with themselves, on the plane), the children of a pair with
/// the children of its mirror, each child with the one nearest its mirrored position within the tolerance,
/// greedily by matched subtree size then error (so coincident joints, as a horse's shoulders at its neck,
/// pair by what hangs below them). The best planes are refitted to their pairs (normal: mean left − right
/// direction, through the mean midpoint) and matched again with the tightened tolerance until the pairs
/// settle; the one with the most pairs that passes the checks below wins.
/// Joints without a mirror (asymmetric props, a bent or missing limb and all below it) are their own mirror;
/// below a joint off the plane without a mirror (a root beside the character) the children are still matched
/// among themselves. All tolerances are relative (× bone length, × skeleton size, × the rig's own spread):
/// any scale, orientation and position. `surface` (optional, character space): the plane must also mirror it.
JointSymmetry findJointSymmetry(const Skeleton& skeleton, const TriMesh* surface = nullptr,
                                const JointSymmetryParams& params = {});

}  // namespace rt
