#pragma once
// A symmetric target keeps a symmetric skeleton: the joints a transfer placed a little differently on the
// two sides of a mirror-symmetric target (suggested pairs fit each side by itself) are averaged with their
// mirror joints, where the target's own geometry says both sides stand alike.
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/mesh/character.h"

namespace rt {

class ClosestPointTree;

/// What symmetriseJoints needs: the rest rig's joint pairs, which of them the target's geometry shows
/// symmetric, the target's mirror plane, and the rig's own asymmetry in the target's space.
struct SkeletonMirror {
    std::vector<int> jointMirror;         ///< per joint: its mirror joint in the source rig (itself: on the plane, or unpaired)
    std::vector<char> symmetric;          ///< per joint: the target stands alike about it and its mirror
    Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< the target's mirror plane: unit normal ...
    Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< ... and a point on it
    double diagonal = 1;                                ///< the target's bounding-box diagonal
    /// Per joint: half the rest rig's own asymmetry (the joint less its mirror joint's reflection about the
    /// rig's plane), carried into the target's space by the alignment.
    std::vector<Eigen::Vector3d> ownAsymmetry;
    bool isEmpty() const { return jointMirror.empty(); }
};

struct SkeletonMirrorParams {
    /// A point has a mirror when its reflection lies within this × the target's diagonal of the surface.
    double tolerance = 0.005;
    /// A joint pair is symmetric when at least this fraction of the trusted target vertices of each (their
    /// match's dominant joint; up to 20 000 of the target's vertices are looked at, every k-th) has a mirror
    /// point on the surface whose face's corner of the largest barycentric weight has a match dominated by
    /// the other joint or one next to it (its parent or a child: the matches' borders between joints are not
    /// exact); vertices within `tolerance` of the plane are left out (their own mirrors).
    double minAgreement = 0.9;
    /// Joints with fewer of those looked-at vertices than this take their parent's verdict (a fingertip, a prop).
    int minVertices = 3;
};

/// The mirror of a transfer onto `target`, from the rest rig `rest` (its joint pairs: findJointSymmetry) and
/// the correspondence `corr` (matches on a surface with `rest`'s topology and `weights`; its alignment maps
/// the rest rig into the target's space). The plane: the rest rig's, mapped by the alignment, refined on the
/// target's surface (mirrorPlaneOnSurface, mirror_plane.h). Empty when the rig has no mirror or the target's surface
/// is not symmetric (findWeightSymmetry's test: 90 % of the vertices mirrored). `tree`: built over `target`.
SkeletonMirror findSkeletonMirror(const Skeleton& rest, const std::vector<std::vector<Influence>>& weights, const TriMesh& source,
                                  const TriMesh& target, const ClosestPointTree& tree, const CorrespondenceResult& corr,
                                  const std::vector<double>& reliability, const SkeletonMirrorParams& params = {});

/// Each symmetric joint moved halfway to its mirror joint's reflection, the rig's own asymmetry kept:
/// c = ½(R(q_m) + 2a_j − q_j) (R: the reflection in the target's plane, a_j: ownAsymmetry; a joint on the plane
/// is its own mirror), less a dead zone of `deadZone` × the diagonal (q_j += (1 − zone/|c|) c when |c| > zone):
/// what the plane's fit and the rig's asymmetry leave on a target that is the source moved stays, to keep
/// the invariance exact. \param q  per joint: the placed positions (target space), in/out.
void symmetriseJoints(const SkeletonMirror& mirror, std::vector<Eigen::Vector3d>& q, double deadZone = 0.0025);

}  // namespace rt
