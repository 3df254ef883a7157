#pragma once
#include <string>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/mesh/character.h"
#include "core/progress.h"

namespace rt {

struct SkinTransferParams {
    double maxDistance = 0.01;      ///< a match is trusted within this distance (× target bbox diagonal; 0.02 before session 8)
    double maxNormalAngle = 45.0;   ///< ... and when the normals differ by at most this (degrees)
    /// A match this close (× diagonal: the surfaces touch) is trusted with normals up to `touchAngle` apart:
    /// at a crease (a bent knee's back, cloth folded onto the body) the two surfaces' normals differ by more
    /// than maxNormalAngle where the match itself is right; a gap's wrong side (the other leg) is never this
    /// close. 0: off. Swept with the quality set (docs/quality.md, issue 12, session 17).
    double touchDistance = 0.001;
    double touchAngle = 75.0;
    bool inpaint = true;            ///< false: every target vertex copies its match (the closest-point baseline)
    /// Pull of an untrusted vertex towards its own (closest) match's weights in the inpainting, relative to
    /// its Laplacian degree, scaled by the normal agreement max(0, cos)^2 of the match (0: pure inpainting).
    double matchPull = 1.0;
    bool cotangent = true;          ///< cotangent Laplacian (clamped non-negative) or uniform (graph) Laplacian
    int smoothingIterations = 8;    ///< averaging passes over the inpainted vertices afterwards (0 = none)
    double smoothingStrength = 0.5; ///< blend factor of one averaging pass
    /// After the averaging, inpainted weights are raised to this power and renormalised (1 = off; loose
    /// clothing follows one bone more than a smooth blend) ...
    double sharpenPower = 3.0;
    /// ... fully where the match is at least 2 × this far from the source (× diagonal), not at all closer
    /// than this, linearly between (0: everywhere)
    double sharpenDistance = 0.001;
    int maxInfluences = 4;          ///< kept per vertex (1..8), renormalised
    /// Inpainted weights past a bone's end: a vertex whose projection on the bone of joint j (to its child
    /// with the most weight below it) lies beyond the child joint gives j's weight to that child (a skirt's
    /// hem below the knee follows the shin, not the thigh). Needs the target skeleton (transferSkin's `bones`).
    bool pastBoneEndToChild = true;
    /// A vertex whose dominant joint lies at least this many bones from every neighbour's dominant joint takes
    /// its neighbours' mean weights, and so does a small patch of them on another branch of the skeleton (a
    /// hand's fingers weighted to the thigh they touch; replaceStrayWeights; needs the skeleton, transferSkin's
    /// `bones`). 0: off.
    int strayHops = 3;
};

struct SkinTransferResult {
    std::vector<std::vector<Influence>> weights;  ///< #target welded V, sorted by decreasing weight, sum 1
    std::vector<double> reliability;              ///< #target welded V: 1 trusted match, 0 inpainted
    int matched = 0;                              ///< trusted vertices (weights interpolated)
    int inpainted = 0;                            ///< vertices solved by the Laplacian
    int unreached = 0;                            ///< vertices in components without a trusted match (copied)
    int symmetrisedOnPlane = 0;                   ///< trusted vertices on the plane given symmetric weights
    int strays = 0;                               ///< vertices given their neighbours' weights (strayHops)
    std::vector<std::string> warnings;
};

/// A bilateral symmetry of the target: each vertex's mirror vertex (-1: none) and each joint's mirror joint
/// (by the skeleton's mirror symmetry, findJointSymmetry, whatever the names; itself on the plane, -1 when the
/// symmetry left it unmatched: off the plane with no pair, as a foot whose knee the source holds bent). Empty
/// when the skeleton or the mesh is not symmetric.
struct WeightSymmetry {
    std::vector<int> vertexMirror;
    std::vector<int> jointMirror;
    /// The target's trusted vertices on the plane (their own mirror) get mirror-symmetric weights too: set
    /// when the source's own plane vertices have them (planeWeightAsymmetry), so a rig whose artist weighted
    /// the centre line to one side keeps it. A trusted match can lie beside the plane on the source: a
    /// skirt's centre line between the legs matched to one shin.
    bool symmetricPlane = false;
    /// ... those whose match does not read the source's own plane vertices only (#target; empty: none): a
    /// match off the source's plane, or one that takes more than a tenth of its weights from source
    /// vertices that are not their own mirror on the plane (a face between two one-sided vertices beside it).
    /// A match on the source's plane vertices keeps their weights, whatever their small asymmetry (the
    /// invariance: a vertex matched onto itself).
    std::vector<char> offPlaneMatch;
    /// The mirror plane the vertex mirrors were sought about (findWeightSymmetry: the skeleton's, refined on
    /// the surface), set whenever the skeleton has one and the mesh has faces, even when the mesh is not
    /// symmetric.
    bool hasPlane = false;
    Eigen::Vector3d planeNormal = Eigen::Vector3d::UnitX();
    Eigen::Vector3d planePoint = Eigen::Vector3d::Zero();
    bool isEmpty() const { return vertexMirror.empty(); }
};

/// The mirror plane is the one between the skeleton's left/right joint pairs found by findJointSymmetry
/// (normal: their mean left − right direction, through their mean midpoint), refined on the surface (a
/// skeleton placed a little asymmetrically tilts its plane; the surface's own symmetry does not: see
/// mirrorPlaneOnSurface, mirror_plane.h); a vertex's mirror is the vertex within `tolerance` × diagonal of its mirrored
/// position. Symmetric when at least `minFraction` of the vertices have one.
/// The test looks at up to 2 000 vertices (every k-th); mirrors are then found for `vertices` only (all when
/// null; the others get -1). (`tree`: one already built over `mesh`, reused.)
/// `pairing`: when given and symmetric, the joint pairs are its own (the source's: which joints are left and
/// right is the rig's, not where a transfer placed them; a fingertip placed a little off its mirror position
/// is still the other fingertip's pair), the plane still `skeleton`'s.
WeightSymmetry findWeightSymmetry(const TriMesh& mesh, const Skeleton& skeleton, double tolerance = 0.005,
                                  double minFraction = 0.9, const class ClosestPointTree* tree = nullptr,
                                  const std::vector<int>* vertices = nullptr, const Skeleton* pairing = nullptr);

/// Mean over the vertices on the mirror plane (symmetry.vertexMirror[v] == v) of ½‖w(v) − w̃(v)‖₁, w̃ the
/// weights with each joint swapped for its mirror joint (0: the plane's weights are symmetric, 1: all on one
/// side); -1 when no vertex lies on the plane.
double planeWeightAsymmetry(const WeightSymmetry& symmetry, const std::vector<std::vector<Influence>>& weights);

/// Whether the source's own plane vertices (findWeightSymmetry of `source` and its skeleton) have symmetric
/// weights: planeWeightAsymmetry at most `maxAsymmetry` (false when the source has no plane vertices).
bool hasSymmetricPlaneWeights(const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
                              const Skeleton& sourceSkeleton, double maxAsymmetry);

/// Sets WeightSymmetry::symmetricPlane on the target's `symmetry` (from findWeightSymmetry; empty when the
/// target mesh is not symmetric): the target's vertices within 0.5 % of its diagonal of the plane
/// (`symmetry`'s, refined on the surface, else the target skeleton's) that are their own mirror (no other
/// vertex nearer their reflection; `targetTree`: one built over `target`, else built here) become their own
/// mirrors, whether or not the whole mesh is symmetric (an outfit with a prop on one side), the joint pairs being the source rig's when the symmetry has none; `offPlaneMatch` marks the
/// vertices whose match (`corr`) lies farther than 0.5 % of the source's diagonal from the source skeleton's
/// plane, or takes more than 0.1 of its barycentric weight from source vertices that are not on that plane
/// and their own mirror (within the same 0.5 %, no other vertex nearer their reflection). Nothing when either
/// skeleton has no plane.
void addSymmetricPlane(const TriMesh& source, const Skeleton& sourceSkeleton, const TriMesh& target, const Skeleton& targetSkeleton,
                       const CorrespondenceResult& corr, WeightSymmetry& symmetry,
                       const class ClosestPointTree* targetTree = nullptr);

/// Per target vertex: 1 if its match is trusted (distance and normal-angle thresholds), else 0.
/// The match distance is `corr.targetResidual` (bbox-diagonal units); the normal of the matched source face
/// is taken on the aligned source and on the source moved onto the target (`sourceOnTarget`); either agreeing
/// is enough.
std::vector<double> matchReliability(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr,
                                     const SkinTransferParams& params = {});

/// Source weights interpolated barycentrically at every target vertex's match.
std::vector<std::vector<Influence>> interpolateWeights(const TriMesh& source,
                                                       const std::vector<std::vector<Influence>>& sourceWeights,
                                                       const std::vector<SurfacePoint>& points);

/// Skin weights for the target's welded surface (method step 4): trusted matches interpolate the source
/// weights, the rest are inpainted (minimal Laplacian energy with the trusted vertices as Dirichlet
/// constraints, plus a soft pull towards the untrusted match weighted by its normal agreement, per joint,
/// one sparse Cholesky factorisation); components no trusted match reaches copy
/// their (untrusted) matches. Then optional smoothing, symmetrisation of the inpainted weights with their
/// mirror vertices (`symmetry`, if given and not empty), sharpening, normalisation and the influence limit.
/// (The inpainting's steps: weight_inpainting.h.)
SkinTransferResult transferSkin(const TriMesh& source, const std::vector<std::vector<Influence>>& sourceWeights,
                                const TriMesh& target, const CorrespondenceResult& corr,
                                const SkinTransferParams& params = {}, const Progress& progress = {},
                                const WeightSymmetry* symmetry = nullptr, const Skeleton* bones = nullptr);

/// Writes welded-surface weights onto the character's meshes (every original vertex takes the weights of
/// its welded vertex; one no face uses, those of the nearest welded vertex).
void applyWeldedWeights(Character& character, const WeldedSurface& surface,
                        const std::vector<std::vector<Influence>>& weights);

}  // namespace rt
