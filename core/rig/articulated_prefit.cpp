#include "core/rig/articulated_prefit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/mesh/point_grid.h"
#include "core/rig/articulated_pose.h"
#include "core/rig/joint_symmetry.h"
#include "core/rig/normal_equations.h"

namespace rt {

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

/// One residual of a round, its closest point fixed: dir · (x(sample) − y), x the posed aligned sample.
struct Residual {
    int vertex;            ///< source (welded) vertex
    Eigen::Vector3d dir;   ///< unit direction (plane normal, or an axis for markers)
    Eigen::Vector3d y;     ///< target point
    double weight;
};

/// The pose state: similarity x = s R v' + t, the joints' turns and log bone lengths.
struct PoseState {
    double s = 1;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    std::vector<Eigen::Matrix3d> turns;
    std::vector<double> logLengths;
};

/// Shrinks a value a ≥ 0 below about `zone`: a·r/(1 + r), r = (a/zone)^k.
double shrinkValue(double a, double zone, double sharpness) {
    if (zone <= 0 || a <= 0) return a;
    const double r = std::pow(a / zone, sharpness);
    return a * r / (1 + r);
}

/// The fit (see fitArticulatedPose): state, schedule and the steps of one round.
class PoseFitter {
public:
    PoseFitter(const Skeleton& skeleton, const TriMesh& source, const std::vector<std::vector<Influence>>& weights,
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
    bool usable() const { return m_diag > 0 && !m_tree->isEmpty(); }

    ArticulatedPrefitResult run(const Eigen::Matrix4d& start, const Progress& progress) {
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
        if (decide(out)) {
            rms = refine(m_params.finalIterations, out, rms);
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

private:
    double priorOf(int round) const {
        const int selectRound = m_params.globalIterations + m_params.annealIterations;
        if (round >= selectRound) return m_params.bindPrior;
        const int k = round - m_params.globalIterations;
        const int n = m_params.annealIterations;
        const double f = n > 1 ? static_cast<double>(std::max(k, 0)) / (n - 1) : 1.0;
        return m_params.bindPriorStart * std::pow(m_params.selectionPrior / m_params.bindPriorStart, std::min(f, 1.0));
    }
    Eigen::Vector3d place(const PoseState& st, int v) const { return st.s * st.R * m_model.pose(v, nullptr) + st.t; }

    /// This round's closest points at the current pose (both directions) and the markers; returns the RMS
    /// distance (× diagonal).
    double findResiduals() {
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
#pragma omp parallel for schedule(static)
        for (int i = 0; i < static_cast<int>(n); ++i) hits[i] = m_tree->closest(m_posed[i]);
        for (size_t i = 0; i < n; ++i) {
            const ClosestPointTree::Hit& hit = hits[i];
            if (!hit.point.isValid()) continue;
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
                if (i < 0 || m_posedN[i].dot(m_targetN.row(v).transpose()) < cosMax) continue;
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

    /// The prior on the log lengths: the turns' prior, or while the lengths are probed at least
    /// lengthProbePrior.
    double lengthPrior(double lambda, bool refining) const {
        return refining && (m_probing || m_params.lengthPriorKept) ? std::max(lambda, m_params.lengthProbePrior) : lambda;
    }
    double priorScale(int j) const {
        return j < static_cast<int>(m_params.jointPriorScale.size()) ? m_params.jointPriorScale[j] : 1.0;
    }
    Eigen::Vector3d priorCentre(int j) const {
        return j < static_cast<int>(m_params.jointPriorCentre.size()) ? m_params.jointPriorCentre[j] : Eigen::Vector3d::Zero();
    }
    double priorEnergy(const PoseState& st, double lambda, double twist, bool refining) const {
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
    double energyOf(const PoseState& st, double lambda, double twist, bool refining) {
        m_model.set(st.turns, st.logLengths);
        double e = 0;
        for (const Residual& r : m_residuals) {
            const double d = r.dir.dot(place(st, r.vertex) - r.y) / m_diag;
            e += r.weight * d * d;
        }
        return e + priorEnergy(st, lambda, twist, refining);
    }

    int lengthIndex(int j) const { return 7 + 3 * m_model.freeCount() + m_model.lengthVarOf(j); }
    double twistOf(bool refining) const {
        return refining && m_params.twistOnlyWhileSelecting ? 0.0 : m_params.twistPrior;
    }

    /// The normal equations of this round's residuals and the priors at the current state; `parentRot`
    /// receives each free joint's parent rotation (the frame of its turn).
    NormalEquations normalEquations(double lambda, bool refining, std::vector<Eigen::Matrix3d>& parentRot) {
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

    /// The unknowns a step moves: the similarity, and the selected joints' turns and lengths (when free).
    std::vector<bool> activeUnknowns(bool jointsFree) const {
        std::vector<bool> active(m_unknowns, true);
        for (int j : m_model.freeJoints()) {
            const bool turnFree = jointsFree && m_selected[j];
            for (int a = 0; a < 3; ++a) active[7 + 3 * m_model.varOf(j) + a] = turnFree;
            if (m_model.lengthVarOf(j) >= 0) active[lengthIndex(j)] = jointsFree && m_lengthSelected[j];
        }
        return active;
    }

    /// One Levenberg–Marquardt step on this round's residuals, taken only when it lowers the energy.
    void step(bool jointsFree, double lambda, bool refining) {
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

    /// This state's energy with its own closest points (the weak prior's), and its RMS residual.
    std::pair<double, double> freshEnergy() {
        const double rms = findResiduals();
        return {energyOf(m_state, m_params.bindPrior, twistOf(true), true), rms};
    }

    /// `rounds` steps of the kept unknowns at the final prior; the last round's RMS (`rms` after none).
    double refine(int rounds, ArticulatedPrefitResult& out, double rms) {
        for (int round = 0; round < rounds; ++round) {
            rms = findResiduals();
            step(true, m_params.bindPrior, true);
            ++out.iterations;
        }
        return rms;
    }

    /// The turns within the dead zone (deadZone) and the length changes within theirs (lengthZone) are
    /// dropped before the last refinement (ArticulatedPrefitParams::refitAfterZones); returns whether any was.
    /// (Tried: a joint whose mirror joint also turned going by the pair's mean, so the pair is dropped or kept
    /// together. Worse on the sets: docs/quality.md, issue 12, session 15.)
    bool dropInZones() {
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

    /// Occam's test on each kept turn, smallest first: the turn goes back to the bind rotation and the other
    /// kept unknowns are refined for `pruneRounds`; the simpler pose stays when its energy is no higher. A
    /// turn the fit made up for another (a forearm bent while its upper arm swung short) does not survive
    /// once the other is free to finish its turn; a real turn raises the energy. Returns the final RMS.
    double prune(ArticulatedPrefitResult& out) {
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

    /// Selection: a turn (a length change) within its dead zone under the strong prior is the bodies'
    /// difference in shape; it goes back to the bind pose. The others are refined at the weak prior.
    bool select() {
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

    /// Per joint: the weighted fraction of its own samples that lie on the target (distance and normals).
    std::vector<double> trustedFraction() {
        m_model.set(m_state.turns, m_state.logLengths);
        std::vector<double> trusted(m_J, 0.0), all(m_J, 0.0);
        const double cosMax = std::cos(m_params.trustAngle * M_PI / 180.0);
        for (int v : m_srcSamples) {
            const ClosestPointTree::Hit hit = m_tree->closest(place(m_state, v));
            const Eigen::Vector3d n = (m_state.R * m_model.blendedRotation(v) * m_sourceN.row(v).transpose()).normalized();
            bool ok = hit.point.isValid() && std::sqrt(hit.squaredDistance) <= m_params.trustDistance * m_diag;
            if (ok) {
                Eigen::Vector3d nt = Eigen::Vector3d::Zero();
                for (int k = 0; k < 3; ++k) nt += hit.point.bary[k] * m_targetN.row(m_target.F(hit.point.face, k)).transpose();
                ok = nt.norm() > 0 && nt.normalized().dot(n) >= cosMax;
            }
            for (const Influence& inf : m_weights[v])
                if (inf.joint >= 0 && inf.joint < m_J) {
                    all[inf.joint] += inf.weight;
                    if (ok) trusted[inf.joint] += inf.weight;
                }
        }
        std::vector<double> c(m_J, -1.0);  // -1: no geometry of its own
        for (int j = 0; j < m_J; ++j)
            if (all[j] > 0) c[j] = trusted[j] / all[j];
        return c;
    }

    /// Per probed bone length: the energy its change alone explains (the rise of the round's energy when it
    /// goes back to the bind length and every other unknown follows: ℓ² / (H⁻¹)ℓℓ in the quadratic model),
    /// as a fraction of the data energy.
    std::vector<double> lengthEvidence() {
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

    /// Whether bone j's mirror bone (another joint) was probed at the same factor, within lengthZone.
    bool mirrored(int j, const std::vector<double>& probed) const {
        const int m = m_symmetry.found ? m_symmetry.mirror[j] : j;
        return m != j && m_model.lengthVarOf(m) >= 0 && std::abs(probed[j] - probed[m]) <= std::log1p(m_params.lengthZone);
    }

    /// Trust: a joint keeps its turn only where its own geometry now lies on the target (a knee under a robe
    /// does not: the robe is not the leg); a bone its length only where both ends' geometry does. Trusted
    /// joints' frames are settled (turned or not). Returns whether any unknown is kept.
    bool decide(ArticulatedPrefitResult& out) {
        const std::vector<double> evidence = m_params.lengthsProbed ? lengthEvidence() : std::vector<double>(m_J, 1e300);
        m_probing = false;
        out.frameTrusted.assign(m_J, false);
        const std::vector<double> c = m_params.minTrusted > 0 ? trustedFraction() : std::vector<double>(m_J, 1.0);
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

    /// The dead zones, then the result.
    void finish(ArticulatedPrefitResult& out) {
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

    const Skeleton& m_sk;
    const TriMesh& m_source;
    const std::vector<std::vector<Influence>>& m_weights;
    const TriMesh& m_target;
    const std::vector<const MarkerPair*>& m_marks;
    const ArticulatedPrefitParams& m_params;
    ArticulatedPose m_model;
    int m_J;
    double m_diag = 0, m_mu = 1e-4;
    bool m_probing = m_params.lengthsProbed;
    int m_unknowns = 0;
    ClosestPointTree m_ownTree;
    const ClosestPointTree* m_tree = &m_ownTree;
    Eigen::MatrixX3d m_targetFaceN, m_sourceN, m_targetN;
    std::vector<int> m_srcSamples, m_dstSamples;
    std::vector<Eigen::Vector3d> m_boneAxis, m_posed, m_posedN;
    Eigen::Vector3d m_centre = Eigen::Vector3d::Zero();
    std::vector<Residual> m_residuals;
    std::vector<bool> m_selected, m_lengthSelected;
    PointGrid m_grid;
    JointSymmetry m_symmetry;
    PoseState m_state;
    PoseState m_selected0;
    double m_setEvidence = 0;  ///< the state at the selection (before the refinement)
};

}  // namespace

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
    PoseFitter fitter(skeleton, source, weights, target, marks, params, targetTree);
    if (!fitter.usable()) return out;
    return fitter.run(markerSimilarity(source, target, markers), progress);
}

}  // namespace rt
