#include "core/rig/bone_frames.h"

#include <Eigen/SVD>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace rt {

Eigen::Matrix3d shortestArcRotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& H) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
    return svd.matrixU() * S * svd.matrixV().transpose();
}

Eigen::Matrix3d shrinkTurn(const Eigen::Matrix3d& turn, double zone, double sharpness) {
    Eigen::AngleAxisd aa(turn);
    const double a0 = zone * M_PI / 180.0;
    const double pw = sharpness;
    if (a0 > 0 && aa.angle() > 0) { const double r = std::pow(aa.angle() / a0, pw); aa.angle() = aa.angle() * r / (1 + r); }
    return aa.toRotationMatrix();
}

Eigen::Matrix3d nearestAxisTurn(const Eigen::Matrix3d& turn) {
    // The image of each axis is a signed axis: try the 6 × 4 choices of the first two (the third follows).
    Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
    double bestTrace = -4;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            if (a == b) continue;
            for (int sa : {1, -1})
                for (int sb : {1, -1}) {
                    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
                    P(a, 0) = sa;
                    P(b, 1) = sb;
                    P.col(2) = P.col(0).cross(P.col(1));
                    const double t = (P.transpose() * turn).trace();
                    if (t > bestTrace + 1e-12) {
                        bestTrace = t;
                        best = P;
                    }
                }
        }
    return best;
}

Eigen::Matrix3d shrinkTurnToAxes(const Eigen::Matrix3d& turn, double zone, double sharpness) {
    const Eigen::Matrix3d P = nearestAxisTurn(turn);
    return P * shrinkTurn(P.transpose() * turn, zone, sharpness);
}

Eigen::Matrix3d shrinkTurnToAxes(const Eigen::Matrix3d& turn, double zone, double sharpness, const Eigen::Vector3d& up) {
    const Eigen::Matrix3d P = nearestAxisTurn(turn);
    const Eigen::Matrix3d rest = P.transpose() * turn;
    const Eigen::Vector3d u = up.normalized();
    const Eigen::Matrix3d swing = shortestArcRotation(u, rest * u);  // rest = swing · twist, twist about u
    const Eigen::Matrix3d twist = swing.transpose() * rest;
    return P * shrinkTurn(swing, zone, sharpness) * shrinkTurn(twist, zone, sharpness);
}

namespace {

/// The turn of frame `frame` that takes its children's source directions (first, frame-relative before the
/// turn) onto their target directions (second).
Eigen::Matrix3d childrenTurn(const Eigen::Matrix3d& frame, const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& dirs,
                             const std::vector<double>& lengths) {
    Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
    if (dirs.size() == 1) {
        turn = shortestArcRotation(frame * dirs[0].first, dirs[0].second);
    } else if (dirs.size() > 1) {
        // Each child counts by its bone's length: a zero-length helper bone (a horse's femur at its
        // spine) only carries placement noise in its direction.
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        double total = 0;
        for (size_t k = 0; k < dirs.size(); ++k) {
            H += lengths[k] * dirs[k].second * (frame * dirs[k].first).transpose();
            total += lengths[k];
        }
        H += 0.1 * total / dirs.size() * Eigen::Matrix3d::Identity();  // keeps the twist of the starting frame
        turn = nearestRotation(H);
    }
    return turn;
}

}  // namespace

void swingBoneFrames(const Skeleton& sourceSkeleton, const std::vector<std::vector<int>>& children,
                     const std::vector<Eigen::Vector3d>& p, const Eigen::Matrix3d& alignRot,
                     const SkeletonTransferParams& params, std::vector<Eigen::Vector3d>& q,
                     std::vector<Eigen::Matrix3d>& dR) {
    const int J = sourceSkeleton.jointCount();
    // The root starts from the alignment's rotation, shrunk like every other turn (a whole-body turn of a
    // degree from the marker/ICP fit would otherwise swing every limb under every clip), about the nearest
    // axis turn: a target written facing another axis keeps that turn exactly and loses the same noise. The
    // rest of the turn is shrunk as a swing (a tilt of the up axis, Y) after a twist about it, each by
    // itself: a target turned about the vertical by any angle keeps that turn and loses the tilt's noise.
    const Eigen::Matrix3d rootTurn = shrinkTurnToAxes(alignRot, params.swingDeadZone, params.swingDeadZoneSharpness,
                                                      Eigen::Vector3d::UnitY());
    for (int j = 0; j < J; ++j) {
        if (!params.twistFromGeometry) {
            const int parent = sourceSkeleton.joints[j].parent;
            dR[j] = parent >= 0 ? dR[parent] : rootTurn;
        }
        std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> dirs;
        std::vector<double> lengths;
        for (int c : children[j]) {
            if (!params.swingFrames || (j < static_cast<int>(params.settledFrames.size()) && params.settledFrames[j])) break;
            const Eigen::Vector3d a = p[c] - p[j], b = q[c] - q[j];
            if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
            dirs.emplace_back(a.normalized(), b.normalized());
            lengths.push_back(std::sqrt(a.norm() * b.norm()));
        }
        const Eigen::Matrix3d turn = childrenTurn(dR[j], dirs, lengths);
        dR[j] = shrinkTurn(turn, params.swingDeadZone, params.swingDeadZoneSharpness) * dR[j];
        // A single child then sits exactly on the (shrunk-turned) bone axis, at its fitted distance.
        if (dirs.size() == 1 && params.snapChildren)
            for (int c : children[j]) {
                const Eigen::Vector3d a = p[c] - p[j];
                if (a.norm() < 1e-9) continue;
                q[c] = q[j] + (q[c] - q[j]).norm() * (dR[j] * a.normalized());
            }
    }
}

}  // namespace rt
