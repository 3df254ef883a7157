#include "core/rig/articulated_prefit.h"

#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/rig/pose_fitter.h"

namespace rt {

ArticulatedPrefitResult fitArticulatedPose(const Skeleton& skeleton, const TriMesh& source,
                                           const std::vector<std::vector<Influence>>& weights,
                                           const TriMesh& target, const MarkerSet& markers,
                                           const ArticulatedPrefitParams& params, const Progress& progress,
                                           const ClosestPointTree* targetTree) {
    const int J = skeleton.jointCount();
    if (static_cast<int>(weights.size()) != source.vertexCount())
        throw InputError("<source>", "skin weights do not match the source surface");
    ArticulatedPrefitResult out;
    out.motion.assign(J, Eigen::Matrix4d::Identity());
    out.skinning = out.motion;
    out.turnDegrees.assign(J, 0.0);
    out.lengthFactor.assign(J, 1.0);
    std::vector<const MarkerPair*> marks;
    for (const MarkerPair& m : markers.pairs)
        if (m.source >= 0 && m.source < source.vertexCount() && m.target >= 0 && m.target < target.vertexCount())
            marks.push_back(&m);
    if (marks.size() < 3) throw InputError("<markers>", "at least 3 marker pairs are needed for the pose fit");
    if (J == 0 || target.faceCount() == 0 || source.faceCount() == 0) return out;
    detail::PoseFitter fitter(skeleton, source, weights, target, marks, params, targetTree);
    if (!fitter.usable()) return out;
    return fitter.run(markerSimilarity(source, target, markers), progress);
}

}  // namespace rt
