// rigtransfer-cli candidates / correspond: marker candidates and dense correspondence (issue 3).
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli_common.h"
#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/character_io.h"
#include "core/markers/candidates.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/input_checks.h"

namespace rt::cli {
namespace {

void writeJson(const nlohmann::json& j, const std::string& path) { writeFileAtomically(path, j.dump() + "\n"); }

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

int runCandidates(const Args& args) {
    if (args.positional().size() != 1) throw UsageError("candidates needs one MESH");
    if (!args.has("o")) throw UsageError("candidates needs -o heads.json");
    if (args.has("geodesic") && args.has("euclidean")) throw UsageError("--geodesic and --euclidean exclude each other");
    CandidateParams params;
    params.count = args.integer("k", params.count);
    if (params.count < 1) throw UsageError("-k must be at least 1");
    const int seed = args.integer("seed", static_cast<int>(params.seed));
    if (seed < 0) throw UsageError("--seed must be >= 0");
    params.seed = static_cast<unsigned>(seed);
    params.geodesic = !args.has("euclidean");
    const std::string& path = args.positional()[0];
    const TriMesh mesh = weldSurface(loadCharacter(path)).mesh;
    const CandidateResult r = computeCandidates(mesh, params);
    nlohmann::json j;
    j["format"] = "rigtransfer-candidates";
    j["version"] = 1;
    j["mesh"] = path;
    j["vertices"] = mesh.vertexCount();
    j["distance"] = params.geodesic ? "geodesic" : "euclidean";
    j["seed"] = params.seed;
    j["coverageRadius"] = r.coverageRadius;
    nlohmann::json heads = nlohmann::json::array();
    for (int h : r.heads) heads.push_back({{"vertex", h}, {"position", vec(mesh.V.row(h).transpose())}});
    j["heads"] = heads;
    j["clusterOf"] = r.clusterOf;
    writeJson(j, args.value("o"));
    std::cout << "wrote " << args.value("o") << ": " << r.heads.size() << " heads, coverage radius "
              << r.coverageRadius << "\n";
    return 0;
}

int runCorrespond(const Args& args) {
    if (!args.has("source") || !args.has("target") || !args.has("markers") || !args.has("o"))
        throw UsageError("correspond needs --source, --target, --markers and -o");
    CorrespondenceParams params;
    params.solver = solverOption(args.value("solver", "cholesky"));
    params.fairingRounds = args.integer("rounds", params.fairingRounds);
    if (params.fairingRounds < 1) throw UsageError("--rounds must be at least 1");
    const std::string sourcePath = args.value("source"), targetPath = args.value("target");
    const Character sourceCharacter = loadCharacter(sourcePath), targetCharacter = loadCharacter(targetPath);
    const WeldedSurface sourceSurface = weldSurface(sourceCharacter), targetSurface = weldSurface(targetCharacter);
    checkWeldedSurface(sourceCharacter, sourceSurface, sourcePath);
    checkWeldedSurface(targetCharacter, targetSurface, targetPath);
    const TriMesh& source = sourceSurface.mesh;
    const TriMesh& target = targetSurface.mesh;
    std::vector<std::string> warnings;
    const std::string markerPath = args.value("markers");
    const MarkerSet markers = loadMarkers(markerPath, source, target, &warnings);
    CorrespondenceResult r;
    try {
        r = computeCorrespondence(source, target, markers, params);
    } catch (const InputError& e) {
        // Marker problems are reported against the marker file, mesh problems against their file.
        throw nameInputFile(e, {sourcePath, targetPath, markerPath});
    }
    warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";

    nlohmann::json j;
    j["format"] = "rigtransfer-correspondence";
    j["version"] = 1;
    j["source"] = args.value("source");
    j["target"] = args.value("target");
    j["markers"] = markerPath;
    j["solver"] = args.value("solver", "cholesky");
    j["rounds"] = r.rounds;
    j["finalEnergy"] = r.finalEnergy;
    nlohmann::json a = nlohmann::json::array();
    for (int row = 0; row < 4; ++row) a.push_back({r.alignment(row, 0), r.alignment(row, 1), r.alignment(row, 2), r.alignment(row, 3)});
    j["alignment"] = a;
    nlohmann::json t2s = nlohmann::json::array();
    for (size_t v = 0; v < r.targetToSource.size(); ++v)
        t2s.push_back({{"face", r.targetToSource[v].face}, {"bary", vec(r.targetToSource[v].bary)}, {"residual", r.targetResidual[v]}});
    j["targetToSource"] = t2s;
    nlohmann::json s2t = nlohmann::json::array();
    for (const auto& p : r.sourceOnTarget) s2t.push_back(vec(p));
    j["sourceOnTarget"] = s2t;
    j["markerResidual"] = r.markerResidual;
    j["alignmentResidual"] = r.alignmentResidual;
    j["warnings"] = warnings;
    writeJson(j, args.value("o"));
    double mean = 0, maxR = 0;
    for (double d : r.targetResidual) {
        mean += d;
        maxR = std::max(maxR, d);
    }
    mean /= std::max<size_t>(1, r.targetResidual.size());
    double maxM = 0;
    for (double d : r.markerResidual) maxM = std::max(maxM, d);
    std::cout << "wrote " << args.value("o") << ": " << target.vertexCount() << " target vertices, residual mean "
              << mean << " max " << maxR << ", marker residual max " << maxM << " (bbox-diagonal units)\n";
    return 0;
}

}  // namespace rt::cli
