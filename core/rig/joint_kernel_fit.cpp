#include "core/rig/joint_kernel_fit.h"

#include <algorithm>
#include <cmath>

namespace rt {

std::vector<double> computeStretchTrust(const TriMesh& source, const CorrespondenceResult& corr, double tolerance) {
    const Eigen::Matrix3d alignLinear0 = corr.alignment.block<3, 3>(0, 0);
    const double alignScale0 = std::cbrt(std::max(alignLinear0.determinant(), 1e-300));
    const bool haveMoved = static_cast<int>(corr.sourceOnTarget.size()) == source.vertexCount();
    std::vector<double> trust(source.vertexCount(), 1.0);
    if (haveMoved && tolerance > 0) {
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
            trust[v] = std::exp(-(d * d) / (tolerance * tolerance));
        }
    }
    return trust;
}

JointSamples gatherJointSamples(const TriMesh& source, const std::vector<std::vector<Influence>>& sourceWeights,
                                const TriMesh& target, const CorrespondenceResult& corr,
                                const std::vector<double>& reliability, const SkeletonTransferParams& params,
                                int jointCount) {
    const int J = jointCount;
    const std::vector<double> stretchTrust = computeStretchTrust(source, corr, params.stretchTolerance);
    JointSamples out;
    std::vector<Eigen::Vector3d>& s = out.s;
    std::vector<Eigen::Vector3d>& x = out.x;
    std::vector<double>& r = out.r;
    Eigen::MatrixXd& W = out.W;
    const Eigen::MatrixX3d Ns = vertexNormals(source);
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
            const Eigen::Vector3d nn = interpolateAt(source, Ns, sp);
            out.n.push_back(nn.norm() > 0 ? Eigen::Vector3d(nn.normalized()) : Eigen::Vector3d::Zero());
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
        const Eigen::MatrixX3d Nm = vertexNormals(moved);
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
            out.n.push_back(Ns.row(v).transpose());
            r.push_back(stretchTrust[v]);
            for (const Influence& inf : sourceWeights[v])
                if (inf.joint >= 0 && inf.joint < J) W(first + i, inf.joint) += inf.weight;
        }
    }
    return out;
}

Eigen::Vector3d tangentialTranslation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                                      const std::vector<Eigen::Vector3d>& normal, const std::vector<double>& weight,
                                      double scale, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& full,
                                      double fullWeight) {
    // min Σ wᵢ |Pᵢ (sR fᵢ + t − xᵢ)|² + λ Σwᵢ |t − t_full|², Pᵢ = I − mᵢmᵢᵀ, mᵢ = R nᵢ.
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double sum = 0;
    for (size_t i = 0; i < from.size(); ++i) {
        const Eigen::Vector3d m = rotation * normal[i];
        const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - m * m.transpose();
        M += weight[i] * P;
        b += weight[i] * P * (to[i] - scale * rotation * from[i]);
        sum += weight[i];
    }
    M += fullWeight * sum * Eigen::Matrix3d::Identity();
    b += fullWeight * sum * full;
    const Eigen::Vector3d t = M.ldlt().solve(b);
    return t.allFinite() ? t : full;
}

JointPositionFit fitJointPosition(const JointSamples& samples, int j, const std::vector<int>& children,
                                  const Eigen::Vector3d& p, const SkeletonTransferParams& params, double fixedScale) {
    const int n = samples.count();
    const std::vector<Eigen::Vector3d>& s = samples.s;
    const std::vector<double>& r = samples.r;
    JointPositionFit out;
    Eigen::VectorXd related = n > 0 ? Eigen::VectorXd(samples.W.col(j)) : Eigen::VectorXd();
    if (n > 0) {
        for (int c : children) related += samples.W.col(c);
    }
    std::vector<double> dist;
    for (int i = 0; i < n; ++i)
        if (related[i] > params.minInfluence) dist.push_back((s[i] - p).norm());
    if (static_cast<int>(dist.size()) < params.kernelNeighbours) return out;
    std::nth_element(dist.begin(), dist.begin() + (params.kernelNeighbours - 1), dist.end());
    const double sigma = std::max(dist[params.kernelNeighbours - 1], 1e-9);
    std::vector<Eigen::Vector3d> fs, fx, fn;
    const bool haveNormals = samples.n.size() == s.size();  // samples built without normals: the full fit
    std::vector<double> fw;
    double all = 0, trusted = 0;
    for (int i = 0; i < n; ++i) {
        if (related[i] <= params.minInfluence) continue;
        const double d = (s[i] - p).norm();
        if (d > 3 * sigma) continue;
        const double g = related[i] * std::exp(-0.5 * d * d / (sigma * sigma));
        all += g;
        trusted += r[i] * g;
        fs.push_back(s[i]);
        fx.push_back(samples.x[i]);
        if (haveNormals) fn.push_back(samples.n[i]);
        fw.push_back(r[i] * g);
    }
    out.confidence = all > 0 ? trusted / all : 0.0;
    double sw = 0, sw2 = 0;
    for (double w : fw) sw += w, sw2 += w * w;
    Eigen::Vector3d t;
    if (sw2 > 0 && sw * sw / sw2 >= params.minEffectiveSamples &&
        fitSimilarity(fs, fx, fw, out.scale, out.rotation, t, fixedScale)) {
        if (params.tangentialTranslation > 0 && haveNormals) t = tangentialTranslation(fs, fx, fn, fw, out.scale, out.rotation, t, params.tangentialTranslation);
        out.position = out.scale * out.rotation * p + t;
        out.placed = true;
    }
    return out;
}

bool fitJointFrame(const JointSamples& samples, int j, const SkeletonTransferParams& params, double fixedScale,
                   Eigen::Matrix3d& rotation) {
    std::vector<Eigen::Vector3d> fs, fx;
    std::vector<double> fw;
    for (int i = 0; i < samples.count(); ++i)
        if (samples.W(i, j) > params.minInfluence) {
            fs.push_back(samples.s[i]);
            fx.push_back(samples.x[i]);
            fw.push_back(samples.r[i] * samples.W(i, j));
        }
    double sw = 0, sw2 = 0;
    for (double w : fw) sw += w, sw2 += w * w;
    double sc;
    Eigen::Vector3d tj;
    return sw2 > 0 && sw * sw / sw2 >= params.minEffectiveSamples && fitSimilarity(fs, fx, fw, sc, rotation, tj, fixedScale);
}

}  // namespace rt
