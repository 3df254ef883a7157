#include "core/rig/pose_fitter.h"

#include <algorithm>
#include <cmath>

#include "core/correspondence/correspondence.h"

namespace rt::detail {

namespace {

Eigen::Matrix3d rotationOf(const Eigen::Vector3d& w) {
    const double a = w.norm();
    if (a < 1e-300) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

std::vector<int> strided(int count, int maxSamples) {
    std::vector<int> out;
    const int stride = std::max(1, (count + maxSamples - 1) / std::max(1, maxSamples));
    for (int i = 0; i < count; i += stride) out.push_back(i);
    return out;
}

}  // namespace

PoseFitter::PoseFitter(const Skeleton& skeleton, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
           const TriMesh& target, const std::vector<const MarkerPair*>& marks, const ArticulatedPrefitParams& params,
           const ClosestPointTree* targetTree)
    : m_sk(skeleton), m_source(source), m_weights(weights), m_target(target), m_marks(marks), m_params(params),
      m_model(skeleton, source, weights, params.fitLengths), m_J(skeleton.jointCount()) {
    m_diag = boundingBoxDiagonal(target.V);
    if (targetTree && !targetTree->isEmpty()) m_tree = targetTree;  // the caller's, of this same surface
    else m_ownTree.build(target);
    m_targetFaceN.resize(target.faceCount(), 3);
    for (int f = 0; f < target.faceCount(); ++f) {
        const Eigen::Vector3d a = target.V.row(target.F(f, 0)), b = target.V.row(target.F(f, 1)), c = target.V.row(target.F(f, 2));
        const Eigen::Vector3d n = (b - a).cross(c - a);
        m_targetFaceN.row(f) = (n.norm() > 0 ? n.normalized() : n).transpose();
    }
    m_sourceN = vertexNormals(source);
    m_targetN = vertexNormals(target);
    m_srcSamples = strided(source.vertexCount(), params.maxSamples);
    m_dstSamples = strided(target.vertexCount(), params.maxSamples);
    m_unknowns = 7 + 3 * m_model.freeCount() + m_model.lengthCount();
    m_boneAxis = boneAxes(m_sk, m_weights);
    m_selected.assign(m_J, true);
    m_lengthSelected.assign(m_J, true);
    m_symmetry = findJointSymmetry(skeleton);
}

ArticulatedPrefitResult PoseFitter::run(const Eigen::Matrix4d& start, const Progress& progress) {
    ArticulatedPrefitResult out;
    m_state.s = std::cbrt(start.block<3, 3>(0, 0).determinant());
    m_state.R = start.block<3, 3>(0, 0) / m_state.s;
    m_state.t = start.block<3, 1>(0, 3);
    m_state.turns.assign(m_J, Eigen::Matrix3d::Identity());
    m_state.logLengths.assign(m_J, 0.0);
    const int selectRound = m_params.globalIterations + m_params.annealIterations;
    const int total = selectRound + m_params.finalIterations;
    double firstRms = -1, rms = 0;
    for (int round = 0; round < total; ++round) {
        progress.update(static_cast<double>(round) / total, "pose fit");
        if (round == selectRound && !select()) break;
        rms = findResiduals();
        if (firstRms < 0) firstRms = rms;
        step(round >= m_params.globalIterations, priorOf(round), round >= selectRound);
        ++out.iterations;
    }
    // The model is chosen (trust); the kept unknowns are refined once more without those dropped, so a
    // turn does not keep what it made up for a dropped length (or the other way round).
    m_mu = 1e-4;
    bool kept = decide(out);
    if (kept) rms = refine(m_params.finalIterations, out, rms);
    if (m_params.hiddenChainTop && reviveHiddenTops(out, rms)) kept = true;
    if (kept) {
        if (m_params.pruneRounds > 0) rms = prune(out);
        if (m_params.refitAfterZones && dropInZones()) {
            m_mu = 1e-4;  // a new model: the damping starts again, as after decide()
            rms = refine(m_params.finalIterations, out, rms);
        }
    }
    finish(out);
    out.lengthSetEvidence = m_setEvidence;
    out.rmsBefore = std::max(firstRms, 0.0);
    out.rmsAfter = rms;
    progress.update(1.0, "pose fit");
    return out;
}

double PoseFitter::priorOf(int round) const {
    const int selectRound = m_params.globalIterations + m_params.annealIterations;
    if (round >= selectRound) return m_params.bindPrior;
    const int k = round - m_params.globalIterations;
    const int n = m_params.annealIterations;
    const double f = n > 1 ? static_cast<double>(std::max(k, 0)) / (n - 1) : 1.0;
    return m_params.bindPriorStart * std::pow(m_params.selectionPrior / m_params.bindPriorStart, std::min(f, 1.0));
}

double PoseFitter::findResiduals() {
    m_model.set(m_state.turns, m_state.logLengths);
    const size_t n = m_srcSamples.size();
    m_posed.resize(n);
    m_posedN.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const int v = m_srcSamples[i];
        m_posed[i] = place(m_state, v);
        m_posedN[i] = (m_state.R * m_model.blendedRotation(v) * m_sourceN.row(v).transpose()).normalized();
    }
    m_residuals.clear();
    const double cosMax = std::cos(m_params.maxNormalAngle * M_PI / 180.0);
    const auto robust = [&](double r) {
        const double u = r / m_params.robustScale;
        return 1.0 / ((1 + u * u) * (1 + u * u));
    };
    double sumSq = 0;
    int counted = 0;
    std::vector<ClosestPointTree::Hit> hits(n);  // the queries in parallel, the sums below in sample order
    // Each sample's last face is the hint of its next query (the pose moves little between rounds): less work,
    // the same answers (ClosestPointTree: a hint never changes one).
    m_sampleFace.resize(n, -1);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < static_cast<int>(n); ++i) {
        hits[i] = m_tree->closest(m_posed[i], m_sampleFace[i]);
        m_sampleFace[i] = hits[i].point.face;
    }
    const auto hidden = [&](int i) { return !m_hiddenVertex.empty() && m_hiddenVertex[m_srcSamples[i]]; };
    for (size_t i = 0; i < n; ++i) {
        const ClosestPointTree::Hit& hit = hits[i];
        if (!hit.point.isValid() || hidden(static_cast<int>(i))) continue;
        const Eigen::Vector3d nt = m_targetFaceN.row(hit.point.face);
        if (nt.dot(m_posedN[i]) < cosMax) continue;
        const double dist = std::sqrt(hit.squaredDistance) / m_diag;
        sumSq += dist * dist;
        ++counted;
        m_residuals.push_back({m_srcSamples[i], nt, hit.position, robust(dist) / n});
    }
    if (m_params.targetToSource) {
        m_grid.build(m_posed, std::max(0.02 * m_diag, 1e-12));
        for (int v : m_dstSamples) {
            const Eigen::Vector3d y = m_target.V.row(v).transpose();
            const int i = m_grid.nearest(y, 0.1 * m_diag);
            if (i < 0 || hidden(i) || m_posedN[i].dot(m_targetN.row(v).transpose()) < cosMax) continue;
            const double dist = (m_posed[i] - y).norm() / m_diag;
            sumSq += dist * dist;
            ++counted;
            m_residuals.push_back({m_srcSamples[i], m_posedN[i], y, robust(dist) / m_dstSamples.size()});
        }
    }
    const double markerCount = m_params.markerMeanCap > 0 ? std::min<double>(m_marks.size(), m_params.markerMeanCap)
                                                           : static_cast<double>(m_marks.size());
    for (const MarkerPair* m : m_marks) {
        const Eigen::Vector3d y = m_target.V.row(m->target).transpose();
        sumSq += (place(m_state, m->source) - y).squaredNorm() / (m_diag * m_diag);
        ++counted;
        for (int a = 0; a < 3; ++a)
            m_residuals.push_back({m->source, Eigen::Vector3d::Unit(a), y, m_params.markerWeight / markerCount});
    }
    m_centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : m_posed) m_centre += p;
    m_centre /= std::max<size_t>(1, n);
    return counted > 0 ? std::sqrt(sumSq / counted) : 0.0;
}

double PoseFitter::lengthPrior(double lambda, bool refining) const {
    return refining && (m_probing || m_params.lengthPriorKept) ? std::max(lambda, m_params.lengthProbePrior) : lambda;
}

double PoseFitter::priorScale(int j) const {
    return j < static_cast<int>(m_params.jointPriorScale.size()) ? m_params.jointPriorScale[j] : 1.0;
}

Eigen::Vector3d PoseFitter::priorCentre(int j) const {
    return j < static_cast<int>(m_params.jointPriorCentre.size()) ? m_params.jointPriorCentre[j] : Eigen::Vector3d::Zero();
}

double PoseFitter::priorEnergy(const PoseState& st, double lambda, double twist, bool refining) const {
    const double l = lengthPrior(lambda, refining);
    double e = 0;
    for (int j : m_model.freeJoints()) {
        const Eigen::AngleAxisd aa(st.turns[j]);
        const Eigen::Vector3d theta = aa.angle() * aa.axis(), off = theta - priorCentre(j);
        e += lambda * priorScale(j) * off.squaredNorm() + twist * std::pow(m_boneAxis[j].dot(theta), 2) +
             l * st.logLengths[j] * st.logLengths[j];
    }
    return e;
}

double PoseFitter::energyOf(const PoseState& st, double lambda, double twist, bool refining) {
    m_model.set(st.turns, st.logLengths);
    double e = 0;
    for (const Residual& r : m_residuals) {
        const double d = r.dir.dot(place(st, r.vertex) - r.y) / m_diag;
        e += r.weight * d * d;
    }
    return e + priorEnergy(st, lambda, twist, refining);
}

double PoseFitter::twistOf(bool refining) const {
    return refining && m_params.twistOnlyWhileSelecting ? 0.0 : m_params.twistPrior;
}

NormalEquations PoseFitter::normalEquations(double lambda, bool refining, std::vector<Eigen::Matrix3d>& parentRot) {
    const double twist = twistOf(refining);
    m_model.set(m_state.turns, m_state.logLengths);
    const int K = m_model.freeCount();
    const auto lenIndex = [&](int j) { return lengthIndex(j); };
    NormalEquations ne(m_unknowns);
    std::vector<std::pair<int, Eigen::Vector3d>> lever, lengthLever;
    std::vector<std::pair<int, double>> row;
    for (const Residual& r : m_residuals) {
        const Eigen::Vector3d x = m_state.s * m_state.R * m_model.pose(r.vertex, &lever, &lengthLever) + m_state.t;
        const Eigen::Vector3d rel = (x - m_centre) / m_diag;
        row.clear();
        const Eigen::Vector3d rot = rel.cross(r.dir);
        for (int a = 0; a < 3; ++a) row.emplace_back(a, rot[a]);
        row.emplace_back(3, r.dir.dot(rel));
        for (int a = 0; a < 3; ++a) row.emplace_back(4 + a, r.dir[a]);
        const Eigen::Vector3d d = m_state.s * m_state.R.transpose() * r.dir;
        for (const auto& [k, y] : lever) {
            const Eigen::Vector3d c = y.cross(d) / m_diag;
            for (int a = 0; a < 3; ++a) row.emplace_back(7 + 3 * k + a, c[a]);
        }
        for (const auto& [m, z] : lengthLever) row.emplace_back(7 + 3 * K + m, d.dot(z) / m_diag);
        ne.add(r.weight, r.dir.dot(x - r.y) / m_diag, row);
    }
    ne.finish();
    // The priors: θ_j = log D_j changes by R_pᵀ ω under a turn ω; ℓ_j by δℓ.
    parentRot.assign(m_J, Eigen::Matrix3d::Identity());
    for (int j : m_model.freeJoints()) {
        parentRot[j] = m_model.parentRotation(j);
        const Eigen::AngleAxisd aa(m_state.turns[j]);
        const Eigen::Vector3d theta = aa.angle() * aa.axis(), off = theta - priorCentre(j);
        const int ok = 7 + 3 * m_model.varOf(j);
        const Eigen::Vector3d a = parentRot[j] * m_boneAxis[j];
        const double turnPrior = lambda * priorScale(j);  // pulls `off` to 0
        ne.H.block<3, 3>(ok, ok) += turnPrior * Eigen::Matrix3d::Identity() + twist * a * a.transpose();
        ne.g.segment<3>(ok) += turnPrior * parentRot[j] * off + twist * a * m_boneAxis[j].dot(theta);
        if (m_model.lengthVarOf(j) >= 0) {
            const double l = lengthPrior(lambda, refining);
            ne.H(lenIndex(j), lenIndex(j)) += l;
            ne.g[lenIndex(j)] += l * m_state.logLengths[j];
        }
    }
    return ne;
}

std::vector<bool> PoseFitter::activeUnknowns(bool jointsFree) const {
    std::vector<bool> active(m_unknowns, true);
    for (int j : m_model.freeJoints()) {
        const bool turnFree = jointsFree && m_selected[j];
        for (int a = 0; a < 3; ++a) active[7 + 3 * m_model.varOf(j) + a] = turnFree;
        if (m_model.lengthVarOf(j) >= 0) active[lengthIndex(j)] = jointsFree && m_lengthSelected[j];
    }
    return active;
}

void PoseFitter::step(bool jointsFree, double lambda, bool refining) {
    const double twist = twistOf(refining);
    std::vector<Eigen::Matrix3d> parentRot;
    const NormalEquations ne = normalEquations(lambda, refining, parentRot);
    const std::vector<bool> active = activeUnknowns(jointsFree);
    const double e0 = energyOf(m_state, lambda, twist, refining);
    for (int attempt = 0; attempt < 8; ++attempt) {
        const Eigen::VectorXd delta = ne.solve(active, m_mu);
        if (!delta.allFinite()) return;
        PoseState next = m_state;
        const Eigen::Matrix3d Rg = rotationOf(delta.head<3>());
        const double es = std::exp(std::clamp(delta[3], -0.5, 0.5));
        next.t = es * Rg * (m_state.t - m_centre) + m_centre + delta.segment<3>(4) * m_diag;
        next.R = Rg * m_state.R;
        next.s = m_state.s * es;
        for (int j : m_model.freeJoints()) {
            next.turns[j] = rotationOf(parentRot[j].transpose() * delta.segment<3>(7 + 3 * m_model.varOf(j))) * m_state.turns[j];
            if (m_model.lengthVarOf(j) >= 0) next.logLengths[j] += std::clamp(delta[lengthIndex(j)], -0.3, 0.3);
        }
        const double e1 = energyOf(next, lambda, twist, refining);
        if (e1 < e0) {
            m_state = std::move(next);
            m_mu = std::max(m_mu / 3, 1e-9);
            return;
        }
        m_mu *= 4;
    }
}

std::pair<double, double> PoseFitter::freshEnergy() {
    const double rms = findResiduals();
    return {energyOf(m_state, m_params.bindPrior, twistOf(true), true), rms};
}

double PoseFitter::refine(int rounds, ArticulatedPrefitResult& out, double rms) {
    for (int round = 0; round < rounds; ++round) {
        rms = findResiduals();
        step(true, m_params.bindPrior, true);
        ++out.iterations;
    }
    return rms;
}

bool PoseFitter::dropInZones() {
    bool any = false;
    for (int j : m_model.freeJoints()) {
        const double angle = m_selected[j] ? Eigen::AngleAxisd(m_state.turns[j]).angle() : 0.0;
        const double length = m_lengthSelected[j] ? std::abs(m_state.logLengths[j]) : 0.0;
        const bool turn = angle > 0 && angle < m_params.deadZone * M_PI / 180.0;
        const bool stretch = length > 0 && length < std::log1p(m_params.lengthZone);
        if (turn) m_selected[j] = false, m_state.turns[j].setIdentity();
        if (stretch) m_lengthSelected[j] = false, m_state.logLengths[j] = 0.0;
        any = any || turn || stretch;
    }
    return any;
}

double PoseFitter::prune(ArticulatedPrefitResult& out) {
    auto [energy, rms] = freshEnergy();
    std::vector<std::pair<double, int>> order;
    for (int j : m_model.freeJoints())
        if (m_selected[j]) order.emplace_back(Eigen::AngleAxisd(m_state.turns[j]).angle(), j);
    std::sort(order.begin(), order.end());
    for (const auto& [angle, j] : order) {
        if (angle <= 0) continue;
        const PoseState kept = m_state;
        const double keptMu = m_mu;
        m_selected[j] = false;
        m_state.turns[j] = Eigen::Matrix3d::Identity();
        refine(m_params.pruneRounds, out, 0.0);  // the energy and RMS from freshEnergy below
        const auto [e, r] = freshEnergy();
        if (e <= energy) {
            energy = e;
            rms = r;
        } else {
            m_selected[j] = true;
            m_state = kept;
            m_mu = keptMu;
        }
    }
    return rms;
}

bool PoseFitter::select() {
    bool any = false;
    for (int j : m_model.freeJoints()) {
        const Eigen::AngleAxisd aa(m_state.turns[j]);
        m_selected[j] = shrinkValue(aa.angle(), m_params.selectionZone * M_PI / 180.0, m_params.deadZoneSharpness) > 1e-9;
        if (!m_selected[j]) m_state.turns[j] = Eigen::Matrix3d::Identity();
        const double zone = std::log1p(m_params.lengthZone);
        m_lengthSelected[j] = m_model.lengthVarOf(j) >= 0 &&
                              (m_params.lengthsProbed || std::abs(m_state.logLengths[j]) > zone * m_params.lengthSelection);
        if (!m_lengthSelected[j]) m_state.logLengths[j] = 0.0;
        any = any || m_selected[j] || m_lengthSelected[j];
    }
    m_selected0 = m_state;
    return any;
}

}  // namespace rt::detail
