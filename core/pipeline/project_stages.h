#pragma once
// What a stage takes from a project, decided once for the app's wizard and the CLI (Qt-free): the parameters
// of each stage from the project's settings, the cached correspondence a transfer may reuse, and the
// correspondence stage itself (the source posed as the transfer will pose it, then the matches and their
// marker residuals). When results are stale: stages.h.
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/io/character_io.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/project/project.h"

namespace rt {

/// The project's correspondence method: Fitted when it asks for "fitted" and `fittedAvailable`, else the
/// closest-point baseline.
CorrespondenceMethod correspondenceMethodOf(const Project& project, bool fittedAvailable = true);
/// "fitted" or "closest", the project file's names.
std::string correspondenceMethodName(CorrespondenceMethod method);

/// The transfer's parameters from the step 5 settings (the CLI's options fill the same struct).
TransferParams transferParamsOf(const TransferSettings& settings, CorrespondenceMethod method);
/// ... from the project: its step 5 settings, the correspondence's parameters and the joints placed by hand.
/// The app's step 4 poses the source with them (correspondenceStage), so its correspondence is the one
/// transferRig would compute itself.
TransferParams transferParamsOf(const Project& project, bool fittedAvailable = true);

/// The app's step 5: transferParamsOf(project) with step 4's correspondence when it is current
/// (`correspondenceStale` false; reusableCorrespondence), so the transfer does not compute it again.
TransferParams transferStageParams(const Project& project, bool correspondenceStale, bool fittedAvailable = true);

/// The export's options from the project's export settings (step 7).
ExportOptions exportOptionsOf(const Project& project);

/// The candidates' parameters for the source and the target: the source gets 2k candidates, the target k.
std::pair<CandidateParams, CandidateParams> candidateParamsOf(const Project& project);

/// The project's correspondence for the transfer to reuse (TransferParams::givenCorrespondence) when it is
/// current (computed, not stale), else none.
std::optional<CorrespondenceResult> reusableCorrespondence(const Project& project, bool stale);

/// What dropUnfitResults dropped.
struct DroppedResults {
    bool candidates = false, correspondence = false;
};
/// A reopened project's cached results checked against the loaded inputs' welded surfaces (a changed file
/// invalidates them; -1: that input is not loaded). Dropped: the candidates of both sides when either has a
/// head or a cluster map outside its surface, a correspondence computed for another target.
DroppedResults dropUnfitResults(Project& project, int sourceVertices, int targetVertices);

/// Per marker pair: the distance of the aligned source marker from its target marker in units of the target's
/// bounding-box diagonal (CorrespondenceResult::markerResidual), filled when the method left it empty.
void fillMarkerResiduals(CorrespondenceResult& result, const TriMesh& source, const TriMesh& target,
                         const MarkerSet& markers);

/// The app's step 4: the source posed onto the target first, as the transfer will pose it (same parameters),
/// then the correspondence (fitted or closest point) on the posed welded surface.
struct CorrespondenceStage {
    CorrespondenceResult result;
    std::shared_ptr<const Character> posedSource;  ///< null unless the pose fit re-posed the source
    bool poseFitRan = false;                       ///< the pose fit was asked (fitted method, rigged source)
    ArticulatedPrefitResult prefit;                ///< its result when it ran
};
CorrespondenceStage correspondenceStage(const Character& source, const WeldedSurface& sourceSurface, const TriMesh& target,
                                        const MarkerSet& markers, const TransferParams& params,
                                        const Progress& progress = {});

}  // namespace rt
