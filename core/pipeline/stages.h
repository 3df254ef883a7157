#pragma once
// The stages of a project and when their results are stale (Qt-free; the app's document keeps the stamps).
#include <array>

namespace rt {

struct Project;

/// The wizard's stages that compute or hold a result, in order (later stages depend on earlier ones).
enum class Stage { Load = 0, Candidates = 1, Markers = 2, Correspondence = 3, Transfer = 4, Count = 5 };
constexpr int kStageCount = static_cast<int>(Stage::Count);
using Serial = unsigned long long;  ///< a change counter: larger is later

/// When each stage's inputs last changed and what each result was computed on.
struct StageStamps {
    std::array<Serial, kStageCount> touched{};                               ///< last input change per stage
    Serial candidatesBasis = 0, correspondenceBasis = 0, transferBasis = 0;  ///< basis a result was computed on
    Serial candidatesStamp = 0, correspondenceStamp = 0, transferStamp = 0;  ///< when each result was applied
    Serial latest() const;                                                   ///< the largest serial in here
};

/// The stamps of a project just opened: the results it kept (candidates, correspondence) count as current.
StageStamps openedProjectStamps();

/// Which stages have a result (per Stage): both inputs loaded, candidates, markers, a correspondence, a rig.
using StageResults = std::array<bool, kStageCount>;
StageResults stageResults(const Project& project, bool inputsLoaded, bool transferred);

/// The basis a result of `stage` would be computed on now: the latest input change of it and the stages
/// before, and the results of earlier stages it uses.
Serial currentBasis(const StageStamps& stamps, const StageResults& results, Stage stage);
/// A result of `stage` exists but an input changed since it was computed.
bool isStale(const StageStamps& stamps, const StageResults& results, Stage stage);

}  // namespace rt
