#include "core/markers/marker_io.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/json_file.h"

namespace rt {
namespace {

constexpr const char* kFormat = "rigtransfer-markers";

Eigen::Vector3d readPosition(const nlohmann::json& j, const std::string& path, const std::string& what) {
    if (!j.is_array() || j.size() != 3) throw InputError(path, what + " must be an array of 3 numbers");
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
        if (!j[k].is_number()) throw InputError(path, what + " must be an array of 3 numbers");
        p[k] = j[k].get<double>();
        if (!std::isfinite(p[k])) throw InputError(path, what + " is not finite");
    }
    return p;
}

int readIndex(const nlohmann::json& pair, const char* key, const std::string& path, const std::string& what) {
    if (!pair.contains(key) || pair[key].is_null()) return -1;
    const auto& j = pair[key];
    if (!j.is_number_integer()) throw InputError(path, what + " must be an integer vertex index");
    const long long v = j.get<long long>();
    if (v < -1 || v > std::numeric_limits<int>::max()) throw InputError(path, what + " is out of range");
    return static_cast<int>(v);
}

/// One side of one pair against its mesh. `replaced`: the index changed; `far`: the stored position lies
/// further than `far` from every vertex (the mesh moved after the file was made), left unresolved unless `snap`.
struct Resolution {
    bool replaced = false, far = false;
    int oldIndex = -1, vertex = -1;
    double distance = 0;  ///< stored position to `vertex`
};

Resolution resolveOne(int& index, Eigen::Vector3d& position, const Eigen::MatrixX3d& V, double tolerance, double far,
                      bool snap) {
    Resolution r;
    r.oldIndex = index;
    const bool inRange = index >= 0 && index < V.rows();
    if (inRange && (V.row(index).transpose() - position).norm() <= tolerance) {
        position = V.row(index).transpose();
        r.vertex = index;
        return r;
    }
    r.vertex = nearestVertex(V, position);
    r.distance = (V.row(r.vertex).transpose() - position).norm();
    r.far = r.distance > far;
    if (r.far && !snap) return r;
    r.replaced = true;
    index = r.vertex;
    position = V.row(index).transpose();
    return r;
}

std::string pairLabel(const MarkerPair& p, size_t i) {
    return "pair " + std::to_string(i) + (p.name.empty() ? std::string() : " '" + p.name + "'");
}

}  // namespace

MarkerSet loadMarkers(const std::string& path, MarkerFileInfo* info) {
    JsonFileLimits limits;
    limits.maxBytes = kMarkerFileMaxBytes;
    const std::string content = readJsonFileText(path, "marker file", limits);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(content);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path, std::string("not a valid JSON marker file (") + e.what() + ")");
    }
    if (!j.is_object()) throw InputError(path, "not a marker file (top level is not a JSON object)");
    auto text = [&](const char* key) {
        return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
    };
    if (text("format") != kFormat)
        throw InputError(path, std::string("not a marker file (\"format\" is not \"") + kFormat + "\")");
    if (!j.contains("version") || !j["version"].is_number_integer())
        throw InputError(path, "marker file has no integer \"version\"");
    const long long version = j["version"].get<long long>();
    if (version < 1 || version > kMarkerFileVersion)
        throw InputError(path, "unsupported marker file version " + std::to_string(version) + " (this build reads 1.." +
                                   std::to_string(kMarkerFileVersion) + ")");
    if (!j.contains("pairs") || !j["pairs"].is_array()) throw InputError(path, "marker file has no \"pairs\" array");
    if (info) {
        info->source = text("source");
        info->target = text("target");
        info->comment = text("comment");
    }
    MarkerSet set;
    const auto& pairs = j["pairs"];
    for (size_t i = 0; i < pairs.size(); ++i) {
        const auto& pj = pairs[i];
        const std::string what = "pair " + std::to_string(i);
        if (!pj.is_object()) throw InputError(path, what + " is not an object");
        MarkerPair p;
        if (pj.contains("name")) {
            if (!pj["name"].is_string()) throw InputError(path, what + " name is not a string");
            p.name = pj["name"].get<std::string>();
        }
        if (pj.contains("confidence")) {  // a suggested pair's (saveSuggestedMarkers)
            const auto& c = pj["confidence"];
            if (!c.is_number() || !(c.get<double>() >= 0.0 && c.get<double>() <= 1.0))
                throw InputError(path, what + " confidence must be a number from 0 to 1");
            p.confidence = c.get<double>();
        }
        p.source = readIndex(pj, "source", path, what + " source");
        p.target = readIndex(pj, "target", path, what + " target");
        const bool hasSourcePos = pj.contains("sourcePosition");
        const bool hasTargetPos = pj.contains("targetPosition");
        if (hasSourcePos) p.sourcePosition = readPosition(pj["sourcePosition"], path, what + " sourcePosition");
        if (hasTargetPos) p.targetPosition = readPosition(pj["targetPosition"], path, what + " targetPosition");
        if (p.source < 0 && !hasSourcePos) throw InputError(path, what + " has neither a source index nor a position");
        if (p.target < 0 && !hasTargetPos) throw InputError(path, what + " has neither a target index nor a position");
        if (!hasSourcePos || !hasTargetPos)
            throw InputError(path, what + " lacks sourcePosition/targetPosition (both are required)");
        set.pairs.push_back(std::move(p));
    }
    return set;
}

int resolveMarkers(MarkerSet& markers, const TriMesh& source, const TriMesh& target,
                   std::vector<std::string>* warnings, const std::string& context, bool snapFarMarkers) {
    int changed = 0, snapped = 0, snappedFar = 0, movedPositionOnly = 0;
    double farthest = 0, farthestFraction = 0, farthestPositionOnly = 0;
    for (size_t i = 0; i < markers.pairs.size(); ++i) {
        MarkerPair& p = markers.pairs[i];
        bool c = false;
        for (const bool isSource : {true, false}) {
            const TriMesh& mesh = isSource ? source : target;
            const double diag = std::max(boundingBoxDiagonal(mesh.V), 1e-12);
            int& index = isSource ? p.source : p.target;
            Eigen::Vector3d& position = isSource ? p.sourcePosition : p.targetPosition;
            const Eigen::Vector3d stored = position;
            const Resolution r = resolveOne(index, position, mesh.V, 1e-4 * diag, kFarMarkerFraction * diag, snapFarMarkers);
            const std::string side = isSource ? "source" : "target";
            if (r.far && !snapFarMarkers) {
                std::ostringstream s;
                s << pairLabel(p, i) << ": its " << side << " position (" << stored.x() << ", " << stored.y() << ", "
                  << stored.z() << ") lies " << r.distance << " (" << std::setprecision(2) << 100 * r.distance / diag
                  << " % of the " << side << "'s diagonal) from every " << side
                  << " vertex, so the marker file does not fit this " << side
                  << " (moved, turned or scaled since the file was made?); place the markers again, or snap them to the "
                     "nearest vertices (transfer --snap-markers)";
                throw InputError(context, s.str());
            }
            c = c || r.replaced;
            if (!r.replaced) continue;
            if (snapFarMarkers) {  // asked to snap: one summary line instead of one per pair
                ++snapped;
                snappedFar += r.far;
                if (r.distance / diag > farthestFraction) farthestFraction = r.distance / diag, farthest = r.distance;
            } else if (r.oldIndex < 0) {
                // Position-only (index -1, the documented form): resolved silently; one summary line below
                // for those that had to move noticeably to reach their vertex.
                if (r.distance > kPositionOnlyNotice * diag) {
                    ++movedPositionOnly;
                    if (r.distance / diag > farthestPositionOnly) farthestPositionOnly = r.distance / diag;
                }
            } else if (warnings) {
                const bool inRange = r.oldIndex >= 0 && r.oldIndex < mesh.vertexCount();
                std::ostringstream s;
                s << context << ": " << pairLabel(p, i) << " " << side << " vertex " << r.oldIndex
                  << (inRange ? " is not at the stored position" : " is out of range") << "; using nearest vertex "
                  << r.vertex << " (" << r.distance << " away)";
                warnings->push_back(s.str());
            }
        }
        if (c) ++changed;
    }
    if (movedPositionOnly > 0 && warnings) {
        std::ostringstream s;
        s << context << ": " << movedPositionOnly << " position-only marker" << (movedPositionOnly == 1 ? "" : "s")
          << " moved more than " << 100 * kPositionOnlyNotice << " % of the diagonal to reach the nearest vertex (the farthest "
          << std::setprecision(2) << 100 * farthestPositionOnly << " %)";
        warnings->push_back(s.str());
    }
    if (snapped > 0 && warnings) {
        std::ostringstream s;
        s << context << ": snapped " << snapped << " marker position" << (snapped == 1 ? "" : "s")
          << " to the nearest vertex (" << snappedFar << " further than " << 100 * kFarMarkerFraction
          << " % of the diagonal; the farthest " << farthest << " away, " << std::setprecision(2)
          << 100 * farthestFraction << " %)";
        warnings->push_back(s.str());
    }
    return changed;
}

MarkerSet loadMarkers(const std::string& path, const TriMesh& source, const TriMesh& target,
                      std::vector<std::string>* warnings, MarkerFileInfo* info, bool snapFarMarkers) {
    if (source.vertexCount() == 0 || target.vertexCount() == 0)
        throw InputError(path, "cannot apply markers to an empty mesh");
    MarkerSet set = loadMarkers(path, info);
    resolveMarkers(set, source, target, warnings, path, snapFarMarkers);
    return set;
}

void saveMarkers(const MarkerSet& markers, const std::string& path, const MarkerFileInfo& info,
                 const std::vector<double>* confidence) {
    using nlohmann::json;
    json j;
    j["format"] = kFormat;
    j["version"] = kMarkerFileVersion;
    if (!info.source.empty()) j["source"] = info.source;
    if (!info.target.empty()) j["target"] = info.target;
    if (!info.comment.empty()) j["comment"] = info.comment;
    json pairs = json::array();
    for (const MarkerPair& p : markers.pairs) {
        json pj;
        if (!p.name.empty()) pj["name"] = p.name;
        pj["source"] = p.source;
        pj["sourcePosition"] = {p.sourcePosition.x(), p.sourcePosition.y(), p.sourcePosition.z()};
        pj["target"] = p.target;
        pj["targetPosition"] = {p.targetPosition.x(), p.targetPosition.y(), p.targetPosition.z()};
        if (confidence && pairs.size() < confidence->size()) pj["confidence"] = std::round((*confidence)[pairs.size()] * 1e4) / 1e4;
        pairs.push_back(pj);
    }
    j["pairs"] = pairs;
    writeFileAtomically(path, j.dump(1) + "\n");
}

}  // namespace rt
