#include "core/pipeline/transfer_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <new>

#include "core/correspondence/rigid_fit.h"
#include "core/correspondence/threads.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/markers/marker_spread.h"
#include "core/mesh/skinning.h"
#include "core/pipeline/input_checks.h"
#include "core/pipeline/result_check.h"
#include "core/rig/part_weights.h"
#include "core/rig/animation_transfer.h"
#include "core/rig/nearest_copy.h"
#include "core/rig/skeleton_mirror.h"

namespace rt {

namespace {

class StageClock {
public:
    explicit StageClock(std::vector<StageTiming>& out) : m_out(out) {}
    void done(const std::string& stage) {
        const auto now = std::chrono::steady_clock::now();
        m_out.push_back({stage, std::chrono::duration<double>(now - m_last).count()});
        m_last = now;
    }

private:
    std::vector<StageTiming>& m_out;
    std::chrono::steady_clock::time_point m_last = std::chrono::steady_clock::now();
};

/// The nearest-copy baseline as a TransferResult (every copied vertex counts as matched).
TransferResult nearestCopyResult(const Character& source, const Character& target, const MarkerSet& markers,
                                 const Progress& progress) {
    TransferResult out;
    StageClock clock(out.timings);
    progress.update(0.0, "nearest copy");
    NearestCopyResult r = nearestCopyTransfer(source, target, markers);
    out.character = std::move(r.character);
    out.targetSurface = weldSurface(target);
    out.correspondence.alignment = r.alignment;
    out.matchedVertices = r.copiedVertices;
    out.reliability.assign(out.targetSurface.mesh.vertexCount(), 1.0);
    clock.done("nearest copy");
    progress.update(1.0, "done");
    return out;
}

}  // namespace

double TransferResult::totalSeconds() const {
    double s = 0;
    for (const auto& t : timings) s += t.seconds;
    return s;
}

bool posesSource(const TransferParams& params) {
    return params.prefit.enabled && !params.baseline && params.correspondence != CorrespondenceMethod::ClosestPoint;
}

PreparedSource prepareSource(const Character& source, const WeldedSurface& sourceSurface,
                             const std::vector<std::vector<Influence>>& sourceWeights, const TriMesh& target,
                             const MarkerSet& markers, const TransferParams& params, const Progress& progress,
                             const ClosestPointTree* targetTree) {
    PreparedSource out;
    out.surface = sourceSurface;
    if (!posesSource(params)) {
        out.character = source;
        return out;
    }
    const ArticulatedPrefitResult first =
        fitArticulatedPose(source.skeleton, sourceSurface.mesh, sourceWeights, target, markers, params.prefit, progress.sub(0.0, 0.7),
                           targetTree);
    PosedFit posed{first.posed ? poseCharacterBind(source, first.motion, first.skinning) : source, sourceSurface, first};
    if (first.posed) takePosedPositions(posed.surface, posed.character);
    if (params.unmarkedLimbs.enabled) {
        ClosestPointTree own;
        if (!targetTree) own.build(target);
        const auto turned = searchUnmarkedLimbs(posed, source.skeleton, sourceWeights, target, targetTree ? *targetTree : own,
                                                markers, params.prefit, params.unmarkedLimbs, progress.sub(0.7, 1.0));
        if (!turned.empty()) {
            std::string line = "the limb search turned the joints no marker reaches, or whose pairs the first fit left far off, first (degrees):";
            for (const auto& [name, degrees] : turned) line += " " + name + " " + std::to_string(std::lround(degrees));
            posed.fit.warnings.push_back(line);
        }
    }
    out.prefit = posed.fit;
    if (!out.prefit.posed) {
        out.character = source;
        return out;
    }
    out.character = std::move(posed.character);
    out.surface = std::move(posed.surface);
    return out;
}

namespace {

void checkMarkerIndices(const MarkerSet& markers, const TriMesh& src, const TriMesh& dst) {
    for (const MarkerPair& p : markers.pairs)
        if (p.source >= src.vertexCount() || p.target >= dst.vertexCount())
            throw InputError("<markers>", "a marker index lies outside the welded surfaces");
}

void checkTransferInputs(const Character& source, const Character& target, const MarkerSet& markers,
                         const std::string& srcName, const std::string& dstName) {
    if (!source.isRigged()) throw InputError(srcName, "the source is not rigged (no skeleton or no skin weights)");
    if (target.vertexCount() == 0 || target.faceCount() == 0) throw InputError(dstName, "the target has no triangles");
    if (markers.size() < 3) throw InputError("<markers>", "at least 3 marker pairs are needed");
}

/// The first correspondence into `out.correspondence` (closest points, the given one, or the fit) and the
/// skin's second, tighter fit when it is computed (docs/quality.md): the skeleton wants the smooth map, the
/// skin the one that follows the surface more closely. Both fits at once when both are computed (shared
/// preparation, one thread each).
std::optional<CorrespondenceResult> fitCorrespondences(const TriMesh& src, const TriMesh& dst, const MarkerSet& markers,
                                                       const TransferParams& params, bool closest, TransferResult& out,
                                                       const Progress& progress) {
    const bool skinFitted = !closest && !params.closestPointForSkin && params.skinStiffnessEnd > 0 &&
                            params.skinStiffnessEnd != params.fitting.stiffnessEnd;
    if (closest) out.correspondence = closestPointCorrespondence(src, dst, markers);
    else if (params.givenCorrespondence) {
        const CorrespondenceResult& g = *params.givenCorrespondence;
        bool fits = static_cast<int>(g.targetToSource.size()) == dst.vertexCount() &&
                    static_cast<int>(g.targetResidual.size()) == dst.vertexCount() &&
                    (g.sourceOnTarget.empty() || static_cast<int>(g.sourceOnTarget.size()) == src.vertexCount());
        for (const SurfacePoint& p : g.targetToSource) fits = fits && p.face < src.faceCount();
        if (!fits)
            throw InputError("<correspondence>", "was computed for other meshes (" + std::to_string(g.targetToSource.size()) +
                                                     " target vertices; the target has " + std::to_string(dst.vertexCount()) + ")");
        out.correspondence = g;
    }
    std::optional<CorrespondenceResult> skinFit;
    if (!closest && !params.givenCorrespondence) {
        std::vector<double> ends{params.fitting.stiffnessEnd};
        if (skinFitted) ends.push_back(params.skinStiffnessEnd);
        std::vector<CorrespondenceResult> fits = computeCorrespondences(src, dst, markers, params.fitting, ends, progress.sub(0.02, 0.7));
        out.correspondence = std::move(fits[0]);
        if (skinFitted) skinFit = std::move(fits[1]);
    } else if (skinFitted) {
        CorrespondenceParams fp = params.fitting;
        fp.stiffnessEnd = params.skinStiffnessEnd;
        skinFit = computeCorrespondence(src, dst, markers, fp, progress.sub(0.45, 0.7));
    }
    if (skinFit)
        for (const auto& w : skinFit->warnings) out.warnings.push_back("correspondence (skin): " + w);
    for (const auto& w : out.correspondence.warnings) out.warnings.push_back("correspondence: " + w);
    return skinFit;
}

/// Where the shapes already agree, plain closest points after `alignment` (ICP-refined) are the most exact
/// matches (no marker-placement bias): `fitted` with them where they pass the trust test, and (unless
/// `closest`, the closest-point method) only where they agree with the fitted map.
CorrespondenceResult closestWhereTrusted(const CorrespondenceResult& fitted, const Eigen::Matrix4d& alignment, const TriMesh& src,
                                         const TriMesh& dst, const TransferParams& params, bool closest,
                                         const ClosestPointTree& targetTree) {
    CorrespondenceResult c = fitted;
    const CorrespondenceResult cp = closestPointCorrespondence(src, dst, alignment, &targetTree);
    SkinTransferParams strict = params.skin;
    strict.maxDistance *= params.closestPointTrust;
    strict.maxNormalAngle *= params.closestPointTrust;
    const std::vector<double> cpTrust = matchReliability(src, dst, cp, strict);
    if (!closest) {
        // ... and only where they agree with the fitted map: a closest point that slid along a limb
        // of other proportions (a longer thigh) is near the surface but far from the fitted match.
        const double agree = params.closestPointAgreement * boundingBoxDiagonal(src.V);
        for (int t = 0; t < dst.vertexCount(); ++t)
            if (cpTrust[t] > 0 && (!fitted.targetToSource[t].isValid() ||
                                   (evaluate(src, cp.targetToSource[t]) - evaluate(src, fitted.targetToSource[t])).norm() <= agree)) {
                c.targetToSource[t] = cp.targetToSource[t];
                c.targetResidual[t] = cp.targetResidual[t];
            }
    } else {
        c = cp;
    }
    c.alignment = alignment;
    return c;
}

/// The skeleton's matches when they differ from the skin's (`out.correspondence`).
struct SkeletonMatches {
    CorrespondenceResult matches;
    bool separate = false;
};

/// The skeleton fits on closest points where trusted (after the first refinement); the weights keep the
/// fitted matches (closest points slide along limbs whose proportions differ and copy the wrong body's
/// paint where the shapes differ), except where the tight alignment finds exactly coinciding bodies.
SkeletonMatches refineWhereTrusted(const TriMesh& src, const TriMesh& dst, const TransferParams& params, bool closest,
                                   std::optional<CorrespondenceResult> skinFit, const std::string& dstName,
                                   ClosestPointTree& targetTree, TransferResult& out) {
    SkeletonMatches sk;
    if (targetTree.isEmpty()) targetTree.build(dst);
    if (targetTree.isEmpty()) throw InputError(dstName, "the target has no non-degenerate triangle");
    const Eigen::Matrix4d refined = refineAlignment(src, dst, out.correspondence.alignment, {}, &targetTree);
    bool tightTaken = false;
    Eigen::Matrix4d tight = refined;
    if (params.tightAlignment.rounds > 0) {
        tight = refineAlignment(src, dst, refined, params.tightAlignment, &targetTree);
        const int samples = params.tightAlignment.maxTargetSamples;
        const double before = surfaceOverlap(src, dst, refined, params.tightOverlapTolerance, samples, &targetTree);
        const double after = surfaceOverlap(src, dst, tight, params.tightOverlapTolerance, samples, &targetTree);
        tightTaken = after >= params.tightMinOverlap && after - before >= params.tightMinOverlapGain;
    }
    sk.matches = closestWhereTrusted(out.correspondence, tightTaken && !params.tightForSkinOnly ? tight : refined, src, dst,
                                     params, closest, targetTree);
    sk.separate = true;
    if (skinFit) out.correspondence = std::move(*skinFit);
    if (tightTaken) {
        out.correspondence = closestWhereTrusted(out.correspondence, tight, src, dst, params, closest, targetTree);
    } else if (params.closestPointForSkin || closest) {
        out.correspondence = sk.matches;
        sk.separate = false;
    } else {
        out.correspondence.alignment = refined;
    }
    return sk;
}

/// The skeleton fitted through its matches; its warnings, leg-length ratio, joints from geometry and the
/// joints the markers slid go into `out`.
/// `rest`: the source's rig as it came (its joint pairs; symmetricSkeleton).
SkeletonTransferResult skeletonStage(const Skeleton& sourceSkeleton, const Skeleton& rest, const TriMesh& src,
                                     const std::vector<std::vector<Influence>>& srcWeights, const TriMesh& dst,
                                     const ClosestPointTree& targetTree, const CorrespondenceResult& matches,
                                     const std::vector<double>& reliability, const TransferParams& params,
                                     const ArticulatedPrefitResult& prefit, const MarkerSet& markers, TransferResult& out) {
    SkeletonTransferParams skeletonParams = params.skeleton;
    if (params.settleFramesByPoseFit) skeletonParams.settledFrames = prefit.frameTrusted;
    SkeletonMirror mirror;
    if (params.symmetricSkeleton && !params.baseline && !targetTree.isEmpty())
        mirror = findSkeletonMirror(rest, srcWeights, src, dst, targetTree, matches, reliability);
    SkeletonTransferResult sk = transferSkeleton(sourceSkeleton, src, srcWeights, dst, matches, reliability, skeletonParams,
                                                 &markers, mirror.isEmpty() ? nullptr : &mirror, params.symmetricSkeletonZone);
    for (const auto& w : sk.warnings) out.warnings.push_back("skeleton: " + w);
    out.legLengthRatio = sk.legLengthRatio;
    out.jointsFromGeometry = static_cast<int>(std::count(sk.placedFromGeometry.begin(), sk.placedFromGeometry.end(), true));
    const double noticeable = 1e-3 * boundingBoxDiagonal(dst.V);
    for (int j = 0; j < static_cast<int>(sk.markerSlide.size()); ++j)
        if (std::abs(sk.markerSlide[j]) > noticeable) out.markerSlides.emplace_back(sourceSkeleton.joints[j].name, sk.markerSlide[j]);
    std::sort(out.markerSlides.begin(), out.markerSlides.end(),
              [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
    return sk;
}

/// The weights read off `out.correspondence`, untrusted vertices inpainted (mirrored on a symmetric target).
/// `src`: the source posed onto the target; `rest` / `restSkeleton`: as it came (same topology), which the questions of the rig's own symmetry are asked of: a pose fit that turned one arm a
/// little further than the other leaves the rig as symmetric as it was.
SkinTransferResult skinStage(const TriMesh& src, const std::vector<std::vector<Influence>>& srcWeights, const TriMesh& dst,
                             const TriMesh& rest, const Skeleton& restSkeleton,
                             const Skeleton& targetSkeleton, const SkinTransferParams& skinParams, const TransferParams& params,
                             const ClosestPointTree& targetTree, TransferResult& out, const Progress& progress) {
    // The source's plane: are its weights there symmetric (then the target's trusted plane vertices get
    // symmetric weights too)?
    const bool symmetricPlane = params.mirrorWeights && skinParams.inpaint && params.planeAsymmetry > 0 &&
                                hasSymmetricPlaneWeights(rest, srcWeights, restSkeleton, params.planeAsymmetry);
    // Mirrors are needed for the vertices the skin inpaints (untrusted ones), and with a symmetric plane for
    // the trusted ones on it.
    std::vector<int> mirrored;
    for (int t = 0; t < dst.vertexCount(); ++t)
        if (out.reliability[t] <= 0 || symmetricPlane) mirrored.push_back(t);
    const bool mirrors = params.mirrorWeights && skinParams.inpaint && !mirrored.empty();
    const ClosestPointTree* tree = targetTree.isEmpty() ? nullptr : &targetTree;  // transferWelded builds it
    WeightSymmetry symmetry =
        mirrors ? findWeightSymmetry(dst, targetSkeleton, 0.005, 0.9, tree, &mirrored, &restSkeleton) : WeightSymmetry{};
    if (symmetricPlane) addSymmetricPlane(rest, restSkeleton, dst, targetSkeleton, out.correspondence, symmetry, tree);
    SkinTransferResult skin = transferSkin(src, srcWeights, dst, out.correspondence, skinParams, progress, &symmetry, &targetSkeleton);
    for (const auto& w : skin.warnings) out.warnings.push_back("skin: " + w);
    // Fewer influences than the source uses change how it deforms: said, not silent.
    size_t used = 0;
    for (const auto& w : srcWeights) used = std::max(used, w.size());
    if (used > static_cast<size_t>(skinParams.maxInfluences))
        out.warnings.push_back("skin: the source uses up to " + std::to_string(used) + " joint influences per vertex; " +
                               std::to_string(skinParams.maxInfluences) +
                               " are kept (more with --max-influences, up to 8: glTF readers commonly expect 4)");
    out.matchedVertices = skin.matched;
    out.inpaintedVertices = skin.inpainted;
    out.unreachedVertices = skin.unreached;
    return skin;
}

/// Trust for the skeleton fit: the skin's test at params.skeletonMaxDistance (the baseline trusts every match).
std::vector<double> skeletonReliability(const TriMesh& src, const TriMesh& dst, const CorrespondenceResult& matches,
                                        const SkinTransferParams& skinParams, const TransferParams& params,
                                        const std::vector<double>& skinReliability) {
    if (!skinParams.inpaint) return skinReliability;
    SkinTransferParams trust = skinParams;
    trust.maxDistance = params.skeletonMaxDistance;
    return matchReliability(src, dst, matches, trust);
}

/// transferRig with the surfaces welded already (runTransferJob welds them for the markers; nullptr: weld here).
TransferResult transferWelded(const Character& originalSource, const Character& target, const MarkerSet& markers,
                              const TransferParams& params, const Progress& progress,
                              const WeldedSurface* sourceWeld, const WeldedSurface* targetWeld) {
    useIdleCores();
    if (params.nearestCopyBaseline) return nearestCopyResult(originalSource, target, markers, progress);
    const std::string srcName = originalSource.sourcePath.empty() ? "<source>" : originalSource.sourcePath;
    const std::string dstName = target.sourcePath.empty() ? "<target>" : target.sourcePath;
    checkTransferInputs(originalSource, target, markers, srcName, dstName);

    TransferResult out;
    StageClock clock(out.timings);
    progress.update(0.0, "weld");
    const WeldedSurface unposed = sourceWeld ? *sourceWeld : weldSurface(originalSource);
    out.targetSurface = targetWeld ? *targetWeld : weldSurface(target);
    const WeldedSurface& dst = out.targetSurface;
    checkWeldedSurface(originalSource, unposed, srcName);
    checkWeldedSurface(target, dst, dstName);
    const std::vector<std::vector<Influence>> srcWeights = weldedWeights(originalSource, unposed);
    checkMarkerIndices(markers, unposed.mesh, dst.mesh);
    clock.done("weld");

    // The source posed onto the target by its own skeleton: from here on it is "the source".
    progress.update(0.01, "pose fit");
    ClosestPointTree targetTree;  // built once: the pose fit's limb search, the closest-point pass, the symmetries
    if (!params.baseline) targetTree.build(dst.mesh);
    PreparedSource prepared =
        prepareSource(originalSource, unposed, srcWeights, dst.mesh, markers, params, progress.sub(0.01, 0.02), &targetTree);
    out.prefit = prepared.prefit;
    for (const auto& w : prepared.prefit.warnings) out.warnings.push_back("pose fit: " + w);
    const Character& source = prepared.character;
    const WeldedSurface& src = prepared.surface;
    clock.done("pose fit");

    progress.update(0.02, "correspondence");
    const bool closest = params.baseline || params.correspondence == CorrespondenceMethod::ClosestPoint;
    std::optional<CorrespondenceResult> skinFit = fitCorrespondences(src.mesh, dst.mesh, markers, params, closest, out, progress);
    SkeletonMatches skeletonMatches;
    if (!params.baseline && params.closestPointWhereTrusted)
        skeletonMatches = refineWhereTrusted(src.mesh, dst.mesh, params, closest, std::move(skinFit), dstName, targetTree, out);
    clock.done("correspondence");

    // Trust per target vertex: used by both the skeleton fit and the skin.
    SkinTransferParams skinParams = params.skin;
    if (params.baseline) skinParams.inpaint = false;
    out.reliability = skinParams.inpaint ? matchReliability(src.mesh, dst.mesh, out.correspondence, skinParams)
                                         : std::vector<double>(dst.mesh.vertexCount(), 1.0);
    const bool separate = skeletonMatches.separate;
    const CorrespondenceResult& skCorr = separate ? skeletonMatches.matches : out.correspondence;
    const std::vector<double> skReliability = skeletonReliability(src.mesh, dst.mesh, skCorr, skinParams, params, out.reliability);

    progress.update(0.7, "skeleton");
    const SkeletonTransferResult sk = skeletonStage(source.skeleton, originalSource.skeleton, src.mesh, srcWeights, dst.mesh,
                                                    targetTree, skCorr, skReliability, params, prepared.prefit, markers, out);
    clock.done("skeleton");

    progress.update(0.75, "skin");
    const SkinTransferResult skin = skinStage(src.mesh, srcWeights, dst.mesh, unposed.mesh, originalSource.skeleton, sk.skeleton,
                                              skinParams, params, targetTree, out,
                                              progress.sub(0.75, 0.95));
    clock.done("skin");

    progress.update(0.95, "clips");
    out.character = riggedCopy(target, sk.skeleton, {});
    Character& ch = out.character;
    applyWeldedWeights(ch, dst, skin.weights);
    if (skinParams.inpaint) readOwnPartWeights(ch, dst, source, src, out.correspondence, out.reliability, skinParams.maxInfluences);
    // Clip translations keep the source's units: bone-length ratios against the source as it came (the
    // pose fit may have changed its bone lengths).
    const double rootRatio = prepared.prefit.posed ? legLengthRatio(originalSource.skeleton, sk.skeleton, originalSource) : sk.legLengthRatio;
    ch.animations = transferAnimations(originalSource.skeleton, sk.skeleton, source.animations, rootRatio);
    out.legLengthRatio = rootRatio;
    if (!params.jointPlacements.empty()) {
        ch = placeJoints(ch, source, params.jointPlacements);
        out.legLengthRatio = legLengthRatio(originalSource.skeleton, ch.skeleton, originalSource);
    }
    clock.done("clips");
    progress.update(1.0, "done");
    return out;
}

}  // namespace

TransferResult transferRig(const Character& originalSource, const Character& target, const MarkerSet& markers,
                           const TransferParams& params, const Progress& progress) {
    return transferWelded(originalSource, target, markers, params, progress, nullptr, nullptr);
}

namespace {

/// runTransferJob without the error translation; `heavy`/`vertices`: the input a std::bad_alloc is blamed on.
TransferResult runJob(const TransferJob& job, const TransferParams& params, const Progress& progress,
                      std::string& heavy, long long& vertices) {
    const auto t0 = std::chrono::steady_clock::now();
    progress.update(0.0, "load");
    heavy = job.source;
    const Character source = loadCharacter(job.source);
    heavy = job.target;
    const Character target = loadCharacter(job.target);
    const bool targetLarger = target.vertexCount() >= source.vertexCount();
    heavy = targetLarger ? job.target : job.source;
    vertices = targetLarger ? target.vertexCount() : source.vertexCount();
    std::vector<std::string> markerWarnings;
    // The importer's repairs (issue 14), named by file.
    for (const auto& [ch, file] : {std::pair{&source, &job.source}, std::pair{&target, &job.target}})
        for (const auto& w : ch->warnings) markerWarnings.push_back(*file + ": " + w);
    // Resolve marker indices against the welded surfaces the transfer uses.
    const WeldedSurface src = weldSurface(source), dst = weldSurface(target);
    checkWeldedSurface(source, src, job.source);
    checkWeldedSurface(target, dst, job.target);
    const MarkerSet markers = loadMarkers(job.markers, src.mesh, dst.mesh, &markerWarnings, nullptr, job.snapMarkers);
    checkMarkerSpread(markers, job.markers, &src.mesh, &dst.mesh);
    const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    TransferParams jobParams = params;
    jobParams.jointPlacements.insert(jobParams.jointPlacements.end(), job.jointPlacements.begin(), job.jointPlacements.end());
    TransferResult out = transferWelded(source, target, markers, jobParams, progress.sub(0.05, job.output.empty() ? 1.0 : 0.95), &src, &dst);
    out.timings.insert(out.timings.begin(), StageTiming{"load", loadSeconds});
    out.warnings.insert(out.warnings.begin(), markerWarnings.begin(), markerWarnings.end());
    out.checkFailures = job.knownFailures;
    for (const std::string& f : checkResult(out.character, target).failures) out.checkFailures.push_back(f);
    if (job.strictCheck && !out.checkFailures.empty())
        throw InputError(job.target, "the result fails its check (strict): " + out.checkFailures.front());
    if (!job.output.empty()) {
        const auto t1 = std::chrono::steady_clock::now();
        progress.update(0.95, "export");
        ExportOptions options;
        options.maxInfluences = params.skin.maxInfluences;
        saveCharacter(out.character, job.output, options);
        out.timings.push_back({"export", std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count()});
        progress.update(1.0, "export");
    }
    return out;
}

}  // namespace

TransferResult runTransferJob(const TransferJob& job, const TransferParams& params, const Progress& progress) {
    std::string heavy;
    long long vertices = -1;
    try {
        return runJob(job, params, progress, heavy, vertices);
    } catch (const InputError& e) {
        throw nameInputFile(e, {job.source, job.target, job.markers});
    } catch (const std::bad_alloc&) {
        throw Error(outOfMemoryMessage(heavy, vertices));
    }
}

}  // namespace rt
