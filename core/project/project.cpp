#include "core/project/project.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/json_file.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rt {

namespace {

std::string relativeTo(const std::string& p, const fs::path& base) {
    if (p.empty()) return {};
    std::error_code ec;
    const fs::path rel = fs::relative(fs::absolute(p), base, ec);
    return (ec || rel.empty()) ? fs::absolute(p).generic_string() : rel.generic_string();
}

std::string resolve(const std::string& p, const fs::path& base) {
    if (p.empty()) return {};
    const fs::path q(p);
    return (q.is_absolute() ? q : (base / q)).lexically_normal().string();
}

/// An integer field: a JSON integer within [lo, hi]. A float or an out-of-range number is bad input;
/// nlohmann's get<int>() would cast it (undefined behaviour for 1e78, found by fuzzing).
long long integer(const json& v, const char* what, long long lo, long long hi) {
    if (!v.is_number_integer()) throw InputError("<input>", std::string(what) + " must be an integer");
    const bool tooBig = v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi);
    if (tooBig || v.get<long long>() < lo || v.get<long long>() > hi) throw InputError("<input>", std::string(what) + " is out of range");
    return v.get<long long>();
}
int intField(const json& obj, const char* key, int fallback, int lo = std::numeric_limits<int>::min(), int hi = std::numeric_limits<int>::max()) {
    return obj.contains(key) ? static_cast<int>(integer(obj[key], key, lo, hi)) : fallback;
}
/// A real field: a finite JSON number within [lo, hi].
double numberField(const json& obj, const char* key, double fallback, double lo, double hi) {
    if (!obj.contains(key)) return fallback;
    const json& v = obj[key];
    if (!v.is_number()) throw InputError("<input>", std::string(key) + " must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) throw InputError("<input>", std::string(key) + " is out of range");
    return x;
}
/// A true/false field: a JSON boolean (a number or a string is bad input).
bool boolField(const json& obj, const char* key, bool fallback) {
    if (!obj.contains(key)) return fallback;
    const json& v = obj[key];
    if (!v.is_boolean()) throw InputError("<input>", std::string(key) + " must be true or false");
    return v.get<bool>();
}
std::vector<int> intArray(const json& obj, const char* key, int lo) {
    std::vector<int> out;
    if (!obj.contains(key)) return out;
    const json& a = obj[key];
    if (!a.is_array()) throw InputError("<input>", std::string(key) + " must be an array");
    out.reserve(a.size());
    for (const auto& v : a) out.push_back(static_cast<int>(integer(v, key, lo, std::numeric_limits<int>::max())));
    return out;
}

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
Eigen::Vector3d vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

json placementsToJson(const std::vector<JointPlacement>& placements) {
    json a = json::array();
    for (const JointPlacement& p : placements) a.push_back({{"joint", p.joint}, {"position", vec3(p.position)}});
    return a;
}

std::vector<JointPlacement> placementsFromJson(const json& a) {
    if (!a.is_array()) throw InputError("<input>", "jointPlacements must be an array");
    std::vector<JointPlacement> out;
    for (const json& e : a) {
        if (!e.is_object() || !e.contains("joint") || !e["joint"].is_string())
            throw InputError("<input>", "a joint placement needs a joint name");
        const json& pos = e.value("position", json());
        if (!pos.is_array() || pos.size() != 3 || !pos[0].is_number() || !pos[1].is_number() || !pos[2].is_number())
            throw InputError("<input>", "joint placement '" + e["joint"].get<std::string>() + "' needs a position of 3 numbers");
        JointPlacement jp{e["joint"].get<std::string>(), vec3(pos)};
        if (!jp.position.allFinite()) throw InputError("<input>", "joint placement '" + jp.joint + "' is not finite");
        out.push_back(jp);
    }
    return out;
}

json weightEditsToJson(const std::vector<WeightEdit>& edits) {
    json a = json::array();
    for (const WeightEdit& e : edits) {
        json w = json::array();
        for (const auto& [joint, weight] : e.weights) w.push_back({joint, weight});
        a.push_back({{"vertex", e.vertex}, {"weights", w}});
    }
    return a;
}

std::vector<WeightEdit> weightEditsFromJson(const json& a) {
    if (!a.is_array()) throw InputError("<input>", "weightEdits must be an array");
    std::vector<WeightEdit> out;
    for (const json& e : a) {
        if (!e.is_object()) throw InputError("<input>", "a weight edit must be an object");
        WeightEdit edit;
        edit.vertex = static_cast<int>(integer(e.value("vertex", json()), "weight edit vertex", 0, std::numeric_limits<int>::max()));
        for (const json& w : e.value("weights", json::array())) {
            if (!w.is_array() || w.size() != 2 || !w[0].is_string() || !w[1].is_number())
                throw InputError("<input>", "weight edit of vertex " + std::to_string(edit.vertex) + ": weights are [joint, weight] pairs");
            const double weight = w[1].get<double>();
            if (!(weight >= 0 && weight <= 1))
                throw InputError("<input>", "weight edit of vertex " + std::to_string(edit.vertex) + ": weight outside 0..1");
            edit.weights.emplace_back(w[0].get<std::string>(), weight);
        }
        out.push_back(std::move(edit));
    }
    return out;
}

json candidatesToJson(const CandidateResult& c) {
    return {{"heads", c.heads}, {"clusterOf", c.clusterOf}, {"coverageRadius", c.coverageRadius}};
}
CandidateResult candidatesFromJson(const json& j) {
    CandidateResult c;
    c.heads = intArray(j, "heads", 0);
    c.clusterOf = intArray(j, "clusterOf", -1);
    c.coverageRadius = j.value("coverageRadius", 0.0);
    return c;
}

json correspondenceToJson(const CorrespondenceResult& r, const std::vector<double>& markerResidual) {
    json faces = json::array(), bary = json::array();
    for (const auto& sp : r.targetToSource) {
        faces.push_back(sp.face);
        bary.push_back(vec3(sp.bary));
    }
    json sot = json::array();
    for (const auto& p : r.sourceOnTarget) sot.push_back(vec3(p));
    json align = json::array();
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 4; ++k) align.push_back(r.alignment(i, k));
    return {{"faces", faces}, {"bary", bary}, {"targetResidual", r.targetResidual}, {"sourceOnTarget", sot},
            {"alignment", align}, {"markerResidual", markerResidual}, {"rounds", r.rounds},
            {"finalEnergy", r.finalEnergy}, {"warnings", r.warnings}};
}
CorrespondenceResult correspondenceFromJson(const json& j) {
    CorrespondenceResult r;
    const auto& faces = j.at("faces");
    const auto& bary = j.at("bary");
    if (faces.size() != bary.size()) throw std::runtime_error("correspondence: faces and bary differ in length");
    for (size_t i = 0; i < faces.size(); ++i)
        r.targetToSource.push_back({static_cast<int>(integer(faces[i], "faces", -1, std::numeric_limits<int>::max())), vec3(bary[i])});
    r.targetResidual = j.value("targetResidual", std::vector<double>{});
    for (const auto& p : j.value("sourceOnTarget", json::array())) r.sourceOnTarget.push_back(vec3(p));
    const auto align = j.value("alignment", json::array());
    if (align.size() == 16)
        for (int i = 0; i < 4; ++i)
            for (int k = 0; k < 4; ++k) r.alignment(i, k) = align[i * 4 + k].get<double>();
    // A pair changed since step 4 has the residual NaN, which JSON writes as null.
    for (const auto& m : j.value("markerResidual", json::array()))
        r.markerResidual.push_back(m.is_null() ? std::numeric_limits<double>::quiet_NaN() : m.get<double>());
    r.rounds = intField(j, "rounds", 0, 0);
    r.finalEnergy = j.value("finalEnergy", 0.0);
    r.warnings = j.value("warnings", std::vector<std::string>{});
    return r;
}

}  // namespace

void Project::setCorrespondence(std::shared_ptr<const CorrespondenceResult> result) {
    correspondence = std::move(result);
    markerResidual = correspondence ? correspondence->markerResidual : std::vector<double>{};
}

void saveProject(const Project& p, const std::string& path) {
    const fs::path file = fs::absolute(path);
    const fs::path base = file.parent_path();
    json markers = json::array();
    for (const auto& m : p.markers.pairs) {
        json pj = {{"source", m.source}, {"target", m.target}, {"sourcePosition", vec3(m.sourcePosition)},
                   {"targetPosition", vec3(m.targetPosition)}};
        // Optional (older files have none): the name, and a suggested pair's state and confidence (issue 18).
        if (!m.name.empty()) pj["name"] = m.name;
        if (m.suggested) pj["suggested"] = true;
        if (m.confidence >= 0) pj["confidence"] = m.confidence;
        markers.push_back(pj);
    }
    json j = {
        {"format", "rigtransfer-project"},
        {"version", Project::kFormatVersion},
        {"inputs", {{"source", relativeTo(p.sourcePath, base)}, {"target", relativeTo(p.targetPath, base)}}},
        {"candidates", {{"count", p.candidateParams.count}, {"geodesic", p.candidateParams.geodesic},
                        {"seed", p.candidateParams.seed}}},
        {"correspondence", {{"method", p.correspondenceMethod},
                            {"solver", solverName(p.correspondenceParams.solver)},
                            {"fairingRounds", p.correspondenceParams.fairingRounds},
                            {"markerWeight", p.correspondenceParams.markerWeight}}},
        {"transfer", {{"maxDistance", p.transferSettings.maxDistance}, {"maxNormalAngle", p.transferSettings.maxNormalAngle},
                      {"smoothing", p.transferSettings.smoothingIterations}, {"skinStiffness", p.transferSettings.skinStiffness},
                      {"markerPull", p.transferSettings.markerPull}, {"poseFit", p.transferSettings.poseFit}}},
        {"jointPlacements", placementsToJson(p.jointPlacements)},
        {"weightEdits", weightEditsToJson(p.weightEdits)},
        {"export", {{"format", p.exportSettings.format}, {"maxInfluences", p.exportSettings.maxInfluences},
                    {"path", relativeTo(p.exportSettings.path, base)}}},
        {"markers", markers},
        {"wizardStep", p.wizardStep},
    };
    json results = json::object();
    if (p.sourceCandidates && !p.sourceCandidates->heads.empty()) results["sourceCandidates"] = candidatesToJson(*p.sourceCandidates);
    if (p.targetCandidates && !p.targetCandidates->heads.empty()) results["targetCandidates"] = candidatesToJson(*p.targetCandidates);
    if (p.correspondence) results["correspondence"] = correspondenceToJson(*p.correspondence, p.markerResidual);
    j["results"] = results;

    writeFileAtomically(file.string(), j.dump(1) + "\n");
}

namespace {

/// The project file's JSON, its format and version checked.
json projectFileJson(const fs::path& file) {
    JsonFileLimits limits;
    limits.maxBytes = kProjectFileMaxBytes;
    if (!fs::exists(file)) throw InputError(file.string(), "cannot open the project file (missing or unreadable)");
    const std::string text = readJsonFileText(file.string(), "project file", limits);
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw InputError(file.string(), std::string("not a valid project file (JSON error: ") + e.what() + ")");
    }
    if (!j.is_object() || j.value("format", std::string()) != "rigtransfer-project")
        throw InputError(file.string(), "not a RigTransfer project (missing \"format\": \"rigtransfer-project\")");
    int version = 0;
    try {
        version = intField(j, "version", 0);
    } catch (const InputError&) {
        throw InputError(file.string(), "the project format version is not a supported integer");
    }
    if (version < 1 || version > Project::kFormatVersion)
        throw InputError(file.string(), "project format version " + std::to_string(version) +
                                            " is not supported (this build reads version 1 to " +
                                            std::to_string(Project::kFormatVersion) + ")");
    return j;
}

/// The steps' settings: candidates, correspondence, transfer and export (missing keys keep their defaults).
void settingsFromJson(const json& j, const fs::path& base, Project& p) {
    if (j.contains("candidates")) {
        const auto& c = j["candidates"];
        p.candidateParams.count = intField(c, "count", p.candidateParams.count, 1);
        p.candidateParams.geodesic = c.value("geodesic", p.candidateParams.geodesic);
        p.candidateParams.seed = static_cast<unsigned>(c.contains("seed") ? integer(c["seed"], "seed", 0, std::numeric_limits<unsigned>::max())
                                                                          : p.candidateParams.seed);
    }
    if (j.contains("correspondence")) {
        const auto& c = j["correspondence"];
        p.correspondenceMethod = c.value("method", p.correspondenceMethod);
        if (p.correspondenceMethod != "fitted" && p.correspondenceMethod != "closest")
            throw InputError("<input>", "unknown correspondence method '" + p.correspondenceMethod + "' (fitted, closest)");
        p.correspondenceParams.solver = solverFromName(c.value("solver", std::string("cholesky")));
        p.correspondenceParams.fairingRounds = intField(c, "fairingRounds", p.correspondenceParams.fairingRounds, 0);
        p.correspondenceParams.markerWeight = c.value("markerWeight", p.correspondenceParams.markerWeight);
    }
    if (j.contains("transfer")) {
        const auto& t = j["transfer"];
        TransferSettings& ts = p.transferSettings;
        ts.maxDistance = numberField(t, "maxDistance", ts.maxDistance, 1e-6, 1.0);
        ts.maxNormalAngle = numberField(t, "maxNormalAngle", ts.maxNormalAngle, 0.1, 180.0);
        ts.smoothingIterations = intField(t, "smoothing", ts.smoothingIterations, 0, 1000);
        ts.skinStiffness = numberField(t, "skinStiffness", ts.skinStiffness, 0.0, 1.0);
        ts.markerPull = numberField(t, "markerPull", ts.markerPull, 0.0, 1.0);
        ts.poseFit = boolField(t, "poseFit", ts.poseFit);
    }
    if (j.contains("export")) {
        const auto& e = j["export"];
        p.exportSettings.format = e.value("format", p.exportSettings.format);
        p.exportSettings.maxInfluences = intField(e, "maxInfluences", p.exportSettings.maxInfluences, 1, 8);
        p.exportSettings.path = resolve(e.value("path", std::string()), base);
    }
}

Project loadProjectFields(const std::string& path) {
    const fs::path file = fs::absolute(path);
    const json j = projectFileJson(file);
    const fs::path base = file.parent_path();
    Project p;
    try {
        const auto& inputs = j.at("inputs");
        p.sourcePath = resolve(inputs.value("source", std::string()), base);
        p.targetPath = resolve(inputs.value("target", std::string()), base);
        settingsFromJson(j, base, p);
        if (j.contains("jointPlacements")) p.jointPlacements = placementsFromJson(j["jointPlacements"]);
        if (j.contains("weightEdits")) p.weightEdits = weightEditsFromJson(j["weightEdits"]);
        for (const auto& m : j.value("markers", json::array())) {
            MarkerPair pair;
            pair.source = static_cast<int>(integer(m.at("source"), "marker source", -1, std::numeric_limits<int>::max()));
            pair.target = static_cast<int>(integer(m.at("target"), "marker target", -1, std::numeric_limits<int>::max()));
            if (m.contains("sourcePosition")) pair.sourcePosition = vec3(m["sourcePosition"]);
            if (m.contains("targetPosition")) pair.targetPosition = vec3(m["targetPosition"]);
            pair.name = m.value("name", std::string());
            pair.suggested = m.value("suggested", false);
            if (m.contains("confidence")) pair.confidence = numberField(m, "confidence", -1.0, 0.0, 1.0);
            p.markers.pairs.push_back(pair);
        }
        p.wizardStep = intField(j, "wizardStep", 0, 0, 6);
        if (j.contains("results")) {
            const auto& r = j["results"];
            if (r.contains("sourceCandidates"))
                p.sourceCandidates = std::make_shared<const CandidateResult>(candidatesFromJson(r["sourceCandidates"]));
            if (r.contains("targetCandidates"))
                p.targetCandidates = std::make_shared<const CandidateResult>(candidatesFromJson(r["targetCandidates"]));
            if (r.contains("correspondence"))
                p.setCorrespondence(std::make_shared<const CorrespondenceResult>(correspondenceFromJson(r["correspondence"])));
        }
    } catch (const InputError& e) {
        throw InputError(file.string(), e.problem());
    } catch (const std::exception& e) {
        throw InputError(file.string(), std::string("bad field: ") + e.what());
    }
    return p;
}

}  // namespace

Project loadProject(const std::string& path) {
    try {
        return loadProjectFields(path);
    } catch (const json::exception& e) {
        // A field of the wrong type ("format": 2, "markers": {}) is bad input, not a crash (found by fuzzing).
        throw InputError(fs::absolute(path).string(), std::string("a field has the wrong type or value (") + e.what() + ")");
    }
}

std::vector<std::string> missingInputs(const Project& p) {
    std::vector<std::string> out;
    for (const auto& s : {p.sourcePath, p.targetPath})
        if (!s.empty() && !fs::exists(s)) out.push_back(s);
    return out;
}

std::vector<JointPlacement> jointPlacementsFromJson(const std::string& text) {
    if (jsonNestingDepth(text, JsonFileLimits{}.maxDepth) > JsonFileLimits{}.maxDepth)
        throw InputError("<input>", "jointPlacements nests arrays or objects too deeply");
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw InputError("<input>", std::string("jointPlacements is not valid JSON (") + e.what() + ")");
    }
    return placementsFromJson(j);
}

}  // namespace rt
