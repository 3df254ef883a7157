#include "core/rig/animation_transfer.h"

#include "core/error.h"

namespace rt {

std::vector<Animation> transferAnimations(const Skeleton& source, const Skeleton& target,
                                          const std::vector<Animation>& clips, double legLengthRatio) {
    if (source.jointCount() != target.jointCount())
        throw InputError("<skeleton>", "the transferred skeleton does not match the source skeleton");
    std::vector<Animation> out = clips;
    for (Animation& clip : out) {
        for (JointTrack& track : clip.tracks) {
            if (track.joint < 0 || track.joint >= source.jointCount()) continue;
            const Eigen::Vector3d srcBind = source.joints[track.joint].localBind.block<3, 1>(0, 3);
            const Eigen::Vector3d dstBind = target.joints[track.joint].localBind.block<3, 1>(0, 3);
            double ratio = legLengthRatio;
            if (source.joints[track.joint].parent >= 0)
                ratio = srcBind.norm() > 1e-12 ? dstBind.norm() / srcBind.norm() : 1.0;
            for (auto& key : track.translation) key.value = dstBind + ratio * (key.value - srcBind);
        }
    }
    return out;
}

}  // namespace rt
