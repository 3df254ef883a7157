#pragma once
#include <string>
#include <vector>

#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt {

/// Marker file format version written by saveMarkers (loadMarkers reads versions 1..kMarkerFileVersion).
constexpr int kMarkerFileVersion = 1;

/// Optional descriptive fields of a marker file (informational only; never used to find files).
struct MarkerFileInfo {
    std::string source;  ///< e.g. "m_naked.gltf"
    std::string target;  ///< e.g. "f_dress.gltf"
    std::string comment;
};

/// Reads a marker file without checking it against meshes (indices and positions as stored).
///
/// Format (JSON, UTF-8):
/// \code
/// { "format": "rigtransfer-markers", "version": 1,
///   "source": "m_naked.gltf", "target": "f_dress.gltf", "comment": "...",   // optional
///   "pairs": [ { "name": "head_top",                                       // optional
///                "source": 123, "sourcePosition": [x, y, z],
///                "target": 45,  "targetPosition": [x, y, z] }, ... ] }
/// \endcode
/// Indices are vertex indices of the welded surfaces (weldSurface(character).mesh); positions are
/// in character space of each mesh. `source`/`target` may be -1 (or absent) when only a position is known.
/// \throws InputError naming `path` (missing, unreadable, not JSON, wrong format/version, bad pair).
MarkerSet loadMarkers(const std::string& path, MarkerFileInfo* info = nullptr);

/// A stored position further than this fraction of its mesh's bounding-box diagonal from every vertex
/// means the file was made for the mesh before it moved (a target turned 90°, a source under a turned root
/// node: issue 16, every marker jumped and the rig was 52 % off). loadMarkers refuses such a file unless
/// asked to snap. Margin (test_refusals.cpp): the committed files' positions lie within 2e-7 of the
/// diagonal of their vertices; m_naked_to_f_dress.json on f_dress turned 90° about Y puts 21 of its 23
/// target positions beyond 1 % (median 3 %, up to 14 %), on m_naked turned so 19 of 23 source positions.
constexpr double kFarMarkerFraction = 0.01;
/// A position-only pair (index -1, the documented form) is resolved to its nearest vertex silently; those
/// that had to move more than this × diagonal get one summary warning together (issue 14).
constexpr double kPositionOnlyNotice = 0.001;

/// Reads a marker file and resolves it against the meshes: an index that is out of range or whose
/// vertex is not at the stored position (> 1e-4 × bbox diagonal away) is replaced by the vertex
/// nearest to the stored position, and a warning is appended to `warnings` (for index -1, the
/// position-only form, only the one summary line of kPositionOnlyNotice). Positions are then set
/// to the vertex positions. A stored position further than kFarMarkerFraction × diagonal from every
/// vertex is an InputError naming `path` and the first such pair, unless `snapFarMarkers`: then every
/// position is snapped, with one summary warning instead of one per pair.
/// \throws InputError naming `path`.
MarkerSet loadMarkers(const std::string& path, const TriMesh& source, const TriMesh& target,
                      std::vector<std::string>* warnings = nullptr, MarkerFileInfo* info = nullptr,
                      bool snapFarMarkers = false);

/// The index fallback of loadMarkers on an in-memory set; returns the number of pairs changed.
/// `context` prefixes the warnings (e.g. the file name) and names the InputError for far positions.
int resolveMarkers(MarkerSet& markers, const TriMesh& source, const TriMesh& target,
                   std::vector<std::string>* warnings = nullptr, const std::string& context = "markers",
                   bool snapFarMarkers = false);

/// Writes `markers` (indices and positions) as a version-kMarkerFileVersion marker file, atomically
/// (written aside, then renamed). `confidence` (optional, one per pair): written as each pair's
/// "confidence" (suggested pairs, core/markers/suggest_markers.h; loadMarkers reads it back into
/// MarkerPair::confidence, refusing one outside 0..1).
/// \throws InputError naming `path` when it cannot be written.
void saveMarkers(const MarkerSet& markers, const std::string& path, const MarkerFileInfo& info = {},
                 const std::vector<double>* confidence = nullptr);

}  // namespace rt
