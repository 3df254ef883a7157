#include "core/rig/skeleton_transfer.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "core/error.h"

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

/// Rotation taking unit vector a onto unit vector b along the shortest arc.
Eigen::Matrix3d swing(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& H) {
    // R maximising trace(R^T H)
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
    return svd.matrixU() * S * svd.matrixV().transpose();
}

}  // namespace

SkeletonTransferResult transferSkeleton(const Skeleton& sourceSkeleton, const TriMesh& source,
                                        const std::vector<std::vector<Influence>>& sourceWeights,
                                        const TriMesh& target, const CorrespondenceResult& corr,
                                        const std::vector<double>& reliability, const SkeletonTransferParams& params,
                                        const MarkerSet* markers) {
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

    const Eigen::Matrix3d alignLinear0 = corr.alignment.block<3, 3>(0, 0);
    const double alignScale0 = std::cbrt(std::max(alignLinear0.determinant(), 1e-300));
    const bool haveMoved = static_cast<int>(corr.sourceOnTarget.size()) == source.vertexCount();
    std::vector<double> stretchTrust(source.vertexCount(), 1.0);
    if (haveMoved && params.stretchTolerance > 0) {
        const auto adj = vertexAdjacency(source);
        for (int v = 0; v < source.vertexCount(); ++v) {
            double sum = 0;
            int cnt = 0;
            for (int u : adj[v]) {
                const double a = alignScale0 * (source.V.row(v) - source.V.row(u)).norm();
                const double b = (corr.sourceOnTarget[v] - corr.sourceOnTarget[u]).norm();
                if (a <= 0) continue;
                const double l = std::log(std::max(b, 1e-6 * a) / a);
                sum += l * l;
                ++cnt;
            }
            const double d = cnt > 0 ? std::sqrt(sum / cnt) : 0.0;
            stretchTrust[v] = std::exp(-(d * d) / (params.stretchTolerance * params.stretchTolerance));
        }
    }
    // Samples: every trusted target vertex with its source point and the source weights there.
    std::vector<Eigen::Vector3d> s, x;
    std::vector<double> r;
    Eigen::MatrixXd W;  // #samples × J, dense
    {
        std::vector<int> used;
        for (int t = 0; t < target.vertexCount(); ++t) {
            const double rel = reliability.empty() ? 1.0 : reliability[t];
            if (rel <= 0 || !corr.targetToSource[t].isValid()) continue;
            used.push_back(t);
        }
        W.setZero(static_cast<Eigen::Index>(used.size()), J);
        for (size_t i = 0; i < used.size(); ++i) {
            const int t = used[i];
            const SurfacePoint& sp = corr.targetToSource[t];
            s.push_back(evaluate(source, sp));
            x.push_back(target.V.row(t).transpose());
            double st = 0;
            for (int k = 0; k < 3; ++k) st += sp.bary[k] * stretchTrust[source.F(sp.face, k)];
            r.push_back((reliability.empty() ? 1.0 : reliability[t]) * st);
            for (int k = 0; k < 3; ++k)
                for (const Influence& inf : sourceWeights[source.F(sp.face, k)])
                    if (inf.joint >= 0 && inf.joint < J) W(i, inf.joint) += sp.bary[k] * inf.weight;
        }
    }
    // Source vertices where they land on the target: the other direction of the correspondence, which
    // samples the source's side evenly (closest points from the target alone cluster on convex parts).
    if (params.bothDirections && static_cast<int>(corr.sourceOnTarget.size()) == source.vertexCount()) {
        TriMesh moved = source;
        for (int v = 0; v < source.vertexCount(); ++v) moved.V.row(v) = corr.sourceOnTarget[v].transpose();
        const Eigen::MatrixX3d Ns = vertexNormals(source), Nm = vertexNormals(moved);
        const Eigen::Matrix3d A = corr.alignment.block<3, 3>(0, 0);
        const Eigen::Vector3d At = corr.alignment.block<3, 1>(0, 3);
        const double diag = std::max(boundingBoxDiagonal(target.V), 1e-12);
        const double cosMax = std::cos(params.maxNormalAngle * M_PI / 180.0);
        std::vector<int> used;
        for (int v = 0; v < source.vertexCount(); ++v) {
            const Eigen::Vector3d aligned = A * source.V.row(v).transpose() + At;
            if ((aligned - corr.sourceOnTarget[v]).norm() > params.maxDistance * diag) continue;
            const Eigen::Vector3d n1 = (A * Ns.row(v).transpose()).normalized();
            if (n1.dot(Nm.row(v).transpose()) < cosMax) continue;
            used.push_back(v);
        }
        const Eigen::Index first = W.rows();
        W.conservativeResize(first + static_cast<Eigen::Index>(used.size()), J);
        W.bottomRows(static_cast<Eigen::Index>(used.size())).setZero();
        for (size_t i = 0; i < used.size(); ++i) {
            const int v = used[i];
            s.push_back(source.V.row(v).transpose());
            x.push_back(corr.sourceOnTarget[v]);
            r.push_back(stretchTrust[v]);
            for (const Influence& inf : sourceWeights[v])
                if (inf.joint >= 0 && inf.joint < J) W(first + i, inf.joint) += inf.weight;
        }
    }
    const int n = static_cast<int>(s.size());
    if (n == 0) out.warnings.push_back("no trusted correspondence: the skeleton only follows the marker alignment");

    const Eigen::Matrix3d alignLinear = corr.alignment.block<3, 3>(0, 0);
    const double alignScale = std::cbrt(std::max(alignLinear.determinant(), 1e-300));
    const Eigen::Matrix3d alignRot = nearestRotation(alignLinear);

    std::vector<Eigen::Vector3d> p(J), q(J);
    std::vector<Eigen::Matrix3d> dR(J);
    for (int j = 0; j < J; ++j) p[j] = sourceSkeleton.joints[j].globalBind.block<3, 1>(0, 3);
    std::vector<std::vector<int>> children(J);
    for (int j = 0; j < J; ++j)
        if (sourceSkeleton.joints[j].parent >= 0) children[sourceSkeleton.joints[j].parent].push_back(j);

    // The user's marker pairs: source point, target point and normal, source vertex (for its weights).
    struct Marker {
        Eigen::Vector3d s, x, n;
        int vertex;
    };
    std::vector<Marker> marks;
    if (markers && params.markerPull > 0) {
        const Eigen::MatrixX3d Nt = vertexNormals(target);
        for (const MarkerPair& m : markers->pairs)
            if (m.source >= 0 && m.source < source.vertexCount() && m.target >= 0 && m.target < target.vertexCount())
                marks.push_back({source.V.row(m.source).transpose(), target.V.row(m.target).transpose(),
                                 Nt.row(m.target).transpose().normalized(), m.source});
    }
    const double markerSigma = params.markerRadius * std::max(boundingBoxDiagonal(target.V), 1e-12);

    std::vector<Eigen::Vector3d> fs, fx;
    std::vector<double> fw, dist, conf(J, 1.0);
    for (int j = 0; j < J; ++j) {
        const int parent = sourceSkeleton.joints[j].parent;
        // Position: a rigid fit on the samples around the joint (its own and its children's geometry, which
        // move with the joint; Gaussian in the distance to the joint).
        Eigen::VectorXd related = n > 0 ? Eigen::VectorXd(W.col(j)) : Eigen::VectorXd();
        if (n > 0) {
            for (int c : children[j]) related += W.col(c);
        }
        dist.clear();
        for (int i = 0; i < n; ++i)
            if (related[i] > params.minInfluence) dist.push_back((s[i] - p[j]).norm());
        bool placed = false;
        double confidence = 0;
        double scale = 1;
        Eigen::Matrix3d R;
        Eigen::Vector3d t;
        if (static_cast<int>(dist.size()) >= params.kernelNeighbours) {
            std::nth_element(dist.begin(), dist.begin() + (params.kernelNeighbours - 1), dist.end());
            const double sigma = std::max(dist[params.kernelNeighbours - 1], 1e-9);
            fs.clear();
            fx.clear();
            fw.clear();
            double all = 0, trusted = 0;
            for (int i = 0; i < n; ++i) {
                if (related[i] <= params.minInfluence) continue;
                const double d = (s[i] - p[j]).norm();
                if (d > 3 * sigma) continue;
                const double g = related[i] * std::exp(-0.5 * d * d / (sigma * sigma));
                all += g;
                trusted += r[i] * g;
                fs.push_back(s[i]);
                fx.push_back(x[i]);
                fw.push_back(r[i] * g);
            }
            confidence = all > 0 ? trusted / all : 0.0;
            double sw = 0, sw2 = 0;
            for (double w : fw) sw += w, sw2 += w * w;
            if (sw2 > 0 && sw * sw / sw2 >= params.minEffectiveSamples &&
                fitSimilarity(fs, fx, fw, scale, R, t, params.localScale ? 0.0 : alignScale)) {
                q[j] = scale * R * p[j] + t;
                placed = true;
            }
        }
        // Frame: the rotation of the geometry the joint itself drives.
        bool rotated = false;
        fs.clear();
        fx.clear();
        fw.clear();
        for (int i = 0; i < n; ++i)
            if (W(i, j) > params.minInfluence) {
                fs.push_back(s[i]);
                fx.push_back(x[i]);
                fw.push_back(r[i] * W(i, j));
            }
        {
            double sw = 0, sw2 = 0;
            for (double w : fw) sw += w, sw2 += w * w;
            double sc;
            Eigen::Matrix3d Rj;
            Eigen::Vector3d tj;
            if (sw2 > 0 && sw * sw / sw2 >= params.minEffectiveSamples && fitSimilarity(fs, fx, fw, sc, Rj, tj, params.localScale ? 0.0 : alignScale)) {
                dR[j] = Rj;
                rotated = true;
                if (!placed) scale = sc;
            }
        }
        if (!rotated) dR[j] = placed ? R : (parent >= 0 ? dR[parent] : alignRot);
        if (!placed) {
            if (parent >= 0) {
                scale = out.localScale[parent];
                q[j] = q[parent] + scale * dR[parent] * (p[j] - p[parent]);
            } else {
                scale = alignScale;
                q[j] = alignLinear * p[j] + corr.alignment.block<3, 1>(0, 3);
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
        // Where the geometry around the joint is untrusted (a knee under a robe), the surface cannot say
        // where along its bone the joint lies; the user's markers near it can. Each marker the joint (or a
        // child) drives is predicted by the joint's motion; the residual, without its part along the target
        // normal (the clothing's depth), slides the joint along its bone.
        if (!marks.empty() && parent >= 0 && markerSigma > 0) {
            const double pull = params.markerPull * (1.0 - (placed ? std::pow(confidence, params.confidencePower) : 0.0));
            const Eigen::Vector3d bone = q[j] - q[parent];
            if (pull > 0 && bone.norm() > 1e-12) {
                const Eigen::Vector3d axis = bone.normalized();
                double slide = 0, sw = 0;
                for (const Marker& m : marks) {
                    double rel = 0;
                    for (const Influence& inf : sourceWeights[m.vertex])
                        if (inf.joint == j || (inf.joint >= 0 && inf.joint < J && sourceSkeleton.joints[inf.joint].parent == j))
                            rel += inf.weight;
                    if (rel <= params.minInfluence) continue;
                    const double d = alignScale * (m.s - p[j]).norm();
                    if (d > 2 * markerSigma) continue;
                    const double w = rel * std::exp(-0.5 * d * d / (markerSigma * markerSigma));
                    const Eigen::Vector3d res = m.x - (q[j] + scale * dR[j] * (m.s - p[j]));
                    slide += w * (res - res.dot(m.n) * m.n).dot(axis);
                    sw += w;
                }
                // At most half the bone: one wrong pair must not fold the bone back over its parent.
                const double limit = params.markerMaxSlide * bone.norm();
                if (sw > 0) {
                    out.markerSlide[j] = pull * std::clamp(slide / sw, -limit, limit);
                    q[j] += out.markerSlide[j] * axis;
                }
            }
        }
        out.localScale[j] = scale;
        conf[j] = placed ? confidence : 0.0;
        out.placedFromGeometry[j] = placed;
    }

    // A joint less trusted than both its parent and its single child (a knee under a robe, between a hip
    // and a foot that show) is placed across the line between them as in the source: the fit of its few
    // trusted samples drifts sideways with the clothing; its place along the line is kept (markers, fit).
    if (params.chainConfidencePower > 0)
        for (int j = 0; j < J; ++j) {
            const int P = sourceSkeleton.joints[j].parent;
            if (P < 0) continue;
            int C = -1, count = 0;
            for (int c : children[j])
                if (n > 0 && W.col(c).sum() > 0) C = c, ++count;
            if (count != 1 || !(conf[j] < conf[P] && conf[j] < conf[C])) continue;
            const Eigen::Vector3d a = p[P], b = p[C], A = q[P], B = q[C];
            if ((b - a).norm() < 1e-9 || (B - A).norm() < 1e-9) continue;
            const Eigen::Vector3d across = p[j] - (a + (p[j] - a).dot(b - a) / (b - a).squaredNorm() * (b - a));
            const double along = (q[j] - A).dot(B - A) / (B - A).squaredNorm();
            // The offset turns with the whole body (the alignment: a target facing another way), then onto the
            // line; not with the limb's own fitted twist, which is noise (see the frames below).
            const Eigen::Matrix3d turn = swing((alignRot * (b - a)).normalized(), (B - A).normalized()) * alignRot;
            const Eigen::Vector3d sourceLike = A + along * (B - A) + alignScale * (turn * across);
            const Eigen::Vector3d delta = (1.0 - std::pow(conf[j], params.chainConfidencePower)) * (sourceLike - q[j]);
            q[j] += delta;
            // Joints without geometry below it (props, helpers) were placed from it: they move along.
            std::vector<int> stack;
            for (int c : children[j])
                if (c != C) stack.push_back(c);
            while (!stack.empty()) {
                const int k = stack.back();
                stack.pop_back();
                if (out.placedFromGeometry[k]) continue;
                q[k] += delta;
                for (int c : children[k]) stack.push_back(c);
            }
        }

    // Turn each frame so its children stay along their bone axes. Without geometric twist, a frame starts
    // from its parent's turn (the root's from the alignment) and only swings: a fitted twist about the
    // bone is noisy, and any error there turns the whole limb once clips play.
    // The root starts from the alignment's rotation, shrunk like every other turn (a whole-body turn of a
    // degree from the marker/ICP fit would otherwise swing every limb under every clip).
    const auto shrinkTurn = [&](const Eigen::Matrix3d& turn, double zone) -> Eigen::Matrix3d {
        Eigen::AngleAxisd aa(turn);
        const double a0 = zone * M_PI / 180.0;
        const double pw = params.swingDeadZoneSharpness;
        if (a0 > 0 && aa.angle() > 0) { const double r = std::pow(aa.angle() / a0, pw); aa.angle() = aa.angle() * r / (1 + r); }
        return aa.toRotationMatrix();
    };
    const Eigen::Matrix3d rootTurn = shrinkTurn(alignRot, params.swingDeadZone);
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
        Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
        if (dirs.size() == 1) {
            turn = swing(dR[j] * dirs[0].first, dirs[0].second);
        } else if (dirs.size() > 1) {
            // Each child counts by its bone's length: a zero-length helper bone (a horse's femur at its
            // spine) only carries placement noise in its direction.
            Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
            double total = 0;
            for (size_t k = 0; k < dirs.size(); ++k) {
                H += lengths[k] * dirs[k].second * (dR[j] * dirs[k].first).transpose();
                total += lengths[k];
            }
            H += 0.1 * total / dirs.size() * Eigen::Matrix3d::Identity();  // keeps the twist of the starting frame
            turn = nearestRotation(H);
        }
        // Turns of a few degrees are mostly joint-placement noise, and a turned frame turns the whole limb
        // under every clip: shrink small turns (angle a → a·r/(1 + r), r = (a/a0)^k, k = swingDeadZoneSharpness);
        // large ones stay.
        dR[j] = shrinkTurn(turn, params.swingDeadZone) * dR[j];
        // A single child then sits exactly on the (shrunk-turned) bone axis, at its fitted distance.
        if (dirs.size() == 1 && params.snapChildren)
            for (int c : children[j]) {
                const Eigen::Vector3d a = p[c] - p[j];
                if (a.norm() < 1e-9) continue;
                q[c] = q[j] + (q[c] - q[j]).norm() * (dR[j] * a.normalized());
            }
    }

    Skeleton& sk = out.skeleton;
    for (int j = 0; j < J; ++j) {
        Joint& joint = sk.joints[j];
        joint.globalBind.block<3, 3>(0, 0) = dR[j] * sourceSkeleton.joints[j].globalBind.block<3, 3>(0, 0);
        joint.globalBind.block<3, 1>(0, 3) = q[j];
    }
    // Above the roots: turned like the first root, placed so its local translation is unchanged, so clips'
    // root rotations and translations keep their meaning.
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

    // Leg length ratio: the chain from the root to the lowest joint that drives geometry.
    std::vector<bool> drives(J, false);
    for (int j = 0; j < J; ++j)
        for (int i = 0; i < n && !drives[j]; ++i) drives[j] = W(i, j) > 0.5;
    out.legLengthRatio = chainLengthRatio(sourceSkeleton, sk, drives);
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
