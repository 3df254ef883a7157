#include "core/correspondence/correspondence.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>

#include "core/correspondence/closest_matches.h"
#include "core/correspondence/closest_point.h"
#include "core/correspondence/contact_weld.h"
#include "core/correspondence/embedding.h"
#include "core/correspondence/fairing.h"
#include "core/correspondence/fit_stage.h"
#include "core/correspondence/threads.h"
#include "core/error.h"
#include "core/markers/marker_spread.h"

namespace rt {
namespace {

constexpr const char* kInput = "<correspondence input>";

void validate(const TriMesh& m, const char* which) {
    // "<source>" / "<target>": the pipeline (nameInputFile) puts in the file's name.
    const std::string file = std::string("<") + which + ">";
    if (m.vertexCount() == 0 || m.faceCount() == 0)
        throw InputError(file, std::string(which) + " mesh has no triangles");
    if (!m.V.allFinite()) throw InputError(file, std::string(which) + " mesh has non-finite coordinates");
    if (m.F.minCoeff() < 0 || m.F.maxCoeff() >= m.vertexCount())
        throw InputError(file, std::string(which) + " mesh has face indices out of range");
}

// The preconditions of fitAndReadOff, checked before any work.
void checkInputs(const TriMesh& source, const TriMesh& target, const MarkerSet& markers, const CorrespondenceParams& params) {
    validate(source, "source");
    validate(target, "target");
    if (markers.size() < 3)
        throw InputError("<markers>", "at least 3 marker pairs are needed, got " + std::to_string(markers.size()));
    for (int i = 0; i < markers.size(); ++i) {
        const MarkerPair& p = markers.pairs[i];
        if (p.source < 0 || p.source >= source.vertexCount() || p.target < 0 || p.target >= target.vertexCount())
            throw InputError("<markers>", "marker pair " + std::to_string(i) + " refers to a vertex out of range");
    }
    if (params.fairingRounds < 1) throw InputError(kInput, "fairingRounds must be at least 1");
}


/// Runs `a` and `b` at the same time (two OpenMP sections; one after the other without threads) and
/// rethrows the first failure once both have ended (an exception must not leave a parallel region).
template <typename A, typename B>
void inParallel(A&& a, B&& b) {
    std::exception_ptr errors[2];
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
        try {
            a();
        } catch (...) {
            errors[0] = std::current_exception();
        }
#pragma omp section
        try {
            b();
        } catch (...) {
            errors[1] = std::current_exception();
        }
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// The vertices of `mesh` on a face of positive area, in order; more than `cap` (when `cap` >= 0) are cut to a
// random `cap` of them (std::mt19937 seeded with `seed`, kept in order).
std::vector<int> verticesOnFaces(const TriMesh& mesh, int cap, unsigned seed) {
    std::vector<int> samples;
    std::vector<char> onFace(mesh.vertexCount(), 0);
    const Eigen::VectorXd A = faceAreas(mesh);
    for (int f = 0; f < mesh.faceCount(); ++f)
        if (A[f] > 0)
            for (int k = 0; k < 3; ++k) onFace[mesh.F(f, k)] = 1;
    for (int v = 0; v < mesh.vertexCount(); ++v)
        if (onFace[v]) samples.push_back(v);
    if (cap >= 0 && static_cast<int>(samples.size()) > cap) {
        std::mt19937 rng(seed);
        std::shuffle(samples.begin(), samples.end(), rng);
        samples.resize(cap);
        std::sort(samples.begin(), samples.end());
    }
    return samples;
}

// Inconsistent markers: pairs that the similarity cannot explain and the fit could not close (at most the 5
// worst, by alignment residual) go to one warning.
void warnInconsistentMarkers(const MarkerSet& markers, CorrespondenceResult& result) {
    std::vector<int> order(markers.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return result.alignmentResidual[a] > result.alignmentResidual[b]; });
    std::vector<double> sorted = result.alignmentResidual;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::ostringstream worst;
    int listed = 0;
    for (int m : order) {
        const bool outlier = result.alignmentResidual[m] > std::max(4 * median, 0.08);
        const bool unresolved = result.markerResidual[m] > 0.02;
        if (!outlier && !unresolved) continue;
        if (listed == 5) break;
        const MarkerPair& p = markers.pairs[m];
        worst << (listed ? ", " : "") << "pair " << m << (p.name.empty() ? "" : " '" + p.name + "'")
              << " (aligned " << result.alignmentResidual[m] << ", fitted " << result.markerResidual[m] << ")";
        ++listed;
    }
    if (listed > 0)
        result.warnings.push_back("marker pairs look inconsistent (residuals in bbox-diagonal units), worst: " + worst.str());
}

}  // namespace

Eigen::Matrix4d markerSimilarity(const TriMesh& source, const TriMesh& target, const MarkerSet& markers) {
    const int n = markers.size();
    if (n < 3) throw InputError("<markers>", "at least 3 marker pairs are needed for the alignment, got " + std::to_string(n));
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    for (int i = 0; i < n; ++i) {
        const MarkerPair& p = markers.pairs[i];
        src.col(i) = p.source >= 0 && p.source < source.vertexCount() ? Eigen::Vector3d(source.V.row(p.source))
                                                                        : p.sourcePosition;
        dst.col(i) = p.target >= 0 && p.target < target.vertexCount() ? Eigen::Vector3d(target.V.row(p.target))
                                                                        : p.targetPosition;
    }
    // Nearly collinear markers leave the rotation about their line to noise (kMinMarkerSpread).
    for (const auto& [X, side, mesh] : {std::tuple<const Eigen::Matrix3Xd*, const char*, const TriMesh*>{&src, "source", &source},
                                        {&dst, "target", &target}}) {
        const std::string problem = markerSpreadProblem(*X, markers, side, requiredMarkerSpread(*mesh));
        if (!problem.empty()) throw InputError("<markers>", problem);
    }
    Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
    if (!T.allFinite()) throw SolverError("marker alignment failed (non-finite similarity)");
    return T;
}

namespace {

/// Step 4-5 and the marker check of one fit; `result` holds steps 1-3 (alignment, residuals) on entry.
void fitOne(const TriMesh& source, const TriMesh& target, const MarkerSet& markers, const CorrespondenceParams& params,
            const Embedding& emb, const std::vector<int>& samples, const std::vector<int>& targetSamples,
            const Eigen::MatrixX3d& Vs, const Eigen::MatrixX3d& VsFair, const Eigen::MatrixX3d& Vt,
            const FitTarget& faired, const FitTarget& orig, double diag, const Eigen::RowVector3d& centre,
            CorrespondenceResult& result, const Progress& fitP, const Progress& outP);

/// Steps 1-5 of computeCorrespondence on the given surfaces, one result per entry of `stiffnessEnds` (the
/// alignment, fairing, deformation model, samples and target trees are shared; the fits run in parallel).
std::vector<CorrespondenceResult> fitAndReadOff(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                                const CorrespondenceParams& params, const std::vector<double>& stiffnessEnds,
                                                const Progress& progress) {
    checkInputs(source, target, markers, params);
    CorrespondenceResult result;

    // 1. Similarity alignment; everything below runs in target space scaled to unit diagonal.
    progress.update(0.0, "alignment");
    result.alignment = markerSimilarity(source, target, markers);
    const double diag = boundingBoxDiagonal(target.V);
    if (!(diag > 0)) throw InputError("<target>", "target mesh has zero extent");
    const Eigen::RowVector3d centre = 0.5 * (target.V.colwise().maxCoeff() + target.V.colwise().minCoeff());
    const Eigen::Matrix3d R = result.alignment.topLeftCorner<3, 3>();
    const Eigen::RowVector3d tr = result.alignment.topRightCorner<3, 1>().transpose();
    const Eigen::MatrixX3d Vs = (((source.V * R.transpose()).rowwise() + tr).rowwise() - centre) / diag;
    const Eigen::MatrixX3d Vt = (target.V.rowwise() - centre) / diag;
    for (const MarkerPair& p : markers.pairs)
        result.alignmentResidual.push_back((Vs.row(p.source) - Vt.row(p.target)).norm());
    progress.update(0.03, "alignment");

    // 2. Fair both meshes into smooth shapes that agree at the markers (their midpoints).
    const Progress fairP = progress.sub(0.03, 0.15);
    fairP.update(0.0, "fairing");
    std::vector<int> srcMarker, tgtMarker;
    std::vector<Eigen::Vector3d> common;
    for (const MarkerPair& p : markers.pairs) {
        srcMarker.push_back(p.source);
        tgtMarker.push_back(p.target);
        common.push_back(0.5 * (Vs.row(p.source) + Vt.row(p.target)).transpose());
    }
    // Both meshes at once (independent solves); a failure is rethrown after both ended.
    Eigen::MatrixX3d VsFair, VtFair;
    inParallel([&] { VsFair = fairMesh(Vs, source.F, srcMarker, common, params.fairingLength); },
               [&] { VtFair = fairMesh(Vt, target.F, tgtMarker, common, params.fairingLength); });
    fairP.update(1.0, "fairing");

    // 3. Deformation model and data samples of the source.
    const Progress fitP = progress.sub(0.15, 0.85);
    fitP.update(0.0, "fitting");
    const Embedding emb = buildEmbedding(TriMesh{Vs, source.F}, params.maxNodes, params.reducedNodes, Progress());
    result.nodes = emb.nodes;
    const std::vector<int> samples = verticesOnFaces(source, params.maxSamples > 0 ? params.maxSamples : -1, 7);
    const std::vector<int> targetSamples = verticesOnFaces(target, std::max(0, params.coverageSamples), 11);

    // 4. Fit the faired source onto the faired target, then bring the detail back: each source vertex
    //    moves to the same face/barycentrics on the original target, and a finishing stage fits there.
    FitTarget faired, orig;
    inParallel([&] { faired = makeTarget(VtFair, target.F, markers); }, [&] { orig = makeTarget(Vt, target.F, markers); });
    const int fits = static_cast<int>(stiffnessEnds.size());
    std::vector<CorrespondenceResult> results(fits, result);
    std::vector<std::exception_ptr> errors(fits);
    // One fit per thread when there are several (their inner loops then run on that thread alone); the
    // first reports progress, the others only watch for cancellation.
#pragma omp parallel for schedule(static, 1) if (fits > 1)
    for (int k = 0; k < fits; ++k) {
        try {
            CorrespondenceParams pk = params;
            pk.stiffnessEnd = stiffnessEnds[k];
            const Progress p = k == 0 ? progress : progress.cancelOnly();
            fitOne(source, target, markers, pk, emb, samples, targetSamples, Vs, VsFair, Vt, faired, orig, diag, centre,
                   results[k], p.sub(0.15, 0.85), p.sub(0.85, 1.0));
        } catch (...) {
            errors[k] = std::current_exception();
        }
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return results;
}

void fitOne(const TriMesh& source, const TriMesh& target, const MarkerSet& markers, const CorrespondenceParams& params,
            const Embedding& emb, const std::vector<int>& samples, const std::vector<int>& targetSamples,
            const Eigen::MatrixX3d& Vs, const Eigen::MatrixX3d& VsFair, const Eigen::MatrixX3d& Vt,
            const FitTarget& faired, const FitTarget& orig, double diag, const Eigen::RowVector3d& centre,
            CorrespondenceResult& result, const Progress& fitP, const Progress& outP) {
    const int roundsA = std::max(1, (2 * params.fairingRounds) / 3);
    const int roundsB = std::max(1, params.fairingRounds - roundsA);
    result.rounds = roundsA + roundsB;
    StageSettings sa;
    sa.rounds = roundsA;
    sa.stiffnessStart = params.stiffnessStart;
    sa.stiffnessEnd = params.stiffnessEnd;
    Eigen::VectorXd U = Eigen::VectorXd::Zero(3 * emb.nodes);
    runStage(VsFair, source.F, emb, samples, targetSamples, faired, markers, params, sa, U, result.warnings, fitP.sub(0.0, 0.6));
    // Bring the detail back: the smooth deformation found between the faired shapes is applied to
    // the original source (same node displacements) and refined against the original target.
    fitP.update(0.6, "fitting");
    StageSettings sb;
    sb.rounds = roundsB;
    sb.stiffnessStart = std::min(params.stiffnessStart, 10 * params.stiffnessEnd);
    sb.stiffnessEnd = params.stiffnessEnd;
    result.finalEnergy =
        runStage(Vs, source.F, emb, samples, targetSamples, orig, markers, params, sb, U, result.warnings, fitP.sub(0.6, 1.0));
    const Eigen::MatrixX3d Y = deformed(Vs, emb, U);

    // 5. Read off the correspondence.
    outP.update(0.0, "correspondence");
    result.fittedSource.resize(Y.rows());
    result.sourceOnTarget.resize(Y.rows());
    const std::vector<ClosestPointTree::Hit> onTarget = orig.tree.closestAll(Y);
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
        result.fittedSource[i] = Y.row(i).transpose() * diag + centre.transpose();
        result.sourceOnTarget[i] = onTarget[i].position * diag + centre.transpose();
    }
    outP.update(0.3, "correspondence");
    for (int m = 0; m < markers.size(); ++m)
        result.markerResidual.push_back((Y.row(markers.pairs[m].source) - Vt.row(markers.pairs[m].target)).norm());
    ClosestPointTree fitted;
    fitted.build(TriMesh{Y, source.F});
    outP.update(0.5, "correspondence");
    result.targetToSource.resize(target.vertexCount());
    result.targetResidual.resize(target.vertexCount());
    // At a contact of two source parts the fitted copies of their coincident vertices are equally close:
    // the tie goes to the part whose normal (then whose part) agrees with the target vertex's.
    const TriMesh fittedMesh{Y, source.F};
    const std::vector<ClosestPointTree::Hit> hits = closestMatches(fitted, fittedMesh, TriMesh{Vt, target.F});
    for (int v = 0; v < target.vertexCount(); ++v) {
        result.targetToSource[v] = hits[v].point;
        result.targetResidual[v] = std::sqrt(hits[v].squaredDistance);
    }
    outP.update(1.0, "correspondence");
    warnInconsistentMarkers(markers, result);
}

}  // namespace

std::vector<CorrespondenceResult> computeCorrespondences(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                                         const CorrespondenceParams& params,
                                                         const std::vector<double>& stiffnessEnds, const Progress& progress) {
    if (stiffnessEnds.empty()) return {};
    useIdleCores();
    // Touching parts (kept apart by the weld for their weights) are one shape to the fit: fairing and fitting
    // run on the surfaces joined across their contacts, so a flap lying on a tunic is faired and fitted as
    // attached (as before parts were kept apart). The matches are then read off per part.
    const ContactWeld js = weldContacts(source), jt = weldContacts(target);
    if (!js.changed && !jt.changed) return fitAndReadOff(source, target, markers, params, stiffnessEnds, progress);
    MarkerSet joined = markers;
    for (MarkerPair& p : joined.pairs) {
        p.source = p.source >= 0 && p.source < source.vertexCount() ? js.joined[p.source] : -1;
        p.target = p.target >= 0 && p.target < target.vertexCount() ? jt.joined[p.target] : -1;
    }
    std::vector<CorrespondenceResult> results = fitAndReadOff(js.mesh, jt.mesh, joined, params, stiffnessEnds, progress);
    const double diag = boundingBoxDiagonal(target.V);
    for (CorrespondenceResult& r : results) {
        std::vector<Eigen::Vector3d> fitted(source.vertexCount()), onTarget(source.vertexCount());
        TriMesh fittedSource{Eigen::MatrixX3d(source.vertexCount(), 3), source.F};
        for (int v = 0; v < source.vertexCount(); ++v) {
            fitted[v] = r.fittedSource[js.joined[v]];
            onTarget[v] = r.sourceOnTarget[js.joined[v]];
            fittedSource.V.row(v) = fitted[v].transpose();
        }
        r.fittedSource = std::move(fitted);
        r.sourceOnTarget = std::move(onTarget);
        // Each target vertex on the fitted source as given: at a contact the tie goes to the part whose normal
        // (then whose part) agrees with the target vertex's own.
        ClosestPointTree tree;
        tree.build(fittedSource);
        const std::vector<ClosestPointTree::Hit> hits = closestMatches(tree, fittedSource, target);
        r.targetToSource.assign(target.vertexCount(), SurfacePoint{});
        r.targetResidual.assign(target.vertexCount(), 0.0);
        for (int v = 0; v < target.vertexCount(); ++v) {
            r.targetToSource[v] = hits[v].point;
            r.targetResidual[v] = std::sqrt(hits[v].squaredDistance) / diag;
        }
    }
    return results;
}

CorrespondenceResult computeCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                           const CorrespondenceParams& params, const Progress& progress) {
    return computeCorrespondences(source, target, markers, params, {params.stiffnessEnd}, progress).front();
}

}  // namespace rt
