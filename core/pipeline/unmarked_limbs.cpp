#include "core/pipeline/unmarked_limbs.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/error.h"
#include "core/markers/flip_alignment.h"
#include "core/mesh/skinning.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/joint_symmetry.h"

namespace rt {
namespace {

/// Mean surface distance both ways (× target diagonal, capped at 0.1) of `posed` under `similarity`.
double distanceToTarget(const TriMesh& posed, const Eigen::Matrix4d& similarity, const TriMesh& target,
                        const ClosestPointTree& targetTree, double diag) {
    TriMesh moved = posed;
    for (int v = 0; v < moved.vertexCount(); ++v)
        moved.V.row(v) = applyTransform(similarity, posed.V.row(v).transpose()).transpose();
    ClosestPointTree tree;
    tree.build(moved);
    constexpr int kSamples = 2000;
    return twoWayDistance(moved, tree, stridedIndices(moved.vertexCount(), kSamples), target, targetTree,
                          stridedIndices(target.vertexCount(), kSamples), Eigen::Matrix4d::Identity(), diag, 0.1);
}

/// Per joint a ∘ b (b first).
Matrix4dList composed(const Matrix4dList& a, const Matrix4dList& b) {
    Matrix4dList out(a.size());
    for (size_t j = 0; j < a.size(); ++j) out[j] = a[j] * b[j];
    return out;
}

/// Per joint, its turn relative to its parent under the rigid `motion` (degrees; 0 for roots).
std::vector<double> relativeTurns(const Skeleton& sk, const Matrix4dList& motion) {
    std::vector<double> out(sk.jointCount(), 0.0);
    for (int j = 0; j < sk.jointCount(); ++j) {
        const int p = sk.joints[j].parent;
        if (p < 0) continue;
        const Eigen::Matrix3d R = motion[p].block<3, 3>(0, 0).transpose() * motion[j].block<3, 3>(0, 0);
        out[j] = Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
    }
    return out;
}

/// Distance of pair `p`'s source vertex on `posed` under `similarity` from its target position.
double pairDistance(const MarkerPair& p, const TriMesh& posed, const Eigen::Matrix4d& similarity) {
    return (applyTransform(similarity, posed.V.row(p.source).transpose()) - p.targetPosition).norm();
}

/// RMS of pairDistance over the pairs `which`.
double rmsDistance(const MarkerSet& markers, const std::vector<int>& which, const TriMesh& posed,
                   const Eigen::Matrix4d& similarity) {
    double sum = 0;
    for (int i : which) sum += std::pow(pairDistance(markers.pairs[i], posed, similarity), 2);
    return which.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(which.size()));
}

/// The limbs that pairs left far off free: per joint 1 when it lies in the subtree of a chain's top, the chain
/// running from the dominant joint of a pair farther than `far` (× `diag`) from its target position under the
/// fit (`posed`: the posed surface, `similarity`) up to the joint below the first one with two weighted branches,
/// when that top's subtree carries less than half of the weight (a limb, not the upper body). `farPairs` gets the
/// pairs that freed a limb.
std::vector<char> farLimbs(const Skeleton& sk, const TriMesh& posed, const Eigen::Matrix4d& similarity,
                           const std::vector<std::vector<Influence>>& weights, const MarkerSet& markers, double far,
                           double diag, std::vector<int>& farPairs) {
    const int J = sk.jointCount();
    const std::vector<double> mass = subtreeWeights(sk, weights);  // per joint, the weight it moves
    double total = 0;
    std::vector<int> branches(J, 0);  // per joint, its children that move weight
    for (int j = 0; j < J; ++j) {
        const int parent = sk.joints[j].parent;
        if (parent < 0) total += mass[j];
        else if (mass[j] > 0) ++branches[parent];
    }
    std::vector<char> top(J, 0), freed(J, 0);
    farPairs.clear();
    const int n = std::min(posed.vertexCount(), static_cast<int>(weights.size()));
    for (int i = 0; far > 0 && i < markers.size(); ++i) {
        const MarkerPair& p = markers.pairs[i];
        if (p.source < 0 || p.source >= n || !(pairDistance(p, posed, similarity) > far * diag)) continue;
        int j = dominantJoint(weights[p.source], J);
        while (j >= 0 && sk.joints[j].parent >= 0 && branches[sk.joints[j].parent] <= 1) j = sk.joints[j].parent;
        if (j < 0 || sk.joints[j].parent < 0 || !(mass[j] < 0.5 * total)) continue;
        top[j] = 1;
        farPairs.push_back(i);
    }
    for (int j = 0; j < J; ++j)  // parents come first
        freed[j] = top[j] || (sk.joints[j].parent >= 0 && freed[sk.joints[j].parent]);
    return freed;
}

}  // namespace

void takePosedPositions(WeldedSurface& surface, const Character& posed) {
    for (int w = 0; w < surface.mesh.vertexCount(); ++w) {
        const int o = surface.originalOf[w];
        const auto m = std::upper_bound(surface.meshOffset.begin(), surface.meshOffset.end(), o) - surface.meshOffset.begin() - 1;
        surface.mesh.V.row(w) = posed.meshes[m].V.row(o - surface.meshOffset[m]);
    }
}

namespace {

/// One limb search on `posed` with `pinned` (source vertices), the fit again from the turned pose, and the
/// choice: kept when the fit ends nearer the target by params.margin and, with `farPairs`, brings those pairs
/// within the pose fit's trust distance (RMS; ArticulatedPrefitParams::trustDistance × target diagonal).
/// Kept: `posed` becomes it (as one fit from the unposed source) and the turned joints come back with their
/// search turn in degrees.
std::vector<std::pair<std::string, double>> searchAndFit(PosedFit& posed, const Skeleton& unposedSkeleton,
                                                         const std::vector<std::vector<Influence>>& weights,
                                                         const TriMesh& target, const ClosestPointTree& targetTree,
                                                         const MarkerSet& markers, const ArticulatedPrefitParams& prefit,
                                                         const UnmarkedLimbParams& params, const std::vector<int>& pinned,
                                                         const std::vector<int>& farPairs, const Progress& progress) {
    const Skeleton& sk = posed.character.skeleton;
    const int J = sk.jointCount();
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    const JointSymmetry symmetry = findJointSymmetry(unposedSkeleton);
    const LimbSearchResult search = searchLimbTurns(sk, posed.surface.mesh, weights, posed.fit.similarity, target, targetTree,
                                                    vertexNormals(target), params.search, &symmetry, &pinned);
    progress.checkCancelled();
    if (search.turned.empty()) return {};

    PosedFit turned;
    turned.character = poseCharacterBind(posed.character, search.motion, search.skinning);
    turned.surface = posed.surface;
    takePosedPositions(turned.surface, turned.character);
    try {
        turned.fit = fitArticulatedPose(turned.character.skeleton, turned.surface.mesh, weights, target, markers, prefit, progress,
                                        &targetTree);
    } catch (const InputError&) {
        return {};  // the turned pose is refused (markers' spread on the moved surface): the first fit stands
    }
    const double before = distanceToTarget(posed.surface.mesh, posed.fit.similarity, target, targetTree, diag);
    const Character refitted = turned.fit.posed
                                   ? poseCharacterBind(turned.character, turned.fit.motion, turned.fit.skinning)
                                   : turned.character;
    WeldedSurface refittedSurface = turned.surface;
    takePosedPositions(refittedSurface, refitted);
    const double after = distanceToTarget(refittedSurface.mesh, turned.fit.similarity, target, targetTree, diag);
    if (!(after < (1.0 - params.margin) * before)) return {};
    // Where far pairs freed a limb, the search must also bring them near: under a robe the surface says little,
    // and a turn the grid found (a thigh 25° out where it is 12°) fits the cloth about as well as the right one.
    if (!farPairs.empty() &&
        !(rmsDistance(markers, farPairs, refittedSurface.mesh, turned.fit.similarity) <= prefit.trustDistance * diag))
        return {};

    // Kept: one fit from the unposed source, as the later stages and the report expect.
    ArticulatedPrefitResult fit = turned.fit;
    fit.motion = composed(turned.fit.motion, composed(search.motion, posed.fit.motion));
    fit.skinning = composed(turned.fit.skinning, composed(search.skinning, posed.fit.skinning));
    fit.turnDegrees = relativeTurns(unposedSkeleton, fit.motion);
    for (int j = 0; j < J; ++j) fit.lengthFactor[j] *= posed.fit.lengthFactor[j];
    fit.rmsBefore = posed.fit.rmsBefore;
    fit.iterations += posed.fit.iterations;
    fit.posed = true;
    fit.warnings.insert(fit.warnings.begin(), posed.fit.warnings.begin(), posed.fit.warnings.end());
    std::vector<std::pair<std::string, double>> out;
    for (int j : search.turned) out.emplace_back(sk.joints[j].name, Eigen::AngleAxisd(search.turns[j]).angle() * 180.0 / M_PI);
    posed.character = refitted;
    posed.surface = std::move(refittedSurface);
    posed.fit = std::move(fit);
    return out;
}

}  // namespace

std::vector<std::pair<std::string, double>> searchUnmarkedLimbs(PosedFit& posed, const Skeleton& unposedSkeleton,
                                                                const std::vector<std::vector<Influence>>& weights,
                                                                const TriMesh& target, const ClosestPointTree& targetTree,
                                                                const MarkerSet& markers, const ArticulatedPrefitParams& prefit,
                                                                const UnmarkedLimbParams& params, const Progress& progress) {
    const Skeleton& sk = posed.character.skeleton;
    const int J = sk.jointCount();
    if (!params.enabled || targetTree.isEmpty() || J == 0 || posed.fit.motion.size() != static_cast<size_t>(J)) return {};
    // The limbs no marker reaches: every pair pins its vertex's dominant joint and the joints above it.
    std::vector<int> pinned;
    for (const MarkerPair& p : markers.pairs) pinned.push_back(p.source);
    std::vector<std::pair<std::string, double>> out =
        searchAndFit(posed, unposedSkeleton, weights, target, targetTree, markers, prefit, params, pinned, {}, progress);
    // Then the limbs whose pairs the fit left far off, alone: every vertex outside them pins.
    std::vector<int> farPairs;
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    const std::vector<char> freed =
        farLimbs(sk, posed.surface.mesh, posed.fit.similarity, weights, markers, params.farPair, diag, farPairs);
    if (farPairs.empty()) return out;
    pinned.clear();
    for (int v = 0; v < static_cast<int>(weights.size()); ++v) {
        const int j = dominantJoint(weights[v], J);
        if (j >= 0 && !freed[j]) pinned.push_back(v);
    }
    const auto more = searchAndFit(posed, unposedSkeleton, weights, target, targetTree, markers, prefit, params, pinned, farPairs, progress);
    out.insert(out.end(), more.begin(), more.end());
    return out;
}

}  // namespace rt
