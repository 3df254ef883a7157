#include "core/pipeline/result_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/mesh/skinning.h"

namespace rt {

// Margins, measured on the 16 rigs of scripts/quality.sh (method and closest-point baseline on f_dress,
// m_robe and the six made targets): the bind pose reproduces every target to float precision (< 1e-6 of
// the diagonal; 1e-4 allowed), weights sum to 1 within 1e-6 (1e-3 allowed), and joints lie at most 7 % of
// the diagonal outside the box of the vertices they dominate (f_dress_reposed's baseline; 4-6.5 % for the
// others; 15 % allowed, 2x margin). Issue 16's bad rigs had joints 28-52 % of the diagonal off. The
// artists' own rigs of every sample pass too (test_refusals.cpp).

namespace {

/// Diagonal of the vertices faces use (a stray unused vertex must not widen the tolerances).
double usedDiagonal(const Character& ch) {
    Eigen::AlignedBox3d box;
    for (const Mesh& m : ch.meshes)
        for (Eigen::Index f = 0; f < m.F.rows(); ++f)
            for (int k = 0; k < 3; ++k) box.extend(Eigen::Vector3d(m.V.row(m.F(f, k))));
    return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

std::string meshName(const Character& ch, size_t m) {
    return "mesh " + std::to_string(m) + (ch.meshes[m].name.empty() ? std::string() : " '" + ch.meshes[m].name + "'");
}

void checkBindPose(const Character& result, const Character& target, double tolerance, ResultCheck& out) {
    if (result.meshes.size() != target.meshes.size()) {
        out.failures.push_back("the result has " + std::to_string(result.meshes.size()) + " meshes, the target " +
                               std::to_string(target.meshes.size()));
        return;
    }
    for (size_t m = 0; m < result.meshes.size(); ++m)
        if (result.meshes[m].vertexCount() != target.meshes[m].vertexCount()) {
            out.failures.push_back(meshName(result, m) + " has " + std::to_string(result.meshes[m].vertexCount()) +
                                   " vertices, the target's " + std::to_string(target.meshes[m].vertexCount()));
            return;
        }
    const std::vector<Eigen::MatrixX3d> posed = poseCharacter(result, -1, 0.0);
    int bad = 0;
    double worst = 0;
    size_t worstMesh = 0;
    int worstVertex = 0;
    for (size_t m = 0; m < posed.size(); ++m)
        for (Eigen::Index v = 0; v < posed[m].rows(); ++v) {
            const double d = (posed[m].row(v) - target.meshes[m].V.row(v)).norm();
            if (!(d <= tolerance)) {
                ++bad;
                if (!(d <= worst)) worst = d, worstMesh = m, worstVertex = static_cast<int>(v);
            }
        }
    if (bad == 0) return;
    std::ostringstream s;
    s << "the bind pose does not reproduce the target at " << bad << " vertices (worst: " << meshName(result, worstMesh)
      << " vertex " << worstVertex << ", " << worst << " away)";
    out.failures.push_back(s.str());
}

void checkWeights(const Character& result, double tolerance, ResultCheck& out) {
    const int joints = result.skeleton.jointCount();
    int bad = 0;
    std::string first;
    for (size_t m = 0; m < result.meshes.size(); ++m) {
        const Mesh& mesh = result.meshes[m];
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            double sum = 0;
            bool valid = static_cast<int>(mesh.skin.weights.size()) == mesh.vertexCount();
            if (valid)
                for (const Influence& w : mesh.skin.weights[v]) {
                    valid = valid && w.joint >= 0 && w.joint < joints && std::isfinite(w.weight) && w.weight >= 0;
                    sum += w.weight;
                }
            if (valid && std::abs(sum - 1) <= tolerance) continue;
            if (++bad == 1) {
                std::ostringstream s;
                s << meshName(result, m) << " vertex " << v;
                if (valid) s << " (sum " << sum << ")";
                else s << " (no weights, or a bad joint or weight)";
                first = s.str();
            }
        }
    }
    if (bad > 0) out.failures.push_back("the weights of " + std::to_string(bad) + " vertices do not sum to 1 (first: " + first + ")");
}

void checkJointsNearTheirVertices(const Character& result, const ResultCheckParams& params, double diag, ResultCheck& out) {
    const int joints = result.skeleton.jointCount();
    std::vector<Eigen::AlignedBox3d> driven(joints);
    for (const Mesh& mesh : result.meshes) {
        if (static_cast<int>(mesh.skin.weights.size()) != mesh.vertexCount()) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v)
            for (const Influence& w : mesh.skin.weights[v])
                if (w.joint >= 0 && w.joint < joints && w.weight >= params.drivenWeight)
                    driven[w.joint].extend(Eigen::Vector3d(mesh.V.row(v)));
    }
    int bad = 0;
    double worst = 0;
    int worstJoint = -1;
    for (int j = 0; j < joints; ++j) {
        if (driven[j].isEmpty()) continue;
        const Eigen::Vector3d p = result.skeleton.joints[j].globalBind.topRightCorner<3, 1>();
        const double outside = driven[j].exteriorDistance(p) / diag;
        if (!(outside <= params.jointOutside)) {
            ++bad;
            if (!(outside <= worst)) worst = outside, worstJoint = j;
        }
    }
    if (bad == 0) return;
    std::ostringstream s;
    s << bad << " joint" << (bad == 1 ? " lies" : "s lie") << " far outside the vertices they drive (worst: '"
      << result.skeleton.joints[worstJoint].name << "', " << 100 * worst << " % of the diagonal outside, at most "
      << 100 * params.jointOutside << " % allowed)";
    out.failures.push_back(s.str());
}

}  // namespace

ResultCheck checkResult(const Character& result, const Character& target, const ResultCheckParams& params) {
    ResultCheck out;
    const double diag = std::max(usedDiagonal(target), 1e-12);
    checkBindPose(result, target, params.bindTolerance * diag, out);
    checkWeights(result, params.weightSumTolerance, out);
    checkJointsNearTheirVertices(result, params, diag, out);
    return out;
}

}  // namespace rt
