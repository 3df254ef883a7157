#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/mesh/character.h"
#include "core/progress.h"
#include "core/rig/articulated_prefit.h"
#include "core/correspondence/rigid_fit.h"
#include "core/pipeline/unmarked_limbs.h"
#include "core/rig/joint_placement.h"
#include "core/rig/skeleton_transfer.h"
#include "core/rig/skin_transfer.h"

namespace rt {

/// How target vertices find their source points.
enum class CorrespondenceMethod {
    Fitted,        ///< computeCorrespondence: fair, fit, read back (the method)
    ClosestPoint,  ///< closest point after the marker similarity (the baseline's correspondence)
};

/// The pose fit's settings for a transfer (TransferParams::prefit): the marker term a mean over at most 50
/// pairs (markerMeanCap; hand-placed sets have about 25, suggested ones 40-100). Swept on the suggest set:
/// no cap / 50 / 30 give suggested means 53.24 / 52.19 / 52.14 and maxima 425.3 / 416.2 / 418.4, 30 with
/// one reversed case 0.44 -> 1.65 %; every committed marker file has at most 28 pairs.
/// A hidden chain turns at its top where the marker pairs below it are left off (hiddenChainTop: legs apart
/// under a skirt; docs/quality.md, "Issue 12, session 18"). Not in the suggestion's own pose fit, whose
/// pseudo-pairs are the previous pose's nearest vertices and say nothing of where a foot lies.
inline ArticulatedPrefitParams transferPrefit() {
    ArticulatedPrefitParams p;
    p.markerMeanCap = 50;
    p.hiddenChainTop = true;
    return p;
}

struct TransferParams {
    CorrespondenceMethod correspondence = CorrespondenceMethod::Fitted;
    CorrespondenceParams fitting;     ///< solver etc. for CorrespondenceMethod::Fitted
    /// The source posed by its own skeleton onto the target first (fitArticulatedPose); everything after
    /// (correspondence, trust tests, skeleton, skin, clips) works from the posed source. Not in the baseline.
    ArticulatedPrefitParams prefit = transferPrefit();
    /// Frames whose geometry the pose fit found on the target keep its orientation in the skeleton transfer
    /// (SkeletonTransferParams::settledFrames); the others still swing towards their children.
    bool settleFramesByPoseFit = true;
    /// After the pose fit, the limbs no marker reaches that it left off the target are searched and the fit
    /// run again from there (core/pipeline/unmarked_limbs.h). Not in the baselines.
    UnmarkedLimbParams unmarkedLimbs;
    /// A fitted correspondence already computed on these welded surfaces (the app's step 4): used instead
    /// of computing it again. Must match the surfaces' vertex and face counts (else InputError).
    std::optional<CorrespondenceResult> givenCorrespondence;
    SkeletonTransferParams skeleton;
    /// The weights are read off a second fit whose membrane stiffness ends at this value (tighter than
    /// `fitting.stiffnessEnd`, so the map follows the surface more closely); the skeleton keeps the smoother
    /// first fit (also when it is `givenCorrespondence`). 0 or equal to `fitting.stiffnessEnd`: one fit for
    /// both. Measured in docs/quality.md.
    double skinStiffnessEnd = 1e-4;
    /// Refine the alignment by ICP and, on target vertices where plain closest points pass the trust test,
    /// use them instead of the fitted matches for the skeleton fit (not in the baseline) ...
    bool closestPointWhereTrusted = true;
    /// ... and for the weights too (else the weights keep the fitted matches unless the tight alignment below
    /// is taken; measured in docs/quality.md).
    bool closestPointForSkin = false;
    double closestPointTrust = 0.5;  ///< ... with the skin's distance and angle thresholds scaled by this
    /// ... and where the closest point lies within this fraction of the source's bounding-box diagonal of
    /// the fitted match (else it slid along a limb whose proportions differ; docs/quality.md)
    double closestPointAgreement = 0.02;
    /// Then a second, trimmed point-to-plane refinement (both directions, kept distance 2 % halving to 0.1 %);
    /// its closest points serve the weights when afterwards at least `tightMinOverlap` of both surfaces lie
    /// within `tightOverlapTolerance` (× diagonal) of each other and that fraction grew by `tightMinOverlapGain`
    /// (bodies that coincide exactly, which the first refinement missed; measured in docs/quality.md).
    AlignmentRefinement tightAlignment{20, 0.02, 0.001, 0.5, 45.0, true, true, 0.1, 4000};
    double tightOverlapTolerance = 0.0025;
    double tightMinOverlap = 0.35;
    double tightMinOverlapGain = 0.15;
    bool tightForSkinOnly = true;     ///< the skeleton keeps the first refinement's matches
    SkinTransferParams skin;          ///< thresholds, inpainting, maxInfluences
    /// A match is trusted for the skeleton fit within this distance (× target diagonal; the normal test is the
    /// skin's). The skin's own, skin.maxDistance, is tighter (0.01 since session 8: cloth that floats a little
    /// off the body is inpainted rather than copied from the body below; the sweep is in docs/quality.md).
    /// 0.025 since session 17: with the joints' translation measured along the surface
    /// (SkeletonTransferParams::tangentialTranslation) cloth a little further off no longer moves them (0.02 before;
    /// the sweep in docs/quality.md, issue 12, session 17).
    double skeletonMaxDistance = 0.025;
    /// On a bilaterally symmetric target (findWeightSymmetry), inpainted weights are averaged with their
    /// mirror vertices' (left/right joints swapped) before the sharpening.
    bool mirrorWeights = true;
    /// ... and, when the source's own vertices on its mirror plane have symmetric weights (their mean
    /// planeWeightAsymmetry at most this; 0: off), the target's trusted vertices on the plane get symmetric
    /// weights too.
    double planeAsymmetry = 0.05;
    /// A mirror-symmetric target of a symmetric rig keeps a symmetric skeleton: joints placed differently on
    /// the two sides are averaged with their mirrors where the target's geometry stands alike about both
    /// (findSkeletonMirror, symmetriseJoints: core/rig/skeleton_mirror.h). Not in the baselines.
    bool symmetricSkeleton = true;
    double symmetricSkeletonZone = 0.0025;  ///< ... less a dead zone of this × the diagonal (symmetriseJoints)
    /// Joints placed by hand (the app's step 5), applied to the transferred rig at the end (placeJoints).
    std::vector<JointPlacement> jointPlacements;
    /// The closest-point baseline: closest-point correspondence, every vertex copies its closest point's
    /// weights (no trust test, no inpainting). Overrides `correspondence` and `skin.inpaint`.
    bool baseline = false;
    /// The nearest-copy baseline (issue 12; core/rig/nearest_copy.h): the source skeleton moved by the marker
    /// similarity only, every target vertex copies the nearest aligned source vertex's weights. Overrides
    /// everything else.
    bool nearestCopyBaseline = false;
};

struct StageTiming {
    std::string stage;
    double seconds = 0;
};

struct TransferResult {
    Character character;                 ///< the rigged, animated target
    CorrespondenceResult correspondence; ///< the matches the weights were read from, on the welded surfaces
    WeldedSurface targetSurface;
    std::vector<double> reliability;     ///< #target welded V (1 trusted match, 0 inpainted)
    int matchedVertices = 0, inpaintedVertices = 0, unreachedVertices = 0;
    int jointsFromGeometry = 0;          ///< joints fitted on their own samples (others follow their parent)
    /// Joints the markers slid along their bones by more than 0.1 % of the target's diagonal, largest
    /// first: name and distance (target units; SkeletonTransferParams::markerPull).
    std::vector<std::pair<std::string, double>> markerSlides;
    double legLengthRatio = 1.0;
    ArticulatedPrefitResult prefit;      ///< the source's pose fit (prefit.posed: the source was re-posed)
    std::vector<StageTiming> timings;    ///< per stage, in order
    std::vector<std::string> warnings;
    std::vector<std::string> checkFailures;  ///< runTransferJob: checkResult's findings (result_check.h)

    double totalSeconds() const;
};

/// Skeleton, skin and clips of `source` onto the static `target` (method steps 2-4 after the markers):
/// weld both, correspond, transfer the skeleton, the skin and every clip. Markers index the welded
/// surfaces (weldSurface) and are resolved against them (nearest-vertex fallback, with a warning).
/// Progress stages: correspondence 0-70%, skeleton, skin, clips. \throws InputError (source not rigged,
/// target empty, too few markers), SolverError, Cancelled.
TransferResult transferRig(const Character& source, const Character& target, const MarkerSet& markers,
                           const TransferParams& params = {}, const Progress& progress = {});

/// The transfer poses the source by its own skeleton first (prepareSource): the pose fit is on and neither
/// the baseline nor the closest-point correspondence is asked for.
bool posesSource(const TransferParams& params);

/// The source as the transfer uses it: posed onto the target by its own skeleton (fitArticulatedPose)
/// when `params.prefit.enabled` and not the baseline, else as it is; then the limbs no marker reaches
/// (params.unmarkedLimbs; `targetTree` over `target`, or nullptr: built here). `surface` is `sourceSurface`
/// with the posed positions (same vertex order and faces; markers keep their indices).
struct PreparedSource {
    Character character;
    WeldedSurface surface;
    ArticulatedPrefitResult prefit;
};
PreparedSource prepareSource(const Character& source, const WeldedSurface& sourceSurface,
                             const std::vector<std::vector<Influence>>& sourceWeights, const TriMesh& target,
                             const MarkerSet& markers, const TransferParams& params, const Progress& progress = {},
                             const ClosestPointTree* targetTree = nullptr);

/// One file-to-file transfer: the batch unit of rigtransfer-cli and the app.
struct TransferJob {
    std::string source;   ///< rigged character file
    std::string target;   ///< static mesh file
    std::string markers;  ///< marker file (core/markers/marker_io.h)
    std::string output;   ///< .glb .gltf or .dae; empty: not written
    /// Joints placed by hand, added to TransferParams::jointPlacements for this job.
    std::vector<JointPlacement> jointPlacements;
    /// Marker positions far from their mesh are snapped to the nearest vertex (else an InputError;
    /// loadMarkers, kFarMarkerFraction).
    bool snapMarkers = false;
    /// A result failing checkResult is an InputError naming the target (else its failures are listed in
    /// TransferResult::checkFailures and the file is written).
    bool strictCheck = false;
    /// Failures known before the transfer (suggested pairs from a poor fit), listed first among the result's
    /// checkFailures: refused like them when `strictCheck`.
    std::vector<std::string> knownFailures;
};

/// Loads, transfers and (if `job.output` is set) exports with `maxInfluences` per vertex. The timings
/// include "load", ... , "export". The marker file is refused when its positions lie far from the meshes
/// (unless `job.snapMarkers`) or nearly on one line (checkMarkerSpread). The result is checked
/// (checkResult) before it is written.
/// \throws like transferRig and loadCharacter/saveCharacter/loadMarkers.
TransferResult runTransferJob(const TransferJob& job, const TransferParams& params = {}, const Progress& progress = {});


}  // namespace rt
