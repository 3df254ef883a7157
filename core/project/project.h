#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/markers/candidates.h"
#include "core/markers/marker_set.h"
#include "core/rig/joint_placement.h"

namespace rt {

/// Export step settings.
struct ExportSettings {
    std::string format = "glb";  ///< glb, gltf, dae, fbx
    int maxInfluences = 4;
    std::string path;            ///< absolute in memory, relative to the project file on disk
};

/// Transfer step settings (step 5). Defaults are TransferParams' (core/pipeline/transfer_pipeline.h; a test
/// keeps them equal).
struct TransferSettings {
    double maxDistance = 0.01;     ///< a match is trusted within this × the target's bbox diagonal ...
    double maxNormalAngle = 45.0;  ///< ... and this normal angle (degrees); others are inpainted
    int smoothingIterations = 8;   ///< averaging passes over the inpainted weights
    double skinStiffness = 1e-4;   ///< final stiffness of the skin's own fit (0: the skeleton's fit)
    double markerPull = 1.0;       ///< how far markers move joints whose geometry is untrusted (0..1; 0: off)
    bool poseFit = true;           ///< pose the source by its own skeleton onto the target first (TransferParams::prefit)

    bool operator==(const TransferSettings& o) const {
        return maxDistance == o.maxDistance && maxNormalAngle == o.maxNormalAngle &&
               smoothingIterations == o.smoothingIterations && skinStiffness == o.skinStiffness &&
               markerPull == o.markerPull && poseFit == o.poseFit;
    }
};

/// Step 6's weight touch-up of one target vertex (welded index): its weights by joint name, replacing the
/// transfer's wherever the rig is made again.
struct WeightEdit {
    int vertex = -1;
    std::vector<std::pair<std::string, double>> weights;
};

/// Everything a `.rtproj` file holds: inputs, user choices and cached stage results.
/// Paths are absolute in memory; saveProject writes them relative to the project file.
struct Project {
    static constexpr int kFormatVersion = 1;

    std::string sourcePath;
    std::string targetPath;
    CandidateParams candidateParams;
    CorrespondenceParams correspondenceParams;
    std::string correspondenceMethod = "fitted";  ///< "fitted" (computeCorrespondence) or "closest" (baseline)
    TransferSettings transferSettings;
    /// Step 5: joints the user placed by hand (bind positions), applied after every transfer.
    std::vector<JointPlacement> jointPlacements;
    std::vector<WeightEdit> weightEdits;  ///< step 6: touched-up vertices (welded target indices)
    ExportSettings exportSettings;
    MarkerSet markers;
    int wizardStep = 0;  ///< 0-based step the user was on

    // Cached results. Index spaces: welded surfaces of source/target.
    /// Step 2's candidates of each side, shared and immutable like the correspondence; null: not computed.
    std::shared_ptr<const CandidateResult> sourceCandidates, targetCandidates;
    /// Step 4's result, shared and immutable (an undo step copies the pointer, not the matches); null: not
    /// computed. Its own markerResidual is as computed; the pairs' current ones are `markerResidual`.
    std::shared_ptr<const CorrespondenceResult> correspondence;
    /// Per marker pair: its residual after step 4 (bbox-diagonal units; NaN where the pair changed since).
    /// Saved as the correspondence's markerResidual.
    std::vector<double> markerResidual;

    bool hasCorrespondence() const { return correspondence != nullptr; }
    /// Sets step 4's result (and the pairs' residuals from it), or clears both (null).
    void setCorrespondence(std::shared_ptr<const CorrespondenceResult> result);
};

/// Writes `project` as versioned JSON, atomically (temporary file in the same folder, then rename).
/// \throws InputError when the location is not writable.
void saveProject(const Project& project, const std::string& path);
/// Reads a `.rtproj`; input paths come back absolute (resolved against the project's folder).
/// \throws InputError naming the file and the problem (missing, not JSON, newer version, bad field).
Project loadProject(const std::string& path);
/// Input files of `project` that do not exist (source first, then target).
std::vector<std::string> missingInputs(const Project& project);
/// The `jointPlacements` array of project files and CLI job lists, given as JSON text:
/// `[{"joint": NAME, "position": [x, y, z]}, ...]`. \throws InputError("<input>", problem).
std::vector<JointPlacement> jointPlacementsFromJson(const std::string& text);

}  // namespace rt
