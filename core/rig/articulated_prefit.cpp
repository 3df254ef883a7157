#include "core/rig/articulated_prefit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/correspondence.h"
#include "core/error.h"

namespace rt {

namespace {

Eigen::Matrix3d rotationOf(const Eigen::Vector3d& w) {
    const double a = w.norm();
    if (a < 1e-300) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

/// Nearest neighbours among a few thousand points: a uniform grid, rebuilt every round (the posed source
/// samples move), searched ring by ring.
class PointGrid {
public:
    void build(const std::vector<Eigen::Vector3d>& points, double cell) {
        m_points = &points;
        m_cell = cell;
        m_cells.clear();
        for (int i = 0; i < static_cast<int>(points.size()); ++i) m_cells[key(cellOf(points[i]))].push_back(i);
    }
    /// Index of the nearest point within `maxDistance`, or -1.
    int nearest(const Eigen::Vector3d& p, double maxDistance) const {
        const Eigen::Vector3i c = cellOf(p);
        const int rings = static_cast<int>(std::ceil(maxDistance / m_cell));
        int best = -1;
        double bd = maxDistance * maxDistance;
        for (int dx = -rings; dx <= rings; ++dx)
            for (int dy = -rings; dy <= rings; ++dy)
                for (int dz = -rings; dz <= rings; ++dz) {
                    const auto it = m_cells.find(key(c + Eigen::Vector3i(dx, dy, dz)));
                    if (it == m_cells.end()) continue;
                    for (int i : it->second) {
                        const double d = ((*m_points)[i] - p).squaredNorm();
                        if (d < bd) bd = d, best = i;
                    }
                }
        return best;
    }

private:
    Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
        return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / m_cell)), static_cast<int>(std::floor(p.y() / m_cell)),
                               static_cast<int>(std::floor(p.z() / m_cell)));
    }
    static long long key(const Eigen::Vector3i& c) {
        return (static_cast<long long>(c.x() & 0x1fffff) << 42) | (static_cast<long long>(c.y() & 0x1fffff) << 21) |
               static_cast<long long>(c.z() & 0x1fffff);
    }
    const std::vector<Eigen::Vector3d>* m_points = nullptr;
    double m_cell = 1;
    std::unordered_map<long long, std::vector<int>> m_cells;
};

/// The pose: a similarity and, per joint, a turn D_j about its bind position relative to its parent. The
/// joint's rigid motion is E_j = E_parent ∘ Rot_{c_j}(D_j); it is also the joint's skinning matrix.
class PoseModel {
public:
    PoseModel(const Skeleton& sk, const TriMesh& source, const std::vector<std::vector<Influence>>& weights)
        : m_sk(sk), m_source(source), m_weights(weights) {
        const int J = sk.jointCount();
        m_turn.assign(J, Eigen::Matrix3d::Identity());
        m_motion.assign(J, Eigen::Matrix4d::Identity());
        m_bindPos.resize(J);
        for (int j = 0; j < J; ++j) m_bindPos[j] = sk.joints[j].globalBind.block<3, 1>(0, 3);
        // A joint is free when geometry moves with it (some weight in its subtree) and it is not a root.
        std::vector<double> mass(J, 0.0);
        for (const auto& list : weights)
            for (const Influence& inf : list)
                if (inf.joint >= 0 && inf.joint < J) mass[inf.joint] += inf.weight;
        for (int j = J - 1; j >= 0; --j)
            if (sk.joints[j].parent >= 0) mass[sk.joints[j].parent] += mass[j];
        m_var.assign(J, -1);
        for (int j = 0; j < J; ++j)
            if (sk.joints[j].parent >= 0 && mass[j] > 0) {
                m_var[j] = m_freeCount++;
                m_freeJoints.push_back(j);
            }
        update();
    }

    int freeCount() const { return m_freeCount; }
    const std::vector<int>& freeJoints() const { return m_freeJoints; }
    int varOf(int joint) const { return m_var[joint]; }
    const Matrix4dList& motion() const { return m_motion; }
    const Eigen::Matrix3d& turn(int j) const { return m_turn[j]; }
    void setTurn(int j, const Eigen::Matrix3d& R) { m_turn[j] = R; }

    void update() {
        for (int j = 0; j < m_sk.jointCount(); ++j) {
            const int p = m_sk.joints[j].parent;
            Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
            local.block<3, 3>(0, 0) = m_turn[j];
            local.block<3, 1>(0, 3) = m_bindPos[j] - m_turn[j] * m_bindPos[j];
            m_motion[j] = (p >= 0 ? m_motion[p] : Eigen::Matrix4d::Identity()) * local;
        }
    }
    /// Posed position (source space) of vertex v and, per free ancestor of its joints, y_k = Σ_{j ∈ sub(k)}
    /// w_j (E_j v − c'_k): the vertex moves by ω × y_k when joint k turns by ω (posed space).
    Eigen::Vector3d pose(int v, std::vector<std::pair<int, Eigen::Vector3d>>* lever) const {
        const Eigen::Vector4d h(m_source.V(v, 0), m_source.V(v, 1), m_source.V(v, 2), 1.0);
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        double sum = 0;
        if (lever) lever->clear();
        for (const Influence& inf : m_weights[v]) {
            if (inf.joint < 0 || inf.joint >= m_sk.jointCount() || inf.weight <= 0) continue;
            const Eigen::Vector3d xj = (m_motion[inf.joint] * h).head<3>();
            x += inf.weight * xj;
            sum += inf.weight;
            if (!lever) continue;
            for (int k = inf.joint; k >= 0; k = m_sk.joints[k].parent) {
                if (m_var[k] < 0) continue;
                const Eigen::Vector3d ck = m_motion[k].block<3, 1>(0, 3) + m_motion[k].block<3, 3>(0, 0) * m_bindPos[k];
                const Eigen::Vector3d y = inf.weight * (xj - ck);
                auto it = std::find_if(lever->begin(), lever->end(), [&](const auto& e) { return e.first == m_var[k]; });
                if (it == lever->end()) lever->emplace_back(m_var[k], y);
                else it->second += y;
            }
        }
        if (sum <= 0) return m_source.V.row(v).transpose();
        if (lever)
            for (auto& e : *lever) e.second /= sum;
        return x / sum;
    }
    Eigen::Matrix3d blendedRotation(int v) const {
        Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
        for (const Influence& inf : m_weights[v])
            if (inf.joint >= 0 && inf.joint < m_sk.jointCount()) L += inf.weight * m_motion[inf.joint].block<3, 3>(0, 0);
        return L.norm() > 0 ? L : Eigen::Matrix3d::Identity();
    }
    /// Rotation part of the parent's motion (the frame in which a joint's turn is expressed).
    Eigen::Matrix3d parentRotation(int j) const {
        const int p = m_sk.joints[j].parent;
        return p >= 0 ? Eigen::Matrix3d(m_motion[p].block<3, 3>(0, 0)) : Eigen::Matrix3d::Identity();
    }

private:
    const Skeleton& m_sk;
    const TriMesh& m_source;
    const std::vector<std::vector<Influence>>& m_weights;
    std::vector<Eigen::Matrix3d> m_turn;
    Matrix4dList m_motion;
    std::vector<Eigen::Vector3d> m_bindPos;
    std::vector<int> m_var, m_freeJoints;
    int m_freeCount = 0;
};

std::vector<int> strided(int count, int maxSamples) {
    std::vector<int> out;
    const int stride = std::max(1, (count + maxSamples - 1) / std::max(1, maxSamples));
    for (int i = 0; i < count; i += stride) out.push_back(i);
    return out;
}

/// Accumulates the normal equations of the linearised energy. Unknowns: 7 for the similarity
/// (rotation ω_g about the centre, log-scale σ, translation) then 3 per free joint.
class NormalEquations {
public:
    explicit NormalEquations(int freeJoints) : m_n(7 + 3 * freeJoints) {
        H.setZero(m_n, m_n);
        g.setZero(m_n);
    }
    /// One scalar residual r with gradient rows: global part (1×7) and per-joint 1×3 blocks.
    void add(double weight, double r, const Eigen::Matrix<double, 1, 7>& global,
             const std::vector<std::pair<int, Eigen::RowVector3d>>& joints) {
        if (weight <= 0) return;
        H.topLeftCorner<7, 7>().noalias() += weight * global.transpose() * global;
        g.head<7>() += weight * r * global.transpose();
        for (const auto& [k, a] : joints) {
            const int ok = 7 + 3 * k;
            H.block<7, 3>(0, ok).noalias() += weight * global.transpose() * a;
            g.segment<3>(ok) += weight * r * a.transpose();
            for (const auto& [l, b] : joints) {
                if (l < k) continue;
                H.block<3, 3>(ok, 7 + 3 * l).noalias() += weight * a.transpose() * b;
            }
        }
        energy += weight * r * r;
    }
    /// (H + μ diag(H) + ε) δ = −g with the inactive unknowns pinned at 0.
    Eigen::VectorXd solve(const std::vector<bool>& active, double mu) const {
        // Mirror the upper blocks, pin the inactive unknowns, damp a little for the flat directions.
        Eigen::MatrixXd A = H.selfadjointView<Eigen::Upper>();
        Eigen::VectorXd b = -g;
        for (int i = 0; i < m_n; ++i) {
            A(i, i) += 1e-12 + mu * A(i, i);
            if (!active[i]) {
                A.row(i).setZero();
                A.col(i).setZero();
                A(i, i) = 1;
                b[i] = 0;
            }
        }
        return A.ldlt().solve(b);
    }
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    double energy = 0;

private:
    int m_n;
};

/// One residual of a round, its closest point fixed: dir · (x(sample) − y), x the posed aligned sample.
struct Residual {
    int vertex;            ///< source (welded) vertex
    Eigen::Vector3d dir;   ///< unit direction (plane normal, or an axis for markers)
    Eigen::Vector3d y;     ///< target point
    double weight;
};

/// The pose state: similarity x = s R v' + t and the joints' turns.
struct PoseState {
    double s = 1;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    std::vector<Eigen::Matrix3d> turns;
};

}  // namespace

ArticulatedPrefitResult fitArticulatedPose(const Skeleton& skeleton, const TriMesh& source,
                                           const std::vector<std::vector<Influence>>& weights,
                                           const TriMesh& target, const MarkerSet& markers,
                                           const ArticulatedPrefitParams& params, const Progress& progress) {
    const int J = skeleton.jointCount();
    if (static_cast<int>(weights.size()) != source.vertexCount())
        throw InputError("<source>", "skin weights do not match the source surface");
    ArticulatedPrefitResult out;
    out.motion.assign(J, Eigen::Matrix4d::Identity());
    out.turnDegrees.assign(J, 0.0);
    std::vector<const MarkerPair*> marks;
    for (const MarkerPair& m : markers.pairs)
        if (m.source >= 0 && m.source < source.vertexCount() && m.target >= 0 && m.target < target.vertexCount())
            marks.push_back(&m);
    if (marks.size() < 3) throw InputError("<markers>", "at least 3 marker pairs are needed for the pose fit");
    if (J == 0 || target.faceCount() == 0 || source.faceCount() == 0) return out;

    const double diag = boundingBoxDiagonal(target.V);
    if (!(diag > 0)) return out;
    PoseModel model(skeleton, source, weights);
    const int K = model.freeCount();

    PoseState state;
    {
        const Eigen::Matrix4d T0 = markerSimilarity(source, target, markers);
        state.s = std::cbrt(T0.block<3, 3>(0, 0).determinant());
        state.R = T0.block<3, 3>(0, 0) / state.s;
        state.t = T0.block<3, 1>(0, 3);
        state.turns.assign(J, Eigen::Matrix3d::Identity());
    }

    ClosestPointTree targetTree;
    targetTree.build(target);
    if (targetTree.isEmpty()) return out;
    Eigen::MatrixX3d targetFaceN(target.faceCount(), 3);
    for (int f = 0; f < target.faceCount(); ++f) {
        const Eigen::Vector3d a = target.V.row(target.F(f, 0)), b = target.V.row(target.F(f, 1)), c = target.V.row(target.F(f, 2));
        const Eigen::Vector3d n = (b - a).cross(c - a);
        targetFaceN.row(f) = (n.norm() > 0 ? n.normalized() : n).transpose();
    }
    const Eigen::MatrixX3d sourceN = vertexNormals(source), targetN = vertexNormals(target);
    const std::vector<int> srcSamples = strided(source.vertexCount(), params.maxSamples);
    const std::vector<int> dstSamples = strided(target.vertexCount(), params.maxSamples);
    const double sigma = params.robustScale;  // in diagonal units
    const double cosMax = std::cos(params.maxNormalAngle * M_PI / 180.0);
    const auto robust = [&](double r) {
        const double u = r / sigma;
        return 1.0 / ((1 + u * u) * (1 + u * u));
    };

    // Each free joint's bone axis (bind space): towards its child with the most geometry below it, else
    // from its parent. Its twist about that axis gets the extra prior.
    std::vector<Eigen::Vector3d> boneAxis(J, Eigen::Vector3d::Zero());
    {
        std::vector<double> below(J, 0.0);
        for (const auto& list : weights)
            for (const Influence& inf : list)
                if (inf.joint >= 0 && inf.joint < J) below[inf.joint] += inf.weight;
        for (int j = J - 1; j >= 0; --j)
            if (skeleton.joints[j].parent >= 0) below[skeleton.joints[j].parent] += below[j];
        const auto pos = [&](int j) { return Eigen::Vector3d(skeleton.joints[j].globalBind.block<3, 1>(0, 3)); };
        for (int j = 0; j < J; ++j) {
            int best = -1;
            for (int c : skeleton.children(j))
                if ((pos(c) - pos(j)).norm() > 0 && (best < 0 || below[c] > below[best])) best = c;
            const int p = skeleton.joints[j].parent;
            const Eigen::Vector3d d = best >= 0 ? Eigen::Vector3d(pos(best) - pos(j)) : (p >= 0 ? Eigen::Vector3d(pos(j) - pos(p)) : Eigen::Vector3d::Zero());
            if (d.norm() > 0) boneAxis[j] = d.normalized();
        }
    }
    // Rounds: the similarity alone; then every joint, the prior falling from bindPriorStart to
    // selectionPrior; then only the joints that turned beyond the dead zone there, at bindPrior.
    const int selectRound = params.globalIterations + params.annealIterations;
    const int totalRounds = selectRound + params.finalIterations;
    const auto priorOf = [&](int round) {
        if (round >= selectRound) return params.bindPrior;
        const int k = round - params.globalIterations;
        const double f = params.annealIterations > 1 ? static_cast<double>(std::max(k, 0)) / (params.annealIterations - 1) : 1.0;
        return params.bindPriorStart * std::pow(params.selectionPrior / params.bindPriorStart, std::min(f, 1.0));
    };
    double lambda = priorOf(0), twist = params.twistPrior;
    std::vector<bool> selected(J, true);
    const auto shrink = [&](Eigen::Matrix3d& turn, double zone) {
        Eigen::AngleAxisd aa(turn);
        const double a0 = zone * M_PI / 180.0;
        if (a0 > 0 && aa.angle() > 0) {
            const double r = std::pow(aa.angle() / a0, params.deadZoneSharpness);
            aa.angle() = aa.angle() * r / (1 + r);
        }
        turn = aa.toRotationMatrix();
        return aa.angle();
    };

    const auto setModel = [&](const PoseState& st) {
        for (int j = 0; j < J; ++j) model.setTurn(j, st.turns[j]);
        model.update();
    };
    const auto priorEnergy = [&](const PoseState& st) {
        double e = 0;
        for (int j : model.freeJoints()) {
            const Eigen::AngleAxisd aa(st.turns[j]);
            const Eigen::Vector3d theta = aa.angle() * aa.axis();
            e += lambda * theta.squaredNorm() + twist * std::pow(boneAxis[j].dot(theta), 2);
        }
        return e;
    };
    // The energy of `st` for this round's fixed residuals.
    std::vector<Residual> residuals;
    const auto energyOf = [&](const PoseState& st) {
        setModel(st);
        double e = 0;
        for (const Residual& r : residuals) {
            const Eigen::Vector3d x = st.s * st.R * model.pose(r.vertex, nullptr) + st.t;
            const double d = r.dir.dot(x - r.y) / diag;
            e += r.weight * d * d;
        }
        return e + priorEnergy(st);
    };

    std::vector<std::pair<int, Eigen::Vector3d>> lever;
    std::vector<std::pair<int, Eigen::RowVector3d>> rows;
    std::vector<Eigen::Vector3d> posedSamples, posedNormals;
    PointGrid grid;
    double firstRms = -1, lastRms = 0, mu = 1e-4;
    for (int round = 0; round < totalRounds; ++round) {
        progress.update(static_cast<double>(round) / totalRounds, "pose fit");
        const bool jointsFree = round >= params.globalIterations;
        lambda = priorOf(round);
        twist = round >= selectRound && params.twistOnlyWhileSelecting ? 0.0 : params.twistPrior;
        if (round == selectRound) {
            // Selection: a turn within the dead zone under the strong prior is the bodies' difference in
            // shape; the joint stays at its bind rotation. The others are refined at the weak prior.
            bool any = false;
            for (int j : model.freeJoints()) {
                Eigen::Matrix3d t = state.turns[j];
                selected[j] = shrink(t, params.selectionZone) > 1e-9;
                if (!selected[j]) state.turns[j] = Eigen::Matrix3d::Identity();
                any = any || selected[j];
            }
            if (!any) break;
        }
        // This round's closest points, at the current pose.
        setModel(state);
        posedSamples.resize(srcSamples.size());
        posedNormals.resize(srcSamples.size());
        for (size_t i = 0; i < srcSamples.size(); ++i) {
            const int v = srcSamples[i];
            posedSamples[i] = state.s * state.R * model.pose(v, nullptr) + state.t;
            posedNormals[i] = (state.R * model.blendedRotation(v) * sourceN.row(v).transpose()).normalized();
        }
        residuals.clear();
        double sumSq = 0;
        int counted = 0;
        const double wSrc = 1.0 / std::max<size_t>(1, srcSamples.size());
        for (size_t i = 0; i < srcSamples.size(); ++i) {
            const ClosestPointTree::Hit hit = targetTree.closest(posedSamples[i]);
            if (!hit.point.isValid()) continue;
            const Eigen::Vector3d n = targetFaceN.row(hit.point.face);
            if (n.dot(posedNormals[i]) < cosMax) continue;
            const double dist = std::sqrt(hit.squaredDistance) / diag;
            sumSq += dist * dist;
            ++counted;
            residuals.push_back({srcSamples[i], n, hit.position, wSrc * robust(dist)});
        }
        grid.build(posedSamples, std::max(0.02 * diag, 1e-12));
        const double wDst = 1.0 / std::max<size_t>(1, dstSamples.size());
        for (int v : dstSamples) {
            if (!params.targetToSource) break;
            const Eigen::Vector3d y = target.V.row(v).transpose();
            const int i = grid.nearest(y, 0.1 * diag);
            if (i < 0) continue;
            const Eigen::Vector3d n = posedNormals[i];
            if (n.dot(targetN.row(v).transpose()) < cosMax) continue;
            const double dist = (posedSamples[i] - y).norm() / diag;
            sumSq += dist * dist;
            ++counted;
            residuals.push_back({srcSamples[i], n, y, wDst * robust(dist)});
        }
        const double wMark = params.markerWeight / marks.size();
        for (const MarkerPair* m : marks) {
            const Eigen::Vector3d x = state.s * state.R * model.pose(m->source, nullptr) + state.t;
            const Eigen::Vector3d y = target.V.row(m->target).transpose();
            sumSq += (x - y).squaredNorm() / (diag * diag);
            ++counted;
            for (int a = 0; a < 3; ++a) residuals.push_back({m->source, Eigen::Vector3d::Unit(a), y, wMark});
        }
        lastRms = counted > 0 ? std::sqrt(sumSq / counted) : 0.0;
        if (firstRms < 0) firstRms = lastRms;

        // Linearise: unknowns ω_g (about the centre), log-scale, translation (diagonal units), ω per joint.
        setModel(state);
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d& p : posedSamples) centre += p;
        centre /= std::max<size_t>(1, posedSamples.size());
        NormalEquations ne(K);
        Eigen::Matrix<double, 1, 7> gl;
        for (const Residual& r : residuals) {
            const Eigen::Vector3d x = state.s * state.R * model.pose(r.vertex, &lever) + state.t;
            const Eigen::Vector3d rel = (x - centre) / diag;
            gl.block<1, 3>(0, 0) = rel.cross(r.dir).transpose();
            gl(0, 3) = r.dir.dot(rel);
            gl.block<1, 3>(0, 4) = r.dir.transpose();
            rows.clear();
            const Eigen::Vector3d d = state.s * state.R.transpose() * r.dir;
            for (const auto& [k, y] : lever) rows.emplace_back(k, (y.cross(d) / diag).transpose());
            ne.add(r.weight, r.dir.dot(x - r.y) / diag, gl, rows);
        }
        // The prior towards the bind pose: θ_j = log D_j; a turn ω of joint j changes it by R_pᵀ ω.
        for (int j : model.freeJoints()) {
            const Eigen::AngleAxisd aa(state.turns[j]);
            const int ok = 7 + 3 * model.varOf(j);
            ne.H.block<3, 3>(ok, ok) += lambda * Eigen::Matrix3d::Identity();
            const Eigen::Vector3d theta = aa.angle() * aa.axis();
            ne.g.segment<3>(ok) += lambda * model.parentRotation(j) * theta;
            const Eigen::Vector3d a = model.parentRotation(j) * boneAxis[j];
            ne.H.block<3, 3>(ok, ok) += twist * a * a.transpose();
            ne.g.segment<3>(ok) += twist * a * boneAxis[j].dot(theta);
        }
        std::vector<bool> active(7 + 3 * K, true);
        for (int j : model.freeJoints())
            if (!jointsFree || !selected[j])
                for (int a = 0; a < 3; ++a) active[7 + 3 * model.varOf(j) + a] = false;
        // Levenberg–Marquardt on this round's residuals: a step is taken only when it lowers the energy.
        const double e0 = energyOf(state);
        setModel(state);
        std::vector<Eigen::Matrix3d> parentRot(J);
        for (int j : model.freeJoints()) parentRot[j] = model.parentRotation(j);
        bool accepted = false;
        for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
            const Eigen::VectorXd delta = ne.solve(active, mu);
            if (!delta.allFinite()) break;
            PoseState next = state;
            const Eigen::Matrix3d Rg = rotationOf(delta.head<3>());
            const double es = std::exp(std::clamp(delta[3], -0.5, 0.5));
            next.t = es * Rg * (state.t - centre) + centre + delta.segment<3>(4) * diag;
            next.R = Rg * state.R;
            next.s = state.s * es;
            for (int j : model.freeJoints())
                next.turns[j] = rotationOf(parentRot[j].transpose() * delta.segment<3>(7 + 3 * model.varOf(j))) * state.turns[j];
            const double e1 = energyOf(next);
            if (e1 < e0) {
                state = std::move(next);
                mu = std::max(mu / 3, 1e-9);
                accepted = true;
            } else {
                mu *= 4;
            }
        }
        ++out.iterations;
    }

    // Trust: a joint keeps its turn only where its own geometry now lies on the target (a knee under a
    // robe does not: the robe is not the leg). c = weighted fraction of the joint's samples within
    // trustDistance of the target with agreeing normals. Trusted joints' frames are settled (turned or not).
    out.frameTrusted.assign(J, false);
    if (params.minTrusted > 0) {
        setModel(state);
        std::vector<double> trusted(J, 0.0), all(J, 0.0);
        for (int v : srcSamples) {
            const Eigen::Vector3d x = state.s * state.R * model.pose(v, nullptr) + state.t;
            const ClosestPointTree::Hit hit = targetTree.closest(x);
            const Eigen::Vector3d n = (state.R * model.blendedRotation(v) * sourceN.row(v).transpose()).normalized();
            bool ok = hit.point.isValid() && std::sqrt(hit.squaredDistance) <= params.trustDistance * diag;
            if (ok) {
                Eigen::Vector3d nt = Eigen::Vector3d::Zero();
                for (int k = 0; k < 3; ++k) nt += hit.point.bary[k] * targetN.row(target.F(hit.point.face, k)).transpose();
                ok = nt.norm() > 0 && nt.normalized().dot(n) >= std::cos(params.trustAngle * M_PI / 180.0);
            }
            for (const Influence& inf : weights[v])
                if (inf.joint >= 0 && inf.joint < J) {
                    all[inf.joint] += inf.weight;
                    if (ok) trusted[inf.joint] += inf.weight;
                }
        }
        for (int j : model.freeJoints()) {
            if (all[j] <= 0) continue;  // no geometry of its own: its children's turns say it all
            const double c = trusted[j] / all[j];
            out.frameTrusted[j] = c >= params.minTrusted;
            if (!out.frameTrusted[j]) state.turns[j] = Eigen::Matrix3d::Identity();
        }
    }

    // The dead zone again on the refined turns.
    for (int j : model.freeJoints()) {
        if (!selected[j]) state.turns[j] = Eigen::Matrix3d::Identity();
        const double a = shrink(state.turns[j], params.deadZone);
        out.turnDegrees[j] = a * 180.0 / M_PI;
        out.posed = out.posed || a > 1e-9;
    }
    setModel(state);
    out.motion = model.motion();
    out.rmsBefore = firstRms < 0 ? 0 : firstRms;
    out.rmsAfter = lastRms;
    Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
    S.block<3, 3>(0, 0) = state.s * state.R;
    S.block<3, 1>(0, 3) = state.t;
    out.similarity = S;
    progress.update(1.0, "pose fit");
    return out;
}

Character poseCharacterBind(const Character& character, const Matrix4dList& motion) {
    Character out = character;
    const int J = character.skeleton.jointCount();
    if (static_cast<int>(motion.size()) != J) throw InputError(character.sourcePath, "pose does not match the skeleton");
    for (Mesh& mesh : out.meshes) {
        if (mesh.skin.isEmpty()) continue;
        mesh.V = skinMesh(mesh, motion);
        if (mesh.N.rows() != mesh.V.rows()) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
            for (const Influence& w : mesh.skin.weights[v])
                if (w.joint >= 0 && w.joint < J) L += w.weight * motion[w.joint].block<3, 3>(0, 0);
            if (L.norm() <= 0) continue;
            const Eigen::Vector3d n = L.inverse().transpose() * mesh.N.row(v).transpose();
            if (n.norm() > 0) mesh.N.row(v) = n.normalized().transpose();
        }
    }
    for (int j = 0; j < J; ++j) out.skeleton.joints[j].globalBind = motion[j] * character.skeleton.joints[j].globalBind;
    out.skeleton.updateLocalsFromGlobals();
    return out;
}

}  // namespace rt
