#pragma once
#include <string>
#include <vector>

#include "core/markers/marker_set.h"
#include "core/mesh/character.h"
#include "core/progress.h"
#include "core/mesh/skinning.h"

namespace rt {

class ClosestPointTree;

struct ArticulatedPrefitParams {
    bool enabled = true;
    /// Prior towards the bind pose: a joint turned by θ radians costs `bindPrior` θ² in units of the mean
    /// squared residual (× target diagonal)². A joint whose geometry moves little when it turns (a short
    /// bone, a prop joint) stays at its bind rotation; a limb whose surface disagrees turns.
    double bindPrior = 1e-6;
    /// Per joint, a factor on that prior (bindPrior and, while annealing, bindPriorStart and selectionPrior; not on
    /// the twist prior). Empty: 1 for every joint.
    std::vector<double> jointPriorScale;
    /// Per joint, where that prior pulls the joint's turn: the rotation vector of ArticulatedPose's turn D_j (empty:
    /// 0, the bind pose). The twist prior still pulls towards 0: centred there too, the suggest set lost two cases
    /// (docs/quality.md, issue 18, session 14).
    std::vector<Eigen::Vector3d> jointPriorCentre;
    /// Extra prior on the twist part of a turn (about the bone towards the joint's child, or the joint's
    /// own axis when it has none): a round limb says little about its twist.
    double twistPrior = 1e-4;  ///< 1e-3 before session 7 (the sweep: docs/quality.md): a swing about the body's axis has a twist part
    bool twistOnlyWhileSelecting = false; ///< true: the refinement of the selected joints leaves the twist free (drifts on other bodies: docs/quality.md)
    bool targetToSource = true;     ///< also the target samples → posed source term
    /// Bone lengths are unknowns too (one factor per bone from its parent; the parent's own vertices stretch
    /// along it, as rescaleBones does): a longer or shorter limb is not mistaken for a bent one.
    bool fitLengths = true;
    double lengthZone = 0.05;       ///< length changes below about this fraction are dropped like small turns
    /// Weight of the marker term against each surface term (both are means over their residuals).
    double markerWeight = 1.0;
    /// > 0: the marker term is a mean over at most this many pairs (a larger set: each pair weighs as one of
    /// this many). 0: over all of them. A set of suggested pairs spread over the whole body (40-100 pairs)
    /// otherwise weighs each pair on a limb less than a hand-placed set whose pairs sit on the limbs
    /// (transferPrefit sets it; docs/quality.md, issue 18, session 13).
    double markerMeanCap = 0;
    /// Robust scale of the closest-point residuals (× target diagonal): a residual r counts with weight
    /// 1/(1 + (r/σ)²)².
    double robustScale = 0.02;
    /// Closest-point pairs whose normals differ by more than this are not used (degrees).
    double maxNormalAngle = 60.0;
    /// After the fit a joint keeps its turn only when at least this weighted fraction of its own samples
    /// lies within trustDistance (× target diagonal) of the target with normals within trustAngle; else it
    /// goes back to its bind rotation (all or nothing: a part turn would leave frames the later stages
    /// cannot tell from noise). 0: off.
    double minTrusted = 0.7;
    double trustDistance = 0.02;
    double trustAngle = 45.0;  ///< degrees
    /// A chain of joints whose own geometry fails that test and lies mostly under the target's surface (legs
    /// under a skirt), below a joint that passes it: when, after the test and the refinement, the hand-placed
    /// marker pairs on the trusted geometry below the chain (the feet) lie more than trustDistance off (RMS),
    /// the chain's top joint turns again, the hidden joints below it stay at their bind rotations, and the
    /// refinement leaves out the closest-point residuals of the hidden geometry (the cloth is not the leg): the
    /// pairs and the trusted surface below say the turn. Off here; on in the transfer (transferPrefit).
    bool hiddenChainTop = false;
    int maxSamples = 2000;          ///< per direction (source vertices, target vertices), evenly strided
    /// The prior starts at this and falls geometrically to `bindPrior` over the annealing rounds: the
    /// turns the data ask for most come first, and the fit stays on the branch that starts at the bind
    /// pose (no chain of turns that cancel out).
    double bindPriorStart = 1e-2;
    /// ... down to this, where the joints that still turned beyond the dead zone are selected; only those
    /// are then refined, at `bindPrior` (a weak prior: a real change of pose is recovered without bias).
    /// 1e-3 since session 7 (the sweep on the whole set, docs/quality.md: 1e-2 spread an arm's turn over the
    /// spine and the shoulders).
    double selectionPrior = 1e-3;
    /// ... a joint is selected when its turn survives this dead zone (degrees; shrunk as `deadZone`, it keeps
    /// more than 1e-9 rad from about a third of the zone on: in effect every joint the stage turned at all)
    double selectionZone = 6.0;
    /// A bone length is refined only when the strong-prior stage changed it by more than this × lengthZone
    /// (the global scale and a uniform change of all bones trade off freely: small changes are that trade).
    double lengthSelection = 2.0;
    /// true: every bone length is refined at the weak prior with the selected turns, and the test above is
    /// made on the refined lengths (before the re-refinement): under the strong prior the global scale
    /// takes up a change that only some bones have. false: the test is made on the strong-prior stage.
    bool lengthsProbed = true;
    double lengthProbePrior = 1e-5;  ///< the prior on the lengths while they are probed (bindPrior's units)
    bool lengthPriorKept = false;    ///< true: that prior also while the kept ones are refined again (else bindPrior)
    double lengthEvidence = 0.1;     ///< a probed length is kept only when it explains this fraction of the data energy
    double lengthSetEvidence = 2.0;  ///< ... and all the probed lengths together explain this multiple of it
    /// ... and both ends' own geometry lies on the target (minTrusted), when `lengthTrust`; when false, a bone
    /// whose end is hidden (a leg under a skirt) may keep its length if its mirror bone (findJointSymmetry)
    /// changed by the same factor, within lengthZone: bodies are re-proportioned on both sides alike, while a
    /// wrong marker pair on one side is not mirrored (docs/quality.md, issue 12, session 7).
    bool lengthTrust = false;
    /// After the fit, each kept turn is tried back at the bind rotation with the rest refined for this many
    /// rounds, and stays there when the energy is no higher (PoseFitter::prune); 0: off.
    int pruneRounds = 5;
    int globalIterations = 4;       ///< rounds (closest points, then one Levenberg–Marquardt step) with the similarity only
    int annealIterations = 16;      ///< ... then with every joint free, the prior falling
    int finalIterations = 10;       ///< ... then the selected joints at the final prior
    /// Turns below about this angle (degrees) are dropped as noise (shrunk a·r/(1 + r), r = (a/zone)^k,
    /// the same shrinkage as the skeleton transfer's frames, SkeletonTransferParams::swingDeadZone); 0: off.
    double deadZone = 6.0;
    double deadZoneSharpness = 16.0;
    /// true: the turns and length changes within their dead zones are dropped and the kept ones refined once
    /// more before the zones are applied, so the joints below make up for what was dropped (a shoulder's 4°
    /// dropped at the end left the arm it carries 4° off: an arm swung forward 60° played 0.55 % mean).
    bool refitAfterZones = true;
};

struct ArticulatedPrefitResult {
    /// Per source joint: the rigid motion of the joint (and of the vertices it drives) from the source's
    /// bind pose to the fitted pose, in the source's own space (the similarity is not part of it).
    /// Identity for a joint that keeps its bind rotation relative to its parent.
    Matrix4dList motion;
    /// Per source joint: its skinning matrix in the fitted pose (motion, after the stretch of the joint's own
    /// vertices along the bones whose length changed).
    Matrix4dList skinning;
    std::vector<double> lengthFactor;  ///< per joint: length of the bone from its parent, fitted / source
    std::vector<double> turnDegrees;   ///< per joint: its turn relative to its parent (after the dead zone)
    /// Per joint: its own geometry lies on the target after the fit (ArticulatedPrefitParams::minTrusted),
    /// so its frame is the fitted one, turned or not; false for joints without geometry of their own.
    std::vector<bool> frameTrusted;
    Eigen::Matrix4d similarity = Eigen::Matrix4d::Identity();  ///< posed source → target
    /// The probed bone lengths' evidence together (ArticulatedPrefitParams::lengthSetEvidence's measure;
    /// 0 when no length was probed).
    double lengthSetEvidence = 0;
    double rmsBefore = 0, rmsAfter = 0;  ///< RMS closest-point + marker residual (× target diagonal)
    int iterations = 0;
    bool posed = false;                ///< some joint turned (else the source is used as it is)
    std::vector<std::string> warnings;
};

/// Articulated pre-fit (issue 12; after kinematic ICP, Fechteler & Eisert, and FAKIR, Fu et al. 2019):
/// poses the skinned source by its own skeleton onto the target, so that the later stages compare the
/// target with the source *as it stands there*. Unknowns: a similarity and one turn per joint that moves
/// geometry (the roots' turns are the similarity's). Energy: the mean squared marker residual, robust
/// point-to-plane closest-point residuals both ways (source samples → target surface, target samples →
/// posed source samples) and a prior towards the bind pose (plus one on twist). Each round finds the
/// closest points anew and takes one Levenberg–Marquardt step on the dense normal equations (7 + 3 per
/// joint), accepted only if it lowers that round's energy.
/// Schedule (docs/quality.md): the similarity alone; then every joint and bone under a strong prior
/// (`bindPriorStart` → `selectionPrior`; the turns the data ask for most come first, no chains of turns
/// that cancel); the joints it turned at all are refined at the weak `bindPrior` (no bias on a real change
/// of pose) with every bone length probed (`lengthProbePrior`); a length is kept only where it changed by
/// over `lengthSelection` × `lengthZone` and explains enough of the residual, alone (`lengthEvidence`) and
/// with the other lengths (`lengthSetEvidence`: a different body on the same bones explains little, a
/// re-proportioned one much; docs/quality.md, session 6); a joint whose own geometry does
/// not then lie on the target (`minTrusted`: a knee under a robe) goes back to its bind rotation, a bone to
/// its length where either end fails; the kept unknowns are refined again; the dead zones last.
/// \param source, weights  the source's welded surface (#V×3, source space) and its per-vertex weights
/// \param target  the target's welded surface; \param markers  pairs on the two welded surfaces (>= 3)
/// \param targetTree  a closest-point tree of `target` itself, shared with the caller (nullptr: the fit builds one)
/// \throws InputError for fewer than 3 usable markers or sizes that do not match; Cancelled.
ArticulatedPrefitResult fitArticulatedPose(const Skeleton& skeleton, const TriMesh& source,
                                           const std::vector<std::vector<Influence>>& weights,
                                           const TriMesh& target, const MarkerSet& markers,
                                           const ArticulatedPrefitParams& params = {},
                                           const Progress& progress = {}, const ClosestPointTree* targetTree = nullptr);

}  // namespace rt
