#include "core/pipeline/project_stages.h"

#include <algorithm>

#include "core/correspondence/rigid_fit.h"
#include "core/mesh/skinning.h"

namespace rt {

CorrespondenceMethod correspondenceMethodOf(const Project& project, bool fittedAvailable) {
    return fittedAvailable && project.correspondenceMethod == "fitted" ? CorrespondenceMethod::Fitted
                                                                       : CorrespondenceMethod::ClosestPoint;
}

std::string correspondenceMethodName(CorrespondenceMethod method) {
    return method == CorrespondenceMethod::Fitted ? "fitted" : "closest";
}

TransferParams transferParamsOf(const TransferSettings& ts, CorrespondenceMethod method) {
    TransferParams params;
    params.correspondence = method;
    params.prefit.enabled = ts.poseFit;
    params.skin.maxDistance = ts.maxDistance;
    params.skin.maxNormalAngle = ts.maxNormalAngle;
    params.skin.smoothingIterations = ts.smoothingIterations;
    params.skinStiffnessEnd = ts.skinStiffness;
    params.skeleton.markerPull = ts.markerPull;
    return params;
}

TransferParams transferParamsOf(const Project& project, bool fittedAvailable) {
    TransferParams params = transferParamsOf(project.transferSettings, correspondenceMethodOf(project, fittedAvailable));
    params.fitting = project.correspondenceParams;
    params.jointPlacements = project.jointPlacements;
    return params;
}

TransferParams transferStageParams(const Project& project, bool correspondenceStale, bool fittedAvailable) {
    TransferParams params = transferParamsOf(project, fittedAvailable);
    params.givenCorrespondence = reusableCorrespondence(project, correspondenceStale);
    return params;
}

ExportOptions exportOptionsOf(const Project& project) {
    ExportOptions options;
    options.maxInfluences = project.exportSettings.maxInfluences;
    return options;
}

std::pair<CandidateParams, CandidateParams> candidateParamsOf(const Project& project) {
    CandidateParams source = project.candidateParams;
    const CandidateParams target = project.candidateParams;
    source.count = 2 * target.count;
    return {source, target};
}

std::optional<CorrespondenceResult> reusableCorrespondence(const Project& project, bool stale) {
    if (!project.correspondence || stale) return std::nullopt;
    return *project.correspondence;
}

namespace {

/// Candidates fit a surface of `n` vertices (-1: none loaded, so only no candidates fit).
bool candidatesFit(const std::shared_ptr<const CandidateResult>& cached, int n) {
    if (!cached) return true;
    const CandidateResult& c = *cached;
    if (n < 0) return c.heads.empty();
    for (int h : c.heads)
        if (h < 0 || h >= n) return false;
    return c.clusterOf.empty() || static_cast<int>(c.clusterOf.size()) == n;
}

}  // namespace

DroppedResults dropUnfitResults(Project& project, int sourceVertices, int targetVertices) {
    DroppedResults dropped;
    if (!candidatesFit(project.sourceCandidates, sourceVertices) || !candidatesFit(project.targetCandidates, targetVertices)) {
        project.sourceCandidates = nullptr;
        project.targetCandidates = nullptr;
        dropped.candidates = true;
    }
    if (project.correspondence &&
        (targetVertices < 0 || static_cast<int>(project.correspondence->targetToSource.size()) != targetVertices)) {
        project.setCorrespondence(nullptr);
        dropped.correspondence = true;
    }
    return dropped;
}

void fillMarkerResiduals(CorrespondenceResult& r, const TriMesh& src, const TriMesh& tgt, const MarkerSet& markers) {
    if (!r.markerResidual.empty()) return;
    const double diag = std::max(1e-12, boundingBoxDiagonal(tgt.V));
    for (const auto& m : markers.pairs) {
        const Eigen::Vector4d x = r.alignment * src.V.row(m.source).transpose().homogeneous();
        r.markerResidual.push_back((x.head<3>() - tgt.V.row(m.target).transpose()).norm() / diag);
    }
}

CorrespondenceStage correspondenceStage(const Character& source, const WeldedSurface& sourceSurface, const TriMesh& target,
                                        const MarkerSet& markers, const TransferParams& params, const Progress& progress) {
    CorrespondenceStage out;
    const bool fitted = params.correspondence == CorrespondenceMethod::Fitted;
    const TriMesh* src = &sourceSurface.mesh;
    PreparedSource prepared;
    if (fitted && source.isRigged()) {  // the baseline never poses the source
        progress.update(0.0, "pose fit");
        prepared = prepareSource(source, sourceSurface, weldedWeights(source, sourceSurface), target, markers, params,
                                 progress.sub(0.0, 0.1));
        src = &prepared.surface.mesh;
        out.poseFitRan = true;
        out.prefit = prepared.prefit;
    }
    const Progress rest = progress.sub(out.poseFitRan ? 0.1 : 0.0, 1.0);
    if (fitted) {
        out.result = computeCorrespondence(*src, target, markers, params.fitting, rest);
    } else {
        rest.update(0.05, "closest points");
        out.result = closestPointCorrespondence(*src, target, markers);
    }
    fillMarkerResiduals(out.result, *src, target, markers);
    if (out.poseFitRan && prepared.prefit.posed) out.posedSource = std::make_shared<const Character>(std::move(prepared.character));
    progress.update(1.0, "done");
    return out;
}

}  // namespace rt
