#include "core/rig/pose_fitter.h"

#include <algorithm>
#include <cmath>

namespace rt::detail {

PoseFitter::TrustSums PoseFitter::trustSums() {
    const PoseState& st = m_state;
    m_model.set(st.turns, st.logLengths);
    TrustSums out{std::vector<double>(m_J, 0.0), std::vector<double>(m_J, 0.0), std::vector<double>(m_J, 0.0)};
    const double cosMax = std::cos(m_params.trustAngle * M_PI / 180.0);
    for (size_t i = 0; i < m_srcSamples.size(); ++i) {
        const int v = m_srcSamples[i];
        const Eigen::Vector3d x = place(st, v);
        const ClosestPointTree::Hit hit = m_tree->closest(x, i < m_sampleFace.size() ? m_sampleFace[i] : -1);
        const Eigen::Vector3d n = (st.R * m_model.blendedRotation(v) * m_sourceN.row(v).transpose()).normalized();
        bool ok = hit.point.isValid() && std::sqrt(hit.squaredDistance) <= m_params.trustDistance * m_diag;
        if (ok) {
            Eigen::Vector3d nt = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k) nt += hit.point.bary[k] * m_targetN.row(m_target.F(hit.point.face, k)).transpose();
            ok = nt.norm() > 0 && nt.normalized().dot(n) >= cosMax;
        }
        const bool under = !ok && hit.point.isValid() && (x - hit.position).dot(m_targetFaceN.row(hit.point.face).transpose()) < 0;
        for (const Influence& inf : m_weights[v])
            if (inf.joint >= 0 && inf.joint < m_J) {
                out.all[inf.joint] += inf.weight;
                if (ok) out.trusted[inf.joint] += inf.weight;
                if (under) out.under[inf.joint] += inf.weight;
            }
    }
    return out;
}

std::vector<double> PoseFitter::trustedFraction(const TrustSums& t) const {
    std::vector<double> c(m_J, -1.0);
    for (int j = 0; j < m_J; ++j) c[j] = t.fraction(j);
    return c;
}

std::vector<double> PoseFitter::lengthEvidence() {
    std::vector<double> out(m_J, 0.0);
    findResiduals();
    std::vector<Eigen::Matrix3d> parentRot;
    const NormalEquations ne = normalEquations(m_params.bindPrior, true, parentRot);
    const std::vector<bool> active = activeUnknowns(true);
    std::vector<int> index(m_unknowns, -1);
    int n = 0;
    for (int i = 0; i < m_unknowns; ++i)
        if (active[i]) index[i] = n++;
    Eigen::MatrixXd A(n, n);
    for (int a = 0; a < m_unknowns; ++a)
        for (int b = 0; b < m_unknowns; ++b)
            if (index[a] >= 0 && index[b] >= 0) A(index[a], index[b]) = ne.H(a, b);
    A.diagonal().array() += 1e-12;
    const Eigen::MatrixXd Ainv = A.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
    m_model.set(m_state.turns, m_state.logLengths);
    double data = 0;
    for (const Residual& r : m_residuals) {
        const double d = r.dir.dot(place(m_state, r.vertex) - r.y) / m_diag;
        data += r.weight * d * d;
    }
    // The whole set: ℓᵀ ((H⁻¹)_LL)⁻¹ ℓ.
    std::vector<int> ks;
    std::vector<double> ls;
    for (int j : m_model.freeJoints())
        if (m_model.lengthVarOf(j) >= 0 && index[lengthIndex(j)] >= 0) {
            ks.push_back(index[lengthIndex(j)]);
            ls.push_back(m_state.logLengths[j]);
        }
    if (!ks.empty() && data > 0) {
        const int m = static_cast<int>(ks.size());
        Eigen::MatrixXd S(m, m);
        Eigen::VectorXd l(m);
        for (int a = 0; a < m; ++a) {
            l[a] = ls[a];
            for (int b = 0; b < m; ++b) S(a, b) = Ainv(ks[a], ks[b]);
        }
        m_setEvidence = l.dot(S.ldlt().solve(l)) / data;
    }
    for (int j : m_model.freeJoints()) {
        if (m_model.lengthVarOf(j) < 0 || index[lengthIndex(j)] < 0) continue;
        const int k = index[lengthIndex(j)];
        const double l = m_state.logLengths[j];
        out[j] = Ainv(k, k) > 0 && data > 0 ? l * l / Ainv(k, k) / data : 0.0;
    }
    return out;
}

PoseFitter::HiddenTops PoseFitter::hiddenChains() {
    const TrustSums& at = m_decided;
    const auto hidden = [&](int j) { return j >= 0 && at.all[j] > 0 && at.trusted[j] < m_params.minTrusted * at.all[j]; };
    const auto below = [&](int k, int j) {  // k lies below j
        for (int p = m_sk.joints[k].parent; p >= 0; p = m_sk.joints[p].parent)
            if (p == j) return true;
        return false;
    };
    HiddenTops out;
    std::vector<bool>& top = out.top;
    top.assign(m_J, false);
    out.pairs.assign(m_J, {});
    std::vector<bool> inChain(m_J, false);
    if (at.all.empty()) return out;
    const auto dominant = [&](int v) { return dominantJoint(m_weights[v], m_J); };
    // Per candidate top: the hand-placed marker pairs on the trusted geometry below it (a foot below a leg in
    // a skirt). A suggested pair (it has a confidence) was placed by the suggestion's own pose: it says nothing
    // of a turn that pose did not find.
    std::vector<std::vector<const MarkerPair*>> pairsBelow(m_J);
    std::vector<bool> candidate(m_J, false);
    for (int j : m_model.freeJoints()) {
        const double untrusted = at.all[j] - at.trusted[j];
        if (!hidden(j) || hidden(m_sk.joints[j].parent) || at.under[j] < m_params.minTrusted * untrusted) continue;
        candidate[j] = true;
        for (const MarkerPair* m : m_marks) {
            if (m->suggested || m->confidence >= 0) continue;
            const int d = dominant(m->source);
            if (d >= 0 && !hidden(d) && below(d, j)) pairsBelow[j].push_back(m);
        }
    }
    // A top turns when those pairs lie more than trustDistance off (RMS), a top and its mirror joint together
    // (one decision for both legs of a symmetric rig).
    bool any = false;
    for (int j : m_model.freeJoints()) {
        if (!candidate[j]) continue;
        const int mj = m_symmetry.found ? m_symmetry.mirror[j] : j;
        std::vector<const MarkerPair*> pairs = pairsBelow[j];
        if (mj != j && mj >= 0 && candidate[mj]) pairs.insert(pairs.end(), pairsBelow[mj].begin(), pairsBelow[mj].end());
        top[j] = !pairs.empty() && pairResidual(pairs) > m_params.trustDistance * m_diag;
        out.pairs[j] = pairsBelow[j];
        any = any || top[j];
    }
    if (!any) return out;
    // A joint is in a chain when it and every joint up to the chain's top are hidden (parents come first in
    // no guaranteed order: walk up).
    for (int j = 0; j < m_J; ++j) {
        int a = j;
        while (a >= 0 && hidden(a) && !top[a]) a = m_sk.joints[a].parent;
        inChain[j] = a >= 0 && top[a] && hidden(j);
    }
    m_hiddenVertex.assign(m_source.vertexCount(), 0);
    for (int v = 0; v < m_source.vertexCount(); ++v) {
        const int d = dominant(v);
        m_hiddenVertex[v] = d >= 0 && inChain[d];
    }
    return out;
}

double PoseFitter::pairResidual(const std::vector<const MarkerPair*>& pairs) {
    m_model.set(m_state.turns, m_state.logLengths);
    double sum = 0;
    for (const MarkerPair* m : pairs) sum += (place(m_state, m->source) - m_target.V.row(m->target).transpose()).squaredNorm();
    return pairs.empty() ? 0.0 : std::sqrt(sum / pairs.size());
}

bool PoseFitter::reviveHiddenTops(ArticulatedPrefitResult& out, double& rms) {
    const PoseState before = m_state;
    const std::vector<bool> selectedBefore = m_selected;
    const double muBefore = m_mu;
    const HiddenTops tops = hiddenChains();
    const std::vector<bool>& top = tops.top;
    bool any = false;
    for (int j : m_model.freeJoints())
        if (top[j]) m_selected[j] = true, any = true;
    if (!any) return false;
    m_mu = 1e-4;
    const double revived = refine(m_params.finalIterations, out, rms);
    bool ok = true;
    for (int j : m_model.freeJoints())
        if (top[j]) ok = ok && pairResidual(tops.pairs[j]) <= m_params.trustDistance * m_diag;
    if (!ok) {
        m_state = before;
        m_selected = selectedBefore;
        m_mu = muBefore;
        m_hiddenVertex.clear();
        return false;
    }
    rms = revived;
    return true;
}

bool PoseFitter::mirrored(int j, const std::vector<double>& probed) const {
    const int m = m_symmetry.found ? m_symmetry.mirror[j] : j;
    return m != j && m_model.lengthVarOf(m) >= 0 && std::abs(probed[j] - probed[m]) <= std::log1p(m_params.lengthZone);
}

bool PoseFitter::decide(ArticulatedPrefitResult& out) {
    const std::vector<double> evidence = m_params.lengthsProbed ? lengthEvidence() : std::vector<double>(m_J, 1e300);
    m_probing = false;
    out.frameTrusted.assign(m_J, false);
    m_decided = m_params.minTrusted > 0 ? trustSums() : TrustSums{};
    const std::vector<double> c = m_params.minTrusted > 0 ? trustedFraction(m_decided) : std::vector<double>(m_J, 1.0);
    const auto trustedJoint = [&](int j) { return c[j] < 0 || c[j] >= m_params.minTrusted; };
    bool any = false;
    const std::vector<double> probed = m_state.logLengths;
    for (int j : m_model.freeJoints()) {
        out.frameTrusted[j] = c[j] >= m_params.minTrusted;
        if (c[j] >= 0 && !out.frameTrusted[j]) m_selected[j] = false;
        if (!m_selected[j]) m_state.turns[j] = Eigen::Matrix3d::Identity();
        if ((!trustedJoint(j) || !trustedJoint(m_sk.joints[j].parent)) && !(!m_params.lengthTrust && mirrored(j, probed)))
            m_lengthSelected[j] = false;
        if (m_params.lengthsProbed &&
            (std::abs(m_state.logLengths[j]) <= std::log1p(m_params.lengthZone) * m_params.lengthSelection ||
             evidence[j] < m_params.lengthEvidence || m_setEvidence < m_params.lengthSetEvidence))
            m_lengthSelected[j] = false;
        if (!m_lengthSelected[j]) m_state.logLengths[j] = 0.0;
        any = any || m_selected[j] || m_lengthSelected[j];
    }
    // Nothing kept: the similarity goes back to what it was before the probe moved it with the lengths.
    if (!any && m_params.lengthsProbed) {
        m_state.s = m_selected0.s;
        m_state.R = m_selected0.R;
        m_state.t = m_selected0.t;
    }
    return any;
}

void PoseFitter::finish(ArticulatedPrefitResult& out) {
    out.turnDegrees.assign(m_J, 0.0);
    out.lengthFactor.assign(m_J, 1.0);
    for (int j : m_model.freeJoints()) {
        if (!m_selected[j]) m_state.turns[j] = Eigen::Matrix3d::Identity();
        if (!m_lengthSelected[j]) m_state.logLengths[j] = 0.0;
        Eigen::AngleAxisd aa(m_state.turns[j]);
        aa.angle() = shrinkValue(aa.angle(), m_params.deadZone * M_PI / 180.0, m_params.deadZoneSharpness);
        m_state.turns[j] = aa.toRotationMatrix();
        const double l = m_state.logLengths[j];
        m_state.logLengths[j] = std::copysign(shrinkValue(std::abs(l), std::log1p(m_params.lengthZone), m_params.deadZoneSharpness), l);
        out.turnDegrees[j] = aa.angle() * 180.0 / M_PI;
        out.lengthFactor[j] = std::exp(m_state.logLengths[j]);
        out.posed = out.posed || aa.angle() > 1e-9 || std::abs(m_state.logLengths[j]) > 1e-9;
    }
    m_model.set(m_state.turns, m_state.logLengths);
    out.motion = m_model.motion();
    out.skinning = m_model.skinning();
    out.similarity.setIdentity();
    out.similarity.block<3, 3>(0, 0) = m_state.s * m_state.R;
    out.similarity.block<3, 1>(0, 3) = m_state.t;
}

}  // namespace rt::detail
