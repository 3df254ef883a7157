#include "core/pipeline/unmarked_limbs.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/error.h"
#include "core/markers/flip_alignment.h"
#include "core/mesh/skinning.h"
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

}  // namespace

void takePosedPositions(WeldedSurface& surface, const Character& posed) {
    for (int w = 0; w < surface.mesh.vertexCount(); ++w) {
        const int o = surface.originalOf[w];
        const auto m = std::upper_bound(surface.meshOffset.begin(), surface.meshOffset.end(), o) - surface.meshOffset.begin() - 1;
        surface.mesh.V.row(w) = posed.meshes[m].V.row(o - surface.meshOffset[m]);
    }
}

std::vector<std::pair<std::string, double>> searchUnmarkedLimbs(PosedFit& posed, const Skeleton& unposedSkeleton,
                                                                const std::vector<std::vector<Influence>>& weights,
                                                                const TriMesh& target, const ClosestPointTree& targetTree,
                                                                const MarkerSet& markers, const ArticulatedPrefitParams& prefit,
                                                                const UnmarkedLimbParams& params, const Progress& progress) {
    const Skeleton& sk = posed.character.skeleton;
    const int J = sk.jointCount();
    if (!params.enabled || targetTree.isEmpty() || J == 0 || posed.fit.motion.size() != static_cast<size_t>(J)) return {};
    std::vector<int> pinned;
    for (const MarkerPair& p : markers.pairs) pinned.push_back(p.source);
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
    const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
    const double before = distanceToTarget(posed.surface.mesh, posed.fit.similarity, target, targetTree, diag);
    const Character refitted = turned.fit.posed
                                   ? poseCharacterBind(turned.character, turned.fit.motion, turned.fit.skinning)
                                   : turned.character;
    WeldedSurface refittedSurface = turned.surface;
    takePosedPositions(refittedSurface, refitted);
    const double after = distanceToTarget(refittedSurface.mesh, turned.fit.similarity, target, targetTree, diag);
    if (!(after < (1.0 - params.margin) * before)) return {};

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

}  // namespace rt
