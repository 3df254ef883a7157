#include "core/markers/marker_spread.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <tuple>
#include <utility>

#include "core/error.h"

namespace rt {

// kMinMarkerSpread = 0.05, measured (test_refusals.cpp): every committed marker file (tests/data/markers,
// both sides) spreads by 0.387 or more (m_naked's own 25 pairs; humans 0.39-0.41, horses 0.73), 7.7x the
// threshold; issue 16's three pairs 1e-4 off a line spread by 1e-4, 500x below it. Why a ratio: Umeyama's
// rotation about the line is fixed only by the spread across it, so a placement error of 1 % of the
// diagonal turns it by about 1 % / spread (0.2 rad at 5 %; estimated, not measured).

namespace {

std::string pairLabel(const MarkerSet& markers, int i) {
    const std::string& name = markers.pairs[i].name;
    return "pair " + std::to_string(i) + (name.empty() ? std::string() : " '" + name + "'");
}

std::string percent(double fraction) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2g %%", 100 * fraction);
    return text;
}

}  // namespace

MarkerSpread measureMarkerSpread(const Eigen::Matrix3Xd& positions) {
    MarkerSpread out;
    if (positions.cols() < 2) {
        out.coincident = true;
        return out;
    }
    const Eigen::Matrix3Xd c = positions.colwise() - positions.rowwise().mean();
    Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(c, Eigen::ComputeFullU);
    const Eigen::Vector3d sv = svd.singularValues();
    if (!(sv[0] > 0) || !c.allFinite()) {
        out.coincident = true;
        return out;
    }
    out.acrossLine = sv[1] / sv[0];
    const Eigen::RowVectorXd along = svd.matrixU().col(0).transpose() * c;
    along.minCoeff(&out.lineStart);
    along.maxCoeff(&out.lineEnd);
    if (out.lineStart > out.lineEnd) std::swap(out.lineStart, out.lineEnd);
    return out;
}

double requiredMarkerSpread(const TriMesh& surface) {
    if (surface.vertexCount() < 3) return kMinMarkerSpread;
    const MarkerSpread own = measureMarkerSpread(surface.V.transpose());
    return own.coincident ? kMinMarkerSpread
                          : std::clamp(kSurfaceSpreadShare * own.acrossLine, kLeastMarkerSpread, kMinMarkerSpread);
}

std::string markerSpreadProblem(const Eigen::Matrix3Xd& positions, const MarkerSet& markers, const std::string& side,
                                double required) {
    const MarkerSpread s = measureMarkerSpread(positions);
    const std::string all = "all " + std::to_string(positions.cols()) + " marker pairs";
    if (s.coincident) return all + " lie at one point on the " + side + "; add pairs spread over the surface";
    if (s.acrossLine >= required) return {};
    return all + " lie near one line on the " + side + " (from " + pairLabel(markers, s.lineStart) + " to " +
           pairLabel(markers, s.lineEnd) + "; they spread across it by " + percent(s.acrossLine) +
           " of their spread along it, at least " + percent(required) +
           " is needed); add a pair away from that line";
}

void checkMarkerSpread(const MarkerSet& markers, const std::string& path, const TriMesh* source, const TriMesh* target) {
    if (markers.size() < 3) return;  // the stages report too few pairs themselves
    const int n = markers.size();
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    for (int i = 0; i < n; ++i) {
        src.col(i) = markers.pairs[i].sourcePosition;
        dst.col(i) = markers.pairs[i].targetPosition;
    }
    const double required[2] = {source ? requiredMarkerSpread(*source) : kMinMarkerSpread,
                                target ? requiredMarkerSpread(*target) : kMinMarkerSpread};
    for (const auto& [X, side, need] : {std::tuple<const Eigen::Matrix3Xd*, const char*, double>{&src, "source", required[0]},
                                        {&dst, "target", required[1]}}) {
        const std::string problem = markerSpreadProblem(*X, markers, side, need);
        if (!problem.empty()) throw InputError(path, problem);
    }
}

}  // namespace rt
