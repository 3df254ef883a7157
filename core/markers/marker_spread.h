#pragma once
#include <Eigen/Core>
#include <string>

#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"

namespace rt {

/// Markers whose positions spread across their best-fitting line by less than this fraction of their
/// spread along it (σ2/σ1 of the centred positions, scale-free) leave the rotation about that line to
/// noise: the similarity alignment and every stage after it are then arbitrary (issue 16: three pairs 1e-4
/// off a line gave joints 47 % of the diagonal off). Margin: marker_spread.cpp.
constexpr double kMinMarkerSpread = 0.05;
/// On a surface that is itself thin (a bar, a tail, a rope: σ2/σ1 of its vertices below 2 × kMinMarkerSpread)
/// the markers need only this share of the surface's own spread: they cannot spread further across than the
/// surface does, and what fixes the turn about the line is their spread against the surface's cross-section.
constexpr double kSurfaceSpreadShare = 0.5;
/// ... but never less than this (a surface that is nearly a line leaves the turn about it free whatever the
/// markers do; issue 16's three pairs 1e-4 off a line stay refused on any surface).
constexpr double kLeastMarkerSpread = 0.005;

/// The spread (σ2/σ1) markers on `surface` need: kSurfaceSpreadShare × the surface's own σ2/σ1 (of its
/// vertices), within [kLeastMarkerSpread, kMinMarkerSpread]; kMinMarkerSpread for an empty surface.
double requiredMarkerSpread(const TriMesh& surface);

/// How one side's marker positions (#pairs columns) spread: σ2/σ1 of the centred positions (0 when they lie
/// on a line or coincide) and the two pairs furthest apart along the principal axis (the line's ends).
struct MarkerSpread {
    double acrossLine = 0;
    int lineStart = -1, lineEnd = -1;
    bool coincident = false;  ///< all at one point
};
MarkerSpread measureMarkerSpread(const Eigen::Matrix3Xd& positions);

/// "" when `positions` (one side of `markers`; `side` is "source" or "target") spread at least `required`
/// across their line, else the problem and which pair to add, for InputError.
std::string markerSpreadProblem(const Eigen::Matrix3Xd& positions, const MarkerSet& markers, const std::string& side,
                                double required = kMinMarkerSpread);

/// Checks both sides' stored positions against requiredMarkerSpread of the two surfaces (kMinMarkerSpread
/// without them). \throws InputError(path, markerSpreadProblem(...)) when either is nearly degenerate (fewer
/// than 3 pairs are left to the stages that need them).
void checkMarkerSpread(const MarkerSet& markers, const std::string& path, const TriMesh* source = nullptr,
                       const TriMesh* target = nullptr);

}  // namespace rt
