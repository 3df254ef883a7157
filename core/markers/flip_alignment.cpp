#include "core/markers/flip_alignment.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/rigid_fit.h"
#include "core/error.h"
#include "core/markers/side_by_side.h"

namespace rt {
namespace {

/// Area-weighted centroid and principal axes (columns, by falling variance) of a surface, its spread (RMS
/// radius) and its area.
void principalAxes(const TriMesh& m, Eigen::Vector3d& centre, Eigen::Matrix3d& axes, double& spread, double& area) {
    const Eigen::VectorXd faceArea = faceAreas(m);
    double total = 0;
    centre.setZero();
    for (int f = 0; f < m.faceCount(); ++f) {
        const Eigen::Vector3d c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
        centre += faceArea[f] * c;
        total += faceArea[f];
    }
    if (total <= 0) throw InputError("<surface>", "the surface has no area");
    centre /= total;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int f = 0; f < m.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d d = m.V.row(m.F(f, k)).transpose() - centre;
            C += faceArea[f] / 3.0 * d * d.transpose();
        }
    C /= total;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    axes = eig.eigenvectors().rowwise().reverse();  // largest first
    spread = std::sqrt(std::max(C.trace(), 1e-300));
    area = faceArea.sum();
}

}  // namespace

std::vector<int> stridedIndices(int n, int maxCount) {
    std::vector<int> out;
    const int step = std::max(1, n / std::max(1, maxCount));
    for (int i = 0; i < n; i += step) out.push_back(i);
    return out;
}

double twoWayDistance(const TriMesh& source, const ClosestPointTree& sourceTree, const std::vector<int>& sourceSamples,
                      const TriMesh& target, const ClosestPointTree& targetTree, const std::vector<int>& targetSamples,
                      const Eigen::Matrix4d& A, double diag, double cap) {
    const double scale = std::cbrt(std::abs(A.block<3, 3>(0, 0).determinant()));
    const Eigen::Matrix4d Ainv = A.inverse();
    double sum = 0;
    for (int v : sourceSamples) {
        const auto hit = targetTree.closestWithin(applyTransform(A, source.V.row(v).transpose()), cap * diag);
        sum += std::isfinite(hit.squaredDistance) ? std::min(cap, std::sqrt(hit.squaredDistance) / diag) : cap;
    }
    double back = 0;
    for (int v : targetSamples) {
        const auto hit = sourceTree.closestWithin(applyTransform(Ainv, target.V.row(v).transpose()), cap * diag / scale);
        back += std::isfinite(hit.squaredDistance) ? std::min(cap, scale * std::sqrt(hit.squaredDistance) / diag) : cap;
    }
    return 0.5 * (sum / std::max<size_t>(1, sourceSamples.size()) + back / std::max<size_t>(1, targetSamples.size()));
}

double turnAngle(const Eigen::Matrix4d& A) {
    const Eigen::Matrix3d M = A.block<3, 3>(0, 0);
    const double scale = std::cbrt(M.determinant());
    if (!(scale > 0)) return M_PI;
    return std::acos(std::clamp((M.trace() / scale - 1.0) / 2.0, -1.0, 1.0));
}

std::vector<AlignmentFlip> alignmentFlips(const FlipSearch& search, int threads, int& refined, const Progress& progress) {
    const TriMesh &fs = search.source, &ft = search.target;
    Eigen::Vector3d cs, ct;
    Eigen::Matrix3d Bs, Bt;
    double ss, st, as, at;
    principalAxes(fs, cs, Bs, ss, as);
    principalAxes(ft, ct, Bt, st, at);
    const double scale = search.scaleFromArea ? std::min(st / ss, std::sqrt(at / as)) : st / ss;
    const std::vector<int> srcSamples = stridedIndices(fs.vertexCount(), search.samples / 3);
    const std::vector<int> dstSamples = stridedIndices(ft.vertexCount(), search.samples / 3);
    std::vector<AlignmentFlip> flips;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& perm : perms)
        for (int signs = 0; signs < 8; ++signs) {
            Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
            for (int k = 0; k < 3; ++k) P(perm[k], k) = (signs >> k & 1) ? -1.0 : 1.0;
            const Eigen::Matrix3d R = Bt * P * Bs.transpose();
            if (R.determinant() < 0) continue;
            Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
            A.block<3, 3>(0, 0) = scale * R;
            A.block<3, 1>(0, 3) = ct - scale * R * cs;
            flips.push_back({A, twoWayDistance(fs, search.sourceTree, srcSamples, ft, search.targetTree, dstSamples, A, search.diag, 0.1)});
        }
    const auto closer = [](const AlignmentFlip& a, const AlignmentFlip& b) { return a.distance < b.distance; };
    std::sort(flips.begin(), flips.end(), closer);
    progress.checkCancelled();
    AlignmentRefinement icp;
    icp.rounds = 8;
    icp.keepDistance = 0.1;
    icp.minKeepDistance = 0.02;
    icp.shrink = 0.7;
    icp.maxNormalAngle = 60.0;
    icp.bothDirections = true;
    icp.maxTargetSamples = search.samples;
    refined = std::clamp(search.refine, 1, static_cast<int>(flips.size()));  // at least the best one
    runSideBySide(threads, refined, [&](int i, const Progress&) {  // each flip's refinement on its own
        flips[i].A = refineAlignment(fs, ft, flips[i].A, icp, &search.targetTree);
        flips[i].distance = twoWayDistance(fs, search.sourceTree, search.sourceFine, ft, search.targetTree, search.targetFine,
                                           flips[i].A, search.diag, 0.1);
    }, progress);
    std::sort(flips.begin(), flips.begin() + refined, closer);
    const int first = tieWinner(refined, [&](int i) { return flips[i].distance; }, [&](int i) { return turnAngle(flips[i].A); });
    std::rotate(flips.begin(), flips.begin() + first, flips.begin() + first + 1);
    return flips;
}

}  // namespace rt
