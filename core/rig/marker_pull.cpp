#include "core/rig/marker_pull.h"

#include <algorithm>
#include <cmath>

namespace rt {

MarkerPull collectMarkerPull(const TriMesh& source, const TriMesh& target, const MarkerSet* markers,
                             const SkeletonTransferParams& params) {
    MarkerPull out;
    if (markers && params.markerPull > 0) {
        const Eigen::MatrixX3d Nt = vertexNormals(target);
        for (const MarkerPair& m : markers->pairs)
            if (m.source >= 0 && m.source < source.vertexCount() && m.target >= 0 && m.target < target.vertexCount())
                out.anchors.push_back({source.V.row(m.source).transpose(), target.V.row(m.target).transpose(),
                                       Nt.row(m.target).transpose().normalized(), m.source});
    }
    out.sigma = params.markerRadius * std::max(boundingBoxDiagonal(target.V), 1e-12);
    return out;
}

double slideAlongBone(const MarkerPull& markers, const Skeleton& sourceSkeleton,
                      const std::vector<std::vector<Influence>>& sourceWeights, int j, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& parentQ, double scale, const Eigen::Matrix3d& turn, double alignScale,
                      double pull, const SkeletonTransferParams& params, Eigen::Vector3d& q) {
    const int J = sourceSkeleton.jointCount();
    const double markerSigma = markers.sigma;
    const Eigen::Vector3d bone = q - parentQ;
    if (!(pull > 0 && bone.norm() > 1e-12)) return 0.0;
    const Eigen::Vector3d axis = bone.normalized();
    double slide = 0, sw = 0;
    for (const MarkerAnchor& m : markers.anchors) {
        double rel = 0;
        for (const Influence& inf : sourceWeights[m.vertex])
            if (inf.joint == j || (inf.joint >= 0 && inf.joint < J && sourceSkeleton.joints[inf.joint].parent == j))
                rel += inf.weight;
        if (rel <= params.minInfluence) continue;
        const double d = alignScale * (m.s - p).norm();
        if (d > 2 * markerSigma) continue;
        const double w = rel * std::exp(-0.5 * d * d / (markerSigma * markerSigma));
        const Eigen::Vector3d res = m.x - (q + scale * turn * (m.s - p));
        slide += w * (res - res.dot(m.n) * m.n).dot(axis);
        sw += w;
    }
    const double limit = params.markerMaxSlide * bone.norm();
    if (!(sw > 0)) return 0.0;
    const double moved = pull * std::clamp(slide / sw, -limit, limit);
    q += moved * axis;
    return moved;
}

}  // namespace rt
