#include "core/rig/chain_prior.h"

#include <cmath>

#include "core/rig/bone_frames.h"

namespace rt {

void applyChainPrior(const Skeleton& sourceSkeleton, const std::vector<std::vector<int>>& children,
                     const std::vector<bool>& hasGeometry, const std::vector<double>& conf,
                     const std::vector<bool>& placedFromGeometry, const std::vector<Eigen::Vector3d>& p,
                     const Eigen::Matrix3d& alignRot, double alignScale, double power, std::vector<Eigen::Vector3d>& q) {
    if (!(power > 0)) return;
    const int J = sourceSkeleton.jointCount();
    for (int j = 0; j < J; ++j) {
        const int P = sourceSkeleton.joints[j].parent;
        if (P < 0) continue;
        int C = -1, count = 0;
        for (int c : children[j])
            if (hasGeometry[c]) C = c, ++count;
        if (count != 1 || !(conf[j] < conf[P] && conf[j] < conf[C])) continue;
        const Eigen::Vector3d a = p[P], b = p[C], A = q[P], B = q[C];
        if ((b - a).norm() < 1e-9 || (B - A).norm() < 1e-9) continue;
        const Eigen::Vector3d across = p[j] - (a + (p[j] - a).dot(b - a) / (b - a).squaredNorm() * (b - a));
        const double along = (q[j] - A).dot(B - A) / (B - A).squaredNorm();
        // The offset turns with the whole body (the alignment: a target facing another way), then onto the
        // line; not with the limb's own fitted twist, which is noise (see swingBoneFrames).
        const Eigen::Matrix3d turn = shortestArcRotation((alignRot * (b - a)).normalized(), (B - A).normalized()) * alignRot;
        const Eigen::Vector3d sourceLike = A + along * (B - A) + alignScale * (turn * across);
        const Eigen::Vector3d delta = (1.0 - std::pow(conf[j], power)) * (sourceLike - q[j]);
        q[j] += delta;
        // Joints without geometry below it (props, helpers) were placed from it: they move along.
        std::vector<int> stack;
        for (int c : children[j])
            if (c != C) stack.push_back(c);
        while (!stack.empty()) {
            const int k = stack.back();
            stack.pop_back();
            if (placedFromGeometry[k]) continue;
            q[k] += delta;
            for (int c : children[k]) stack.push_back(c);
        }
    }
}

}  // namespace rt
