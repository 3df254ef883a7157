#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace rt {

/// One user-chosen correspondence: a vertex of the source's welded surface and one of the target's.
/// Positions are stored too, so a marker file still applies when indices no longer match.
struct MarkerPair {
    int source = -1;
    int target = -1;
    Eigen::Vector3d sourcePosition = Eigen::Vector3d::Zero();
    Eigen::Vector3d targetPosition = Eigen::Vector3d::Zero();
    std::string name;  ///< optional label ("head_top", "hand_L", ...), kept in marker files
    /// Proposed by suggestMarkers (core/markers/suggest_markers.h) and not yet accepted by the user (the
    /// app's step 3 shows it as suggested). Used by the stages like any other pair.
    bool suggested = false;
    double confidence = -1;  ///< the suggestion's confidence (0..1); -1: placed by hand
};

/// Ordered marker pairs (index spaces: WeldedSurface::mesh of source and of target).
struct MarkerSet {
    std::vector<MarkerPair> pairs;
    int size() const { return static_cast<int>(pairs.size()); }
};

}  // namespace rt
