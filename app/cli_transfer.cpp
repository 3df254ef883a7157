// rigtransfer-cli transfer / evaluate: the batch transfer and the quality yardstick.
#include <map>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli_common.h"
#include "core/error.h"
#include "core/evaluation/rig_evaluation.h"
#include "core/io/character_io.h"
#include "core/io/json_file.h"
#include "core/markers/suggest_markers.h"
#include "core/pipeline/project_stages.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/project/project.h"

namespace rt::cli {

namespace {

std::vector<TransferJob> jobsFromFile(const std::string& path, const std::string& defaultSource) {
    JsonFileLimits limits;
    limits.maxBytes = kJobFileMaxBytes;
    const std::string text = readJsonFileText(path, "job list", limits);
    nlohmann::json j = parseJsonText(text, path, "not valid JSON");
    if (j.is_object() && j.contains("jobs")) j = j["jobs"];
    if (!j.is_array()) throw InputError(path, "a job list is a JSON array (or {\"jobs\": [...]}) of job objects");
    std::vector<TransferJob> jobs;
    for (size_t i = 0; i < j.size(); ++i) {
        const auto& o = j[i];
        if (!o.is_object()) throw InputError(path, "job " + std::to_string(i) + " is not an object");
        TransferJob job;
        job.source = o.value("source", defaultSource);
        job.target = o.value("target", std::string());
        job.markers = o.value("markers", std::string());
        job.output = o.value("output", std::string());
        if (job.source.empty() || job.target.empty() || job.markers.empty() || job.output.empty())
            throw InputError(path, "job " + std::to_string(i) + " needs source (or --source), target, markers and output");
        // Joints placed by hand, as the app's step 5 saves them (the project file's reader checks them).
        if (o.contains("jointPlacements")) {
            try {
                job.jointPlacements = jointPlacementsFromJson(o["jointPlacements"].dump());
            } catch (const InputError& e) {
                throw InputError(path, "job " + std::to_string(i) + ": " + e.problem());
            }
        }
        jobs.push_back(job);
    }
    return jobs;
}

std::string fixed(double v, int digits) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v;
    return s.str();
}

/// Suggested pairs for a transfer without --markers, written to OUTPUT.suggested-markers.json (said on stdout).
/// A poor fit (SuggestMarkersParams::poorFitDistance) goes to `failures`: the job's result then fails its
/// check (refused with --strict).
std::string suggestMarkersFor(const std::string& source, const std::string& target, const std::string& output,
                              const SuggestMarkersParams& params, std::vector<std::string>& failures) {
    const std::string path = output + ".suggested-markers.json";
    const Character src = loadCharacter(source);  // the source first: its errors first
    const Character dst = loadCharacter(target);
    const MarkerSuggestion s = suggestMarkers(src, dst, params, Progress({}, interruptFlag()));
    for (const auto& w : s.warnings) std::cerr << target << ": warning: suggested markers: " << w << "\n";
    if (s.poorFit)
        failures.push_back("the suggested marker pairs come from a poor fit (" + fixed(100 * s.alignmentDistance, 1) +
                           " % of the diagonal); place markers by hand");
    saveSuggestedMarkers(s, path, {source, target, "suggested by rigtransfer-cli transfer (no --markers)"});
    std::cout << target << ": no --markers given: using " << s.pairs.size() << " suggested marker pairs (" << path << ", "
              << fixed(s.seconds, 2) << " s)" << std::endl;
    return path;
}

/// The suggestion's constants that `--param suggest.NAME=VALUE` sets (a transfer without --markers).
std::map<std::string, double*> suggestParamTable(SuggestMarkersParams& s) {
    return {{"suggest.searchedPrior", &s.searchedPrior},
            {"suggest.laterDeadZone", &s.laterDeadZone},
            {"suggest.candidateMargin", &s.candidateMargin},
            {"suggest.finalistMargin", &s.finalistMargin}};
}

/// ... and its switches (0 off, else on).
std::map<std::string, bool*> suggestFlagTable(SuggestMarkersParams& s) {
    return {{"suggest.symmetricSearch", &s.symmetricSearch},
            {"suggest.scaleFromArea", &s.scaleFromArea},
            {"suggest.asPlaced", &s.asPlaced},
            {"suggest.parentCarries", &s.limbSearch.parentCarries}};
}

/// The number of `--param NAME=VALUE` (a usage error unless non-negative and finite).
double paramNumber(const std::string& assignment, size_t eq) {
    if (eq == std::string::npos) throw UsageError("--param needs NAME=VALUE, got '" + assignment + "'");
    const std::string text = assignment.substr(eq + 1);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value) || value < 0)
        throw UsageError("--param " + assignment.substr(0, eq) + " needs a non-negative number, got '" + text + "'");
    return value;
}

}  // namespace

/// `--param suggest.NAME=VALUE` of the options: the suggestion's constants, for the sweeps in docs/quality.md.
SuggestMarkersParams suggestParamsFromOptions(const Args& args) {
    SuggestMarkersParams params;
    const std::map<std::string, double*> numbers = suggestParamTable(params);
    const std::map<std::string, bool*> flags = suggestFlagTable(params);
    for (const auto& assignment : args.values("param")) {
        const size_t eq = assignment.find('=');
        const std::string name = assignment.substr(0, eq);
        if (name.rfind("suggest.", 0) != 0) continue;  // the transfer's (setTransferParam)
        if (const auto it = numbers.find(name); it != numbers.end()) {
            *it->second = paramNumber(assignment, eq);
        } else if (const auto jt = flags.find(name); jt != flags.end()) {
            *jt->second = paramNumber(assignment, eq) != 0;
        } else {
            std::string known;
            for (const auto& [n, _] : numbers) known += " " + n;
            for (const auto& [n, _] : flags) known += " " + n;
            throw UsageError("unknown --param '" + name + "' (known:" + known + ")");
        }
    }
    return params;
}

/// `--param NAME=VALUE`: the pose fit's constants, for the sweeps in docs/quality.md (`suggest.*`: see
/// suggestParamsFromOptions).
void setTransferParam(TransferParams& params, const std::string& assignment) {
    const size_t eq = assignment.find('=');
    const std::string name = assignment.substr(0, eq);
    if (name.rfind("suggest.", 0) == 0) return;
    ArticulatedPrefitParams& f = params.prefit;
    const std::map<std::string, double*> numbers = {
        {"prefit.bindPrior", &f.bindPrior},           {"prefit.bindPriorStart", &f.bindPriorStart},
        {"prefit.selectionPrior", &f.selectionPrior}, {"prefit.selectionZone", &f.selectionZone},
        {"prefit.twistPrior", &f.twistPrior},         {"prefit.markerWeight", &f.markerWeight},
        {"prefit.robustScale", &f.robustScale},       {"prefit.markerMeanCap", &f.markerMeanCap},       {"prefit.maxNormalAngle", &f.maxNormalAngle},
        {"prefit.minTrusted", &f.minTrusted},         {"prefit.trustDistance", &f.trustDistance},
        {"prefit.trustAngle", &f.trustAngle},         {"prefit.deadZone", &f.deadZone},
        {"prefit.lengthZone", &f.lengthZone},         {"prefit.lengthSelection", &f.lengthSelection},
        {"prefit.lengthProbePrior", &f.lengthProbePrior}, {"prefit.lengthEvidence", &f.lengthEvidence},
        {"prefit.lengthSetEvidence", &f.lengthSetEvidence}, {"fitting.markerWeight", &params.fitting.markerWeight},
        {"skin.sharpenPower", &params.skin.sharpenPower},   {"skin.matchPull", &params.skin.matchPull},
        {"skin.sharpenDistance", &params.skin.sharpenDistance}, {"skin.touchDistance", &params.skin.touchDistance}, {"skin.touchAngle", &params.skin.touchAngle},
        {"skeletonMaxDistance", &params.skeletonMaxDistance},
        {"skeleton.tangentialTranslation", &params.skeleton.tangentialTranslation},
        {"planeAsymmetry", &params.planeAsymmetry},
        {"symmetricSkeletonZone", &params.symmetricSkeletonZone},
        {"unmarkedLimbs.farPair", &params.unmarkedLimbs.farPair}};
    const std::map<std::string, bool*> flags = {{"prefit.targetToSource", &f.targetToSource},
                                                {"prefit.refitAfterZones", &f.refitAfterZones},
                                                {"prefit.fitLengths", &f.fitLengths},
                                                {"prefit.lengthsProbed", &f.lengthsProbed},
                                                {"prefit.lengthPriorKept", &f.lengthPriorKept},
                                                {"prefit.lengthTrust", &f.lengthTrust},
                                                {"prefit.hiddenChainTop", &f.hiddenChainTop},
                                                {"skin.pastBoneEndToChild", &params.skin.pastBoneEndToChild},
                                                {"symmetricSkeleton", &params.symmetricSkeleton},
                                                {"unmarkedLimbs", &params.unmarkedLimbs.enabled},
                                                {"skeleton.swingFrames", &params.skeleton.swingFrames},
                                                {"settleFramesByPoseFit", &params.settleFramesByPoseFit},
                                                {"prefit.twistOnlyWhileSelecting", &f.twistOnlyWhileSelecting}};
    const std::string text = assignment.substr(eq == std::string::npos ? assignment.size() : eq + 1);
    const double value = paramNumber(assignment, eq);
    constexpr int kMaxCount = 1000000;
    const std::map<std::string, int*> counts = {{"prefit.globalIterations", &f.globalIterations},
                                                {"prefit.annealIterations", &f.annealIterations},
                                                {"prefit.finalIterations", &f.finalIterations},
                                                {"prefit.maxSamples", &f.maxSamples},
                                                {"prefit.pruneRounds", &f.pruneRounds},
                                                {"skin.smoothingIterations", &params.skin.smoothingIterations},
                                                {"skin.strayHops", &params.skin.strayHops}};
    if (auto it = numbers.find(name); it != numbers.end()) *it->second = value;
    else if (auto ct = counts.find(name); ct != counts.end()) {
        // A count is a whole number of a sane size (a cast of 1e20 to int is undefined, and a billion rounds
        // would not end).
        if (value != std::floor(value) || value > kMaxCount)
            throw UsageError("--param " + name + " needs a whole number up to " + std::to_string(kMaxCount) + ", got '" + text + "'");
        *ct->second = static_cast<int>(value);
    }
    else if (auto jt = flags.find(name); jt != flags.end()) *jt->second = value != 0;
    else {
        std::string known;
        for (const auto& [n, _] : numbers) known += " " + n;
        for (const auto& [n, _] : flags) known += " " + n;
        for (const auto& [n, _] : counts) known += " " + n;
        SuggestMarkersParams suggest;
        for (const auto& [n, _] : suggestParamTable(suggest)) known += " " + n;
        throw UsageError("unknown --param '" + name + "' (known:" + known + ")");
    }
}

namespace {

/// The jobs of `transfer`: --target/--markers/-o triples (no --markers: suggested pairs) and --jobs files.
std::vector<TransferJob> transferJobs(const Args& args) {
    const std::string source = args.value("source");
    std::vector<TransferJob> jobs;
    const auto targets = args.values("target"), markers = args.values("markers");
    const auto outputs = args.values("o");  // --output too (Args)
    // No --markers at all: each target gets suggested pairs (issue 18), written beside its output.
    const bool suggest = markers.empty() && !targets.empty();
    const SuggestMarkersParams suggestParams = suggestParamsFromOptions(args);
    if ((!suggest && targets.size() != markers.size()) || targets.size() != outputs.size())
        throw UsageError("give one --markers (or none: suggested pairs) and one -o per --target");
    if (!targets.empty() && source.empty()) throw UsageError("transfer needs --source");
    for (size_t i = 0; i < targets.size(); ++i) {
        TransferJob job;
        job.source = source;
        job.target = targets[i];
        job.markers = suggest ? suggestMarkersFor(source, targets[i], outputs[i], suggestParams, job.knownFailures) : markers[i];
        job.output = outputs[i];
        jobs.push_back(std::move(job));
    }
    for (const auto& f : args.values("jobs")) {
        const auto more = jobsFromFile(f, source);
        jobs.insert(jobs.end(), more.begin(), more.end());
    }
    if (jobs.empty()) throw UsageError("transfer needs --source S --target T [--markers M.json] -o OUT, or --jobs FILE");
    for (TransferJob& job : jobs) {
        job.snapMarkers = args.has("snap-markers");
        job.strictCheck = args.has("strict");
    }
    return jobs;
}

/// The transfer's parameters from the options: the step 5 settings as the app has them (TransferSettings,
/// mapped by the pipeline's transferParamsOf), then the baselines, the solver, --max-influences and --param.
TransferParams transferParamsFromOptions(const Args& args) {
    // --baseline (closest point), --baseline nearest or --baseline=nearest (the nearest-vertex copy that keeps
    // the source skeleton), --baseline=closest. "baseline" is a flag, so a separate word arrives positional.
    std::string baselineKind = args.value("baseline");
    for (const auto& word : args.positional()) {
        if (!args.has("baseline") || !baselineKind.empty() || (word != "nearest" && word != "closest"))
            throw UsageError("unexpected argument '" + word + "'");
        baselineKind = word;
    }
    if (baselineKind != "" && baselineKind != "closest" && baselineKind != "nearest")
        throw UsageError("--baseline takes no value (closest point), 'closest' or 'nearest'");
    const Solver solver = args.has("solver") ? solverOption(args.value("solver")) : CorrespondenceParams{}.solver;
    const int maxInfluences = args.integer("max-influences", SkinTransferParams{}.maxInfluences);
    if (maxInfluences < 1 || maxInfluences > 8) throw UsageError("--max-influences must be 1..8");
    // The app's step 5 settings from the options (the same defaults), mapped to the transfer's parameters by
    // the pipeline as the app's are (transferParamsOf).
    TransferSettings settings;
    settings.maxDistance = args.number("max-distance", settings.maxDistance);
    settings.maxNormalAngle = args.number("max-angle", settings.maxNormalAngle);
    settings.smoothingIterations = args.integer("smooth", settings.smoothingIterations);
    settings.skinStiffness = args.number("skin-stiffness", settings.skinStiffness);
    if (!(settings.skinStiffness >= 0) || !std::isfinite(settings.skinStiffness))
        throw UsageError("--skin-stiffness must be 0 (one fit for skeleton and skin) or a positive stiffness");
    settings.markerPull = args.number("marker-pull", settings.markerPull);
    if (!(settings.markerPull >= 0 && settings.markerPull <= 1))
        throw UsageError("--marker-pull must be in 0..1 (0: markers do not move joints)");
    settings.poseFit = !args.has("no-pose-fit");
    TransferParams params = transferParamsOf(
        settings, args.has("closest-point") ? CorrespondenceMethod::ClosestPoint : CorrespondenceMethod::Fitted);
    params.baseline = args.has("baseline") && baselineKind != "nearest";
    params.nearestCopyBaseline = baselineKind == "nearest";
    params.fitting.solver = solver;
    params.skin.maxInfluences = maxInfluences;
    for (const auto& p : args.values("param")) setTransferParam(params, p);
    return params;
}

/// A finished job's stages, pose fit and marker slides (not with --quiet).
void printJobDetails(const std::string& tag, const TransferResult& r, const TransferParams& params) {
    std::cout << tag << "stages:";
    for (const auto& t : r.timings) std::cout << " " << t.stage << " " << fixed(t.seconds * 1000, 1) << " ms";
    std::cout << "\n";
    if (r.prefit.lengthSetEvidence > 0)
        std::cout << tag << "bone lengths probed: evidence of the set " << fixed(r.prefit.lengthSetEvidence, 3)
                  << " (kept from " << fixed(params.prefit.lengthSetEvidence, 1) << ")\n";
    if (r.prefit.posed) {
        std::cout << tag << "posed the source by its skeleton (degrees):";
        for (size_t j = 0; j < r.prefit.turnDegrees.size(); ++j)
            if (r.prefit.turnDegrees[j] > 0)
                std::cout << " " << r.character.skeleton.joints[j].name << " " << fixed(r.prefit.turnDegrees[j], 1);
        std::cout << "\n";
        bool any = false;
        for (size_t j = 0; j < r.prefit.lengthFactor.size(); ++j)
            if (r.prefit.lengthFactor[j] != 1.0) {
                if (!any) std::cout << tag << "changed bone lengths (fitted / source):";
                any = true;
                std::cout << " " << r.character.skeleton.joints[j].name << " " << fixed(r.prefit.lengthFactor[j], 3);
            }
        if (any) std::cout << "\n";
    }
    if (!r.markerSlides.empty()) {
        std::cout << tag << "slid along their bones by the markers:";
        for (const auto& [name, d] : r.markerSlides) std::cout << " " << name << " " << fixed(d, 3);
        std::cout << "\n";
    }
}

/// One job's line in the closing table.
struct JobRow {
    std::string target, output, status, note;  ///< note: the result check's failures
    int vertices = 0, matched = 0, inpainted = 0;
    double seconds = 0;
    int code = 0;
};

/// The closing table, a row per job, and the count of jobs that succeeded.
void printJobTable(const std::vector<JobRow>& rows, const TransferParams& params) {
    std::cout << "\n" << std::left << std::setw(4) << "job" << std::setw(40) << "target" << std::right << std::setw(8)
              << "verts" << std::setw(9) << "matched" << std::setw(10) << "inpainted" << std::setw(9) << "time s"
              << "  " << std::left << "result\n";
    for (size_t i = 0; i < rows.size(); ++i) {
        const JobRow& r = rows[i];
        std::cout << std::left << std::setw(4) << (i + 1) << std::setw(40) << r.target << std::right << std::setw(8)
                  << r.vertices << std::setw(9) << r.matched << std::setw(10) << r.inpainted << std::setw(9)
                  << fixed(r.seconds, 3) << "  " << std::left << (r.code == 0 ? "wrote " + r.output + r.note : r.status) << "\n";
    }
    int failed = 0;
    int flagged = 0;
    for (const auto& r : rows) failed += r.code != 0, flagged += r.code == 0 && !r.note.empty();
    std::cout << (rows.size() - failed) << " of " << rows.size() << " jobs succeeded"
              << (flagged ? ", " + std::to_string(flagged) + " of them failing the result check (--strict refuses)" : "")
              << (params.baseline ? " (closest-point baseline)" : params.nearestCopyBaseline ? " (nearest-copy baseline)" : "")
              << "\n";
}

}  // namespace

int runTransfer(const Args& args) {
    const std::vector<TransferJob> jobs = transferJobs(args);
    const TransferParams params = transferParamsFromOptions(args);
    const bool quiet = args.has("quiet");
    std::vector<JobRow> rows;
    int firstFailure = 0;
    for (size_t i = 0; i < jobs.size(); ++i) {
        const TransferJob& job = jobs[i];
        JobRow row;
        row.target = job.target;
        row.output = job.output;
        row.status = "ok";
        const std::string tag = "[" + std::to_string(i + 1) + "/" + std::to_string(jobs.size()) + "] ";
        std::string lastStage;
        Progress progress([&](double fraction, std::string_view step) {
            if (quiet || step.empty() || step == lastStage) return;
            lastStage = std::string(step);
            std::cout << tag << job.target << ": " << lastStage << " (" << static_cast<int>(fraction * 100) << "%)"
                      << std::endl;
        }, interruptFlag());
        try {
            const TransferResult r = runTransferJob(job, params, progress);
            for (const auto& w : r.warnings) std::cerr << tag << "warning: " << w << "\n";
            if (!quiet) printJobDetails(tag, r, params);
            row.vertices = r.targetSurface.mesh.vertexCount();
            row.matched = r.matchedVertices;
            row.inpainted = r.inpaintedVertices;
            row.seconds = r.totalSeconds();
            for (const auto& f : r.checkFailures) std::cerr << tag << "warning: result check: " << f << "\n";
            if (!r.checkFailures.empty())
                row.note = " (check failed: " + r.checkFailures.front() +
                           (r.checkFailures.size() > 1 ? "; and " + std::to_string(r.checkFailures.size() - 1) + " more" : "") + ")";
        } catch (const InputError& e) {
            row.status = std::string("input error: ") + e.what();
            row.code = 2;
        } catch (const SolverError& e) {
            row.status = std::string("solver error: ") + e.what();
            row.code = 3;
        } catch (const Cancelled&) {
            throw;
        } catch (const std::exception& e) {
            row.status = std::string("error: ") + e.what();
            row.code = 1;
        }
        if (row.code != 0) {
            std::cerr << tag << job.target << ": " << row.status << "\n";
            if (firstFailure == 0) firstFailure = row.code;
        }
        rows.push_back(row);
    }
    printJobTable(rows, params);
    return firstFailure;
}

int positiveCount(const Args& args, const std::string& option) {
    const int n = args.integer(option, 0);
    if (n <= 0) throw UsageError("--" + option + " needs a positive number");
    return n;
}

/// The `n` largest weights of one vertex as "name 0.62 name 0.31".
std::string topWeights(const std::vector<Influence>& weights, const Skeleton& skeleton, int n) {
    std::vector<Influence> w = weights;
    std::sort(w.begin(), w.end(), [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
    std::string out;
    for (int i = 0; i < n && i < static_cast<int>(w.size()); ++i)
        out += (i ? " " : "") + skeleton.joints[w[i].joint].name + " " + fixed(w[i].weight, 2);
    return out.empty() ? "(none)" : out;
}

/// `evaluate --vertices N`: the first result's N worst vertices (largest posed distance over the frames), with
/// where they are, the clip, and their largest weights in the reference and in the result; then each further
/// result (a baseline) at the same vertices.
void printWorstVertices(const std::vector<std::pair<std::string, RigEvaluation>>& cols, const std::vector<Character>& results,
                        const Character& ref, int n) {
    const Eigen::MatrixX3d V = stackedPositions(ref);
    const auto wRef = stackedWeights(ref);
    std::vector<std::vector<std::vector<Influence>>> wRes;
    for (const auto& r : results) wRes.push_back(stackedWeights(r));
    const RigEvaluation& first = cols.front().second;
    std::vector<int> order(first.vertexErrors.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return first.vertexErrors[a].deformMax > first.vertexErrors[b].deformMax; });
    std::cout << "worst vertices of " << cols.front().first << " (reference vertex, position; reference weights; per result: max %, clip, weights):\n";
    for (int k = 0; k < n && k < static_cast<int>(order.size()); ++k) {
        const int i = order[k];
        std::cout << "  " << i << " (" << fixed(V(i, 0), 3) << ", " << fixed(V(i, 1), 3) << ", " << fixed(V(i, 2), 3) << ") "
                  << topWeights(wRef[i], ref.skeleton, 3) << "\n";
        for (size_t c = 0; c < cols.size(); ++c) {
            const auto& ve = cols[c].second.vertexErrors[i];
            std::cout << "      " << fixed(ve.deformMax, 3) << "% " << ve.clip << ": " << topWeights(wRes[c][ve.resultVertex], results[c].skeleton, 3)
                      << (c ? "  (" + cols[c].first + ")" : "") << "\n";
        }
    }
}

int runEvaluate(const Args& args) {
    std::vector<std::string> results = args.values("result");
    const std::string reference = args.value("reference");
    if (results.empty() || reference.empty()) throw UsageError("evaluate needs --result FILE and --reference FILE");
    const std::vector<std::string> baselines = args.values("baseline");
    // The counts first, so a bad one is refused before any file is read.
    const int worstVertices = args.has("vertices") ? positiveCount(args, "vertices") : 0;
    const int worstJoints = args.has("joints") ? positiveCount(args, "joints") : 0;
    RigEvaluationParams params;
    params.clip = args.value("clip");
    const Character ref = loadCharacter(reference);
    std::vector<std::pair<std::string, RigEvaluation>> cols;
    std::vector<Character> loaded;
    for (const auto& f : results) loaded.push_back(loadCharacter(f)), cols.emplace_back(f, evaluateRig(loaded.back(), ref, params));
    for (const auto& f : baselines)
        loaded.push_back(loadCharacter(f)), cols.emplace_back(f + " (baseline)", evaluateRig(loaded.back(), ref, params));
    if (args.has("json")) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& [name, e] : cols)
            out.push_back({{"result", name},           {"reference", reference},      {"jointMeanPct", e.jointMean}, {"jointMeanWeightedPct", e.jointMeanWeighted},
                           {"jointMaxPct", e.jointMax}, {"weightL1", e.weightL1},      {"deformMeanPct", e.deformMean},
                           {"deformMaxPct", e.deformMax}, {"clips", e.clips},          {"frames", e.frames},
                           {"matchedJoints", e.matchedJoints}, {"vertices", e.matchedVertices}});
        for (size_t i = 0; i < cols.size(); ++i) {
            nlohmann::json joints = nlohmann::json::object();
            for (const auto& [jn, err] : cols[i].second.jointErrors) joints[jn] = err;
            out[i]["jointErrorPct"] = joints;
        }
        std::cout << out.dump(1) << "\n";
        return 0;
    }
    std::cout << "reference " << reference << " (diagonal " << fixed(cols.front().second.diagonal, 3) << ")"
              << (params.clip.empty() ? "" : ", clip " + params.clip) << "\n";
    std::cout << std::left << std::setw(44) << "result" << std::right << std::setw(11) << "joint mean" << std::setw(10)
              << "joint max" << std::setw(10) << "weight L1" << std::setw(12) << "deform mean" << std::setw(11)
              << "deform max" << std::setw(8) << "frames\n";
    for (const auto& [name, e] : cols) {
        std::cout << std::left << std::setw(44) << name << std::right << std::setw(10) << fixed(e.jointMean, 3) << "%"
                  << std::setw(9) << fixed(e.jointMax, 3) << "%" << std::setw(10) << fixed(e.weightL1, 4) << std::setw(11)
                  << fixed(e.deformMean, 3) << "%" << std::setw(10) << fixed(e.deformMax, 3) << "%" << std::setw(7)
                  << e.frames << "\n";
        for (const auto& w : e.warnings) std::cerr << "warning: " << name << ": " << w << "\n";
    }
    if (worstVertices > 0) printWorstVertices(cols, loaded, ref, worstVertices);
    if (worstJoints > 0) {  // the worst joints of each result, worst first
        const int n = worstJoints;
        for (const auto& [name, e] : cols) {
            auto errs = e.jointErrors;
            std::sort(errs.begin(), errs.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
            std::cout << "worst joints of " << name << ":";
            for (int i = 0; i < n && i < static_cast<int>(errs.size()); ++i) std::cout << " " << errs[i].first << " " << fixed(errs[i].second, 3) << "%";
            std::cout << "\n";
            std::cout << "joint mean over the joints with weights of " << name << ": " << fixed(e.jointMeanWeighted, 3) << "%\n";
            auto regions = e.weightL1ByJoint;
            std::sort(regions.begin(), regions.end(), [](const auto& a, const auto& b) { return a.l1Sum > b.l1Sum; });
            std::cout << "weight L1 by region (dominant joint: share of the mean, vertices) of " << name << ":";
            const double nv = std::max(1, e.matchedVertices);
            for (int i = 0; i < n && i < static_cast<int>(regions.size()) && regions[i].l1Sum > 0; ++i)
                std::cout << " " << regions[i].joint << " " << fixed(regions[i].l1Sum / nv, 4) << " (" << regions[i].vertices << ")";
            std::cout << "\n";
        }
    }
    return 0;
}

}  // namespace rt::cli
