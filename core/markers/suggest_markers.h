#pragma once
// Suggested marker pairs (issue 18): pairs proposed without a hand-placed marker, for any topology.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/markers/marker_io.h"
#include "core/markers/marker_set.h"
#include "core/mesh/character.h"
#include "core/progress.h"
#include "core/markers/limb_search.h"
#include "core/rig/articulated_prefit.h"

namespace rt {

/// The pose fit's settings for suggestions (SuggestMarkersParams::prefit).
inline ArticulatedPrefitParams suggestionPrefit() {
    ArticulatedPrefitParams p;
    p.selectionPrior = 1e-2;
    p.twistPrior = 1e-3;
    p.pruneRounds = 0;
    return p;
}

struct SuggestMarkersParams {
    int count = 25;               ///< P-center heads: the source gets 2 × count, the target count (-k)
    double minConfidence = 0.5;   ///< pairs below are dropped (unless one is needed to cover a joint chain)
    /// A pair's confidence: exp(−(d/σ)²) (d: the posed source vertex to the target vertex, × target diagonal)
    /// × the cosine of their normals (0 when opposed) × region agreement (the target vertex's nearest posed
    /// source point is driven by the same joint or one next to it in the tree; else 0).
    double distanceScale = 0.02;
    /// A chain (an unbranched run of joints) whose own skin weight is at least this fraction of the whole
    /// gets at least one pair, its best one even below minConfidence (if above `floorConfidence`).
    double minChainMass = 0.01;
    double floorConfidence = 0.05;
    /// Then every joint whose own skin weight is at least this fraction gets a pair too, its best one if it
    /// scores at least `jointFloorConfidence`: a long chain held by one pair at its end leaves the joints
    /// between free (a knee under a robe).
    double minJointMass = 0.01;
    double jointFloorConfidence = 0.5;
    int fitVertices = 1000;       ///< the alignment and pose fit run on proxies of about this many vertices (0: the meshes)
    int alignSamples = 1500;      ///< surface samples per side for the flip search's distance scores
    int refinedFlips = 4;         ///< the best flips (of the 24) refined by ICP before the pose fit
    /// The flips' scale: the smaller of the surfaces' spreads ratio and the square root of their areas' ratio
    /// (FlipSearch::scaleFromArea; false: the spreads' alone, as before session 16).
    bool scaleFromArea = true;
    /// Also pose the source from the alignment as placed (the target as it stands in the source's frame and
    /// units) and from it turned about the vertical as a tilted flip is, among the refined flips by their surface
    /// distance (suggest_markers.cpp, addAsPlaced).
    bool asPlaced = true;
    /// The pose fit (its marker term holds the alignment's pseudo-pairs). Its settings before session 7: the
    /// transfer's later ones (selection prior 1e-3, twist prior 1e-4, Occam's test) were swept with committed
    /// markers; with pseudo-pairs they lose the arms raised 45 deg (docs/quality.md, issue 18).
    ArticulatedPrefitParams prefit = suggestionPrefit();
    double pseudoMarkerWeight = 0.01;
    double laterMarkerWeight = 1.0;  ///< ... in the later stages (their pairs carry the previous stage's pose)
    /// The pose fit runs once per entry, with this robust scale (ArticulatedPrefitParams::robustScale), its
    /// pseudo-pairs taken from the previous stage's pose: wide first (limbs far off), then the default.
    std::vector<double> robustScales = {0.2, 0.1, 0.05, 0.02};
    /// The dead zone and the selection zone of the stages after the first (degrees; ArticulatedPrefitParams::
    /// deadZone, selectionZone; < 0: the prefit's own, 6). The suggestion's pose places the pairs: an arm
    /// left 10 deg off (dropped as small by the transfer's 6 deg zone, which guards a rig against the noise
    /// between two bodies) slides every pair on it. Swept on the suggest set: 6 / 3 / 1 give 105 / 106 / 105
    /// of 130, suggested means 53.81 / 53.24 / 53.23 and maxima 427.7 / 425.3 / 446.3 (docs/quality.md,
    /// issue 18, session 13).
    double laterDeadZone = 3.0;
    /// In the stages after the first, from a limb search's pose, the joints the search turned have this factor on
    /// their prior (ArticulatedPrefitParams::jointPriorScale), and it pulls them towards undoing the search's
    /// turn rather than towards the searched pose (jointPriorCentre). The search's grid leaves a turn up to its
    /// last step off, and a child turned to make up for its parent's error (a hand turned 25° under an arm
    /// raised 43° of 45) was held there by the full prior: the later stages turned nothing. 1: the searched pose
    /// is their bind pose under the full prior, as before. Swept on the suggest set (1 / 0.1 / 0.03 / 0.01 /
    /// 0.001: 106 / 108 / 109 / 109 / 108 of 130; docs/quality.md, issue 18, session 14).
    double searchedPrior = 0.03;
    /// Flips whose rigid distance is within this factor of the best one are each posed by the first stage
    /// (which of them go on: candidateMargin, finalistMargin).
    double flipMargin = 3.0;
    /// Of those, the ones the first stage leaves within this factor of the nearest are limb-searched (1: the
    /// nearest, and a flip tied with it, kFlipTie) ...
    double candidateMargin = 1.5;
    /// ... and the ones whose reach (the nearest of the first stage's pose and the searched poses) lies within this
    /// factor of the nearest reach are fitted to the end (1: the nearest alone); the one nearest the target after
    /// that wins. 1.0 / 1.2 / every candidate give the same suggest set, and 1.0 costs least (docs/quality.md,
    /// issue 18, session 16). A runner-up within 1.2 of the winner's reach is warned as an ambiguous alignment.
    /// Before session 16 the two nearest after the first stage went on when within 1.2 of each other. Since
    /// session 19 the runner-up goes on too when one of the two is the alignment as placed (asPlaced) and they
    /// lie within 1.2 of each other (suggestion_pose.cpp, chooseFinalists).
    double finalistMargin = 1.0;
    /// The first stage's strong prior (ArticulatedPrefitParams::bindPriorStart and selectionPrior; 0: theirs):
    /// without markers to pull a limb, the default prior keeps a limb turned by 45 degrees at its bind pose.
    double firstPrior = 0;
    /// Before the fit, each limb is turned by a discrete search to where it lies on the target (limb_search.h):
    /// the fit then starts in the right basin when the rest poses differ by more than its pairing reaches.
    LimbSearchParams limbSearch;
    /// ... the fit from the searched pose is kept when its surface distance both ways ends at least this
    /// fraction below the fit from the first stage's pose.
    double searchMargin = 0.10;
    /// A fit that ends farther than this (mean surface distance both ways, × target diagonal) is said to be
    /// poor in a warning: its pairs are likely wrong. On the suggest set the fits that work end at 0.0–2.3 %,
    /// the one that failed (T-pose + legs apart + spine forward, 26 % mean error; since session 19 its placement
    /// fits it) at 3.8 %. Also how near a flip must place the source for a placement to add no start (asPlaced).
    double poorFitDistance = 0.03;
    /// With the source's clips (the Character overload): a weighted joint that the fitted pose turns further
    /// than max(its widest turn in the clips, this) + this (degrees) against its bind rotation makes the fit
    /// poor too: it fits the surface with a pose the rig never takes (a neck turned 122° where the clips turn
    /// it 9°). On the suggest set every case it flags fails issue 18's bounds (session 12, docs/quality.md:
    /// 20-65° flag the same cases, 18° would flag a horse's neck raised 30° that its clips turn 11°).
    double turnBeyondClips = 45.0;
    double turnBeyondClipsMass = 0.05;  ///< ... when such joints carry at least this share of the skin weight
    /// With a mirror symmetry of the rig and of the target, each kept pair's mirror image is added when it
    /// scores at least minConfidence and clashes with no kept pair.
    bool mirrorPairs = true;
    /// The target is symmetric when at least this fraction of its vertices (up to 2 000) have their reflection
    /// within 0.5 % of its diagonal of its surface, about the rig's plane under the fit refined on the surface.
    double minMirrored = 0.9;
    /// With a mirror symmetry of the rig, a source and a target that are both symmetric by that test (the
    /// source about the rig's plane, the target about it under the first stage's fit) stand in mirror poses:
    /// after the limb search each limb also tries either side's turns mirrored onto the other, kept when that
    /// lies both sides nearer the target than the turns the search left (searchLimbTurns' `symmetricTarget`;
    /// with `limbSearch.mirrorProposals` only).
    /// Joint by joint the search can settle a small joint on one side in a turn its mirror does not take (a
    /// T-posed source onto arms hanging: a finger turned 48° on one side, 12° on the other; docs/quality.md,
    /// issue 18, session 15).
    bool symmetricSearch = true;
};

struct SuggestedPair {
    MarkerPair pair;
    double confidence = 0;
    int joint = -1;               ///< the source vertex's dominant joint
    bool chainCover = false;      ///< kept below minConfidence so that its chain has a pair
};

struct MarkerSuggestion {
    std::vector<SuggestedPair> pairs;    ///< kept, best first
    std::vector<SuggestedPair> dropped;  ///< scored but below minConfidence (or duplicates)
    Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();  ///< the marker-free global similarity (source → target)
    double alignmentDistance = 0;        ///< mean surface distance both ways after the pose fit kept (× target diagonal)
    bool poorFit = false;                ///< alignmentDistance above poorFitDistance, or a turn beyond the clips (warned)
    double secondDistance = 0;           ///< the runner-up flip's: after the first stage, or its kept fit's when it went on too
    /// The poses the fit below starts from, in order: each a per-joint skinning of the source posed by the ones
    /// before (the first stage's fit, then the limb search's turns; empty: the fit is of the source itself).
    std::vector<Matrix4dList> startPoses;
    std::vector<double> searchDegrees;   ///< per joint, the limb search's turn among those poses (empty: none kept)
    ArticulatedPrefitResult fit;         ///< the pose fit from that alignment (of the source posed by startPoses)
    std::vector<std::string> uncoveredChains;  ///< chains without a usable pair (named by their first joint)
    std::vector<std::string> warnings;
    double seconds = 0;
    MarkerSet markers() const;
};

/// The source (its skeleton, welded surface and weights) posed by a marker-free fit onto the target: a
/// global similarity from the principal axes (the 24 axis flips scored by the surface distance both ways,
/// the best refined by ICP), then the articulated pose fit (fitArticulatedPose) started there.
/// Pairs: the P-center heads of both sides, each paired with the nearest vertex of the other side after the
/// fit, scored by position, normal and skin region (SuggestMarkersParams); low-confidence pairs dropped,
/// except the best of a joint chain that has none.
/// \throws InputError for an unrigged source or an empty surface; Cancelled.
MarkerSuggestion suggestMarkers(const Skeleton& skeleton, const TriMesh& source,
                                const std::vector<std::vector<Influence>>& weights, const TriMesh& target,
                                const SuggestMarkersParams& params = {}, const Progress& progress = {});

/// Per joint: the widest turn (degrees) the character's clips give it against its bind rotation (0 for a
/// joint without rotation keys).
std::vector<double> clipTurnRange(const Character& character);

/// The same on characters (their welded surfaces: marker indices as marker files hold them); with the
/// source's clips also the turn test of SuggestMarkersParams::turnBeyondClips.
MarkerSuggestion suggestMarkers(const Character& source, const Character& target,
                                const SuggestMarkersParams& params = {}, const Progress& progress = {});

/// Confidence of given pairs (e.g. hand-placed or edited ones) under the suggestion's fit: the same score as
/// the suggested pairs get. A pair whose sides are swapped left/right or that pairs a hand with a foot lies
/// far from the fitted pose and scores about 0.
std::vector<double> pairConfidence(const MarkerSuggestion& fit, const Skeleton& skeleton, const TriMesh& source,
                                   const std::vector<std::vector<Influence>>& weights, const TriMesh& target,
                                   const MarkerSet& pairs, const SuggestMarkersParams& params = {});

/// Writes the kept pairs as a marker file (marker_io.h format, readable by loadMarkers) with a
/// "confidence" field per pair. \throws InputError naming `path`.
void saveSuggestedMarkers(const MarkerSuggestion& suggestion, const std::string& path, const MarkerFileInfo& info = {});

}  // namespace rt
