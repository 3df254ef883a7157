#include "core/rig/skeleton_transfer.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rig/bone_frames.h"
#include "core/rig/chain_prior.h"
#include "core/rig/joint_kernel_fit.h"
#include "core/rig/marker_pull.h"
#include "core/rig/skeleton_mirror.h"

namespace rt {

bool fitSimilarity(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                   const std::vector<double>& weight, double& scale, Eigen::Matrix3d& rotation,
                   Eigen::Vector3d& translation, double fixedScale) {
    double sum = 0, sum2 = 0;
    Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < from.size(); ++i) {
        sum += weight[i];
        sum2 += weight[i] * weight[i];
        mf += weight[i] * from[i];
        mt += weight[i] * to[i];
    }
    if (sum <= 0 || sum * sum < 3 * sum2) return false;
    mf /= sum;
    mt /= sum;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero(), covFrom = Eigen::Matrix3d::Zero();
    double varFrom = 0;
    for (size_t i = 0; i < from.size(); ++i) {
        const Eigen::Vector3d a = from[i] - mf, b = to[i] - mt;
        cov += weight[i] * b * a.transpose();
        covFrom += weight[i] * a * a.transpose();
        varFrom += weight[i] * a.squaredNorm();
    }
    cov /= sum;
    covFrom /= sum;
    varFrom /= sum;
    if (varFrom <= 0) return false;
    // Collinear samples leave the rotation about their line free.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covFrom);
    if (es.eigenvalues()[1] < 1e-6 * es.eigenvalues()[2]) return false;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
    rotation = svd.matrixU() * S * svd.matrixV().transpose();
    scale = fixedScale > 0 ? fixedScale : (svd.singularValues().asDiagonal() * S).trace() / varFrom;
    if (!(scale > 0) || !std::isfinite(scale)) return false;
    translation = mt - scale * rotation * mf;
    return rotation.allFinite() && translation.allFinite();
}

namespace {

/// The transfer's working state per joint: source positions p, target positions q, frame turns dR, children,
/// and the trusted fraction of each joint's kernel (0 for a joint placed from its parent).
struct JointState {
    std::vector<Eigen::Vector3d> p, q;
    std::vector<Eigen::Matrix3d> dR;
    std::vector<std::vector<int>> children;
    std::vector<double> conf;
};

/// The whole body's motion (the correspondence's alignment): its linear part, scale and nearest rotation.
struct Alignment {
    Eigen::Matrix3d linear;
    Eigen::Vector3d translation;
    double scale;
    Eigen::Matrix3d rotation;
};

/// Places joint j (parents first): its own fit, or its parent's prediction where its geometry is untrusted
/// or too small, then the marker pull along its bone.
void placeJoint(int j, const Skeleton& sourceSkeleton, const std::vector<std::vector<Influence>>& sourceWeights,
                const JointSamples& samples, const MarkerPull& marks, const Alignment& align,
                const SkeletonTransferParams& params, JointState& st, SkeletonTransferResult& out) {
    std::vector<Eigen::Vector3d>& p = st.p;
    std::vector<Eigen::Vector3d>& q = st.q;
    std::vector<Eigen::Matrix3d>& dR = st.dR;
    const int parent = sourceSkeleton.joints[j].parent;
    const double fixedScale = params.localScale ? 0.0 : align.scale;
    // Position: a rigid fit on the samples around the joint (its own and its children's geometry, which
    // move with the joint; Gaussian in the distance to the joint).
    const JointPositionFit fit = fitJointPosition(samples, j, st.children[j], p[j], params, fixedScale);
    const bool placed = fit.placed;
    const double confidence = fit.confidence;
    double scale = fit.scale;
    if (placed) q[j] = fit.position;
    // Frame: the rotation of the geometry the joint itself drives.
    Eigen::Matrix3d Rj;
    const bool rotated = fitJointFrame(samples, j, params, fixedScale, Rj);
    if (rotated) dR[j] = Rj;
    if (!rotated) dR[j] = placed ? fit.rotation : (parent >= 0 ? dR[parent] : align.rotation);
    if (!placed) {
        if (parent >= 0) {
            scale = out.localScale[parent];
            q[j] = q[parent] + scale * dR[parent] * (p[j] - p[parent]);
        } else {
            scale = align.scale;
            q[j] = align.linear * p[j] + align.translation;
        }
    }
    // Where most samples around the joint are untrusted (a skirt over the legs), the few trusted ones
    // may sit on one side: lean on the position predicted from the parent instead.
    if (placed && parent >= 0 && confidence < 1) {
        const Eigen::Vector3d predicted = q[parent] + out.localScale[parent] * dR[parent] * (p[j] - p[parent]);
        const double c = std::pow(confidence, params.confidencePower);
        q[j] = predicted + c * (q[j] - predicted);
        if (rotated) dR[j] = Eigen::Quaterniond(dR[parent]).slerp(c, Eigen::Quaterniond(dR[j])).toRotationMatrix();
    }
    // Where the geometry around the joint is untrusted (a knee under a robe), the user's markers near it say
    // where along its bone the joint lies (see slideAlongBone); the root is not moved.
    if (!marks.anchors.empty() && parent >= 0 && marks.sigma > 0) {
        const double pull = params.markerPull * (1.0 - (placed ? std::pow(confidence, params.confidencePower) : 0.0));
        out.markerSlide[j] = slideAlongBone(marks, sourceSkeleton, sourceWeights, j, p[j], q[parent], scale, dR[j],
                                            align.scale, pull, params, q[j]);
    }
    out.localScale[j] = scale;
    st.conf[j] = placed ? confidence : 0.0;
    out.placedFromGeometry[j] = placed;
}

/// Writes the turned frames and positions into the result's skeleton, and the root's parent transform:
/// turned like the first root, placed so its local translation is unchanged, so clips' root rotations and
/// translations keep their meaning.
void writeBindPose(const Skeleton& sourceSkeleton, const JointState& st, Skeleton& sk) {
    const int J = sourceSkeleton.jointCount();
    const std::vector<Eigen::Vector3d>& q = st.q;
    const std::vector<Eigen::Matrix3d>& dR = st.dR;
    for (int j = 0; j < J; ++j) {
        Joint& joint = sk.joints[j];
        joint.globalBind.block<3, 3>(0, 0) = dR[j] * sourceSkeleton.joints[j].globalBind.block<3, 3>(0, 0);
        joint.globalBind.block<3, 1>(0, 3) = q[j];
    }
    int root = 0;
    while (root < J && sourceSkeleton.joints[root].parent >= 0) ++root;
    if (root < J) {
        const Eigen::Matrix4d srcLocal = sourceSkeleton.rootParent.inverse() * sourceSkeleton.joints[root].globalBind;
        Eigen::Matrix4d rp = sourceSkeleton.rootParent;
        rp.block<3, 3>(0, 0) = dR[root] * sourceSkeleton.rootParent.block<3, 3>(0, 0);
        rp.block<3, 1>(0, 3) = q[root] - rp.block<3, 3>(0, 0) * srcLocal.block<3, 1>(0, 3);
        sk.rootParent = rp;
    }
    sk.updateLocalsFromGlobals();
}

}  // namespace

SkeletonTransferResult transferSkeleton(const Skeleton& sourceSkeleton, const TriMesh& source,
                                        const std::vector<std::vector<Influence>>& sourceWeights,
                                        const TriMesh& target, const CorrespondenceResult& corr,
                                        const std::vector<double>& reliability, const SkeletonTransferParams& params,
                                        const MarkerSet* markers, const SkeletonMirror* mirror, double mirrorDeadZone) {
    const int J = sourceSkeleton.jointCount();
    if (J == 0) throw InputError("<source>", "the source has no skeleton");
    if (static_cast<int>(corr.targetToSource.size()) != target.vertexCount())
        throw InputError("<correspondence>", "the correspondence does not match the target surface");
    if (static_cast<int>(sourceWeights.size()) != source.vertexCount())
        throw InputError("<source>", "skin weights do not match the source surface");

    SkeletonTransferResult out;
    out.skeleton = sourceSkeleton;
    out.localScale.assign(J, 1.0);
    out.placedFromGeometry.assign(J, false);
    out.markerSlide.assign(J, 0.0);

    // Samples: every trusted target vertex with its source point and the source weights there; and source
    // vertices where they land on the target: the other direction of the correspondence, which samples the
    // source's side evenly (closest points from the target alone cluster on convex parts).
    const JointSamples samples = gatherJointSamples(source, sourceWeights, target, corr, reliability, params, J);
    const int n = samples.count();
    if (n == 0) out.warnings.push_back("no trusted correspondence: the skeleton only follows the marker alignment");

    Alignment align;
    align.linear = corr.alignment.block<3, 3>(0, 0);
    align.translation = corr.alignment.block<3, 1>(0, 3);
    align.scale = std::cbrt(std::max(align.linear.determinant(), 1e-300));
    align.rotation = nearestRotation(align.linear);

    JointState st;
    st.p.resize(J);
    st.q.resize(J);
    st.dR.resize(J);
    st.children.resize(J);
    st.conf.assign(J, 1.0);
    for (int j = 0; j < J; ++j) st.p[j] = sourceSkeleton.joints[j].globalBind.block<3, 1>(0, 3);
    for (int j = 0; j < J; ++j)
        if (sourceSkeleton.joints[j].parent >= 0) st.children[sourceSkeleton.joints[j].parent].push_back(j);

    const MarkerPull marks = collectMarkerPull(source, target, markers, params);
    for (int j = 0; j < J; ++j) placeJoint(j, sourceSkeleton, sourceWeights, samples, marks, align, params, st, out);

    std::vector<bool> hasGeometry(J, false);
    for (int c = 0; c < J; ++c) hasGeometry[c] = n > 0 && samples.W.col(c).sum() > 0;
    applyChainPrior(sourceSkeleton, st.children, hasGeometry, st.conf, out.placedFromGeometry, st.p, align.rotation,
                    align.scale, params.chainConfidencePower, st.q);
    if (mirror) symmetriseJoints(*mirror, st.q, mirrorDeadZone);
    swingBoneFrames(sourceSkeleton, st.children, st.p, align.rotation, params, st.q, st.dR);
    writeBindPose(sourceSkeleton, st, out.skeleton);

    // Leg length ratio: the chain from the root to the lowest joint that drives geometry.
    std::vector<bool> drives(J, false);
    for (int j = 0; j < J; ++j)
        for (int i = 0; i < n && !drives[j]; ++i) drives[j] = samples.W(i, j) > 0.5;
    out.legLengthRatio = chainLengthRatio(sourceSkeleton, out.skeleton, drives);
    return out;
}

double chainLengthRatio(const Skeleton& source, const Skeleton& target, const std::vector<bool>& drives) {
    const int J = source.jointCount();
    const auto at = [](const Skeleton& s, int j) { return Eigen::Vector3d(s.joints[j].globalBind.block<3, 1>(0, 3)); };
    int lowest = -1;
    for (int j = 0; j < J && j < static_cast<int>(drives.size()); ++j)
        if (drives[j] && (lowest < 0 || at(source, j).y() < at(source, lowest).y())) lowest = j;
    if (lowest < 0 || target.jointCount() != J) return 1.0;
    double a = 0, b = 0;
    for (int j = lowest; source.joints[j].parent >= 0; j = source.joints[j].parent) {
        const int p = source.joints[j].parent;
        a += (at(source, j) - at(source, p)).norm();
        b += (at(target, j) - at(target, p)).norm();
    }
    return a > 1e-12 ? b / a : 1.0;
}

}  // namespace rt
