#include "core/pipeline/stages.h"

#include <algorithm>

#include "core/project/project.h"

namespace rt {

Serial StageStamps::latest() const {
    Serial s = *std::max_element(touched.begin(), touched.end());
    return std::max({s, candidatesStamp, correspondenceStamp, transferStamp});
}

StageStamps openedProjectStamps() {
    StageStamps s;
    s.candidatesStamp = s.candidatesBasis = 1;
    s.correspondenceStamp = s.correspondenceBasis = 2;
    return s;
}

StageResults stageResults(const Project& project, bool inputsLoaded, bool transferred) {
    return {inputsLoaded, project.sourceCandidates && !project.sourceCandidates->heads.empty(), project.markers.size() > 0, project.hasCorrespondence(),
            transferred};
}

Serial currentBasis(const StageStamps& stamps, const StageResults& results, Stage stage) {
    Serial b = 0;
    for (int i = 0; i <= static_cast<int>(stage) && i < kStageCount; ++i) b = std::max(b, stamps.touched[i]);
    if (stage > Stage::Candidates && results[static_cast<int>(Stage::Candidates)]) b = std::max(b, stamps.candidatesStamp);
    if (stage > Stage::Correspondence && results[static_cast<int>(Stage::Correspondence)])
        b = std::max(b, stamps.correspondenceStamp);
    return b;
}

bool isStale(const StageStamps& stamps, const StageResults& results, Stage stage) {
    if (stage < Stage::Load || stage >= Stage::Count || !results[static_cast<int>(stage)]) return false;
    switch (stage) {
        case Stage::Candidates: return currentBasis(stamps, results, stage) > stamps.candidatesBasis;
        case Stage::Correspondence: return currentBasis(stamps, results, stage) > stamps.correspondenceBasis;
        case Stage::Transfer: return currentBasis(stamps, results, stage) > stamps.transferBasis;
        default: return false;
    }
}

}  // namespace rt
