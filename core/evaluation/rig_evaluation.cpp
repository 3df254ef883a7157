#include "core/evaluation/rig_evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "core/mesh/skinning.h"

namespace rt {

namespace {

struct CellHash {
    size_t operator()(const std::array<long long, 3>& c) const {
        return static_cast<size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
};

}  // namespace

Eigen::MatrixX3d stackedPositions(const Character& ch) {
    Eigen::MatrixX3d V(ch.vertexCount(), 3);
    int row = 0;
    for (const auto& m : ch.meshes) {
        V.middleRows(row, m.vertexCount()) = m.V;
        row += m.vertexCount();
    }
    return V;
}

namespace {

/// Per vertex of every mesh its normal: the stored one, else the mesh's vertex normal.
Eigen::MatrixX3d allNormals(const Character& ch) {
    Eigen::MatrixX3d N(ch.vertexCount(), 3);
    int row = 0;
    for (const auto& m : ch.meshes) {
        N.middleRows(row, m.vertexCount()) = m.N.rows() == m.V.rows() ? m.N : vertexNormals(TriMesh{m.V, m.F});
        row += m.vertexCount();
    }
    N.rowwise().normalize();
    return N;
}

/// For every row of `query` the nearest row of `data` (grid search with growing rings). Rows of `data` within
/// `tie` of the nearest (coincident vertices: touching parts, hard edges) go to the one whose normal agrees
/// best with the query's (`dataN`, `queryN`; then the same index, then the lower): a body and a flap lying on
/// it keep their own.
std::vector<int> nearestRows(const Eigen::MatrixX3d& data, const Eigen::MatrixX3d& query, double cell,
                             const Eigen::MatrixX3d& dataN, const Eigen::MatrixX3d& queryN, double tie) {
    std::unordered_map<std::array<long long, 3>, std::vector<int>, CellHash> grid;
    auto key = [&](const Eigen::Vector3d& p) {
        return std::array<long long, 3>{static_cast<long long>(std::floor(p.x() / cell)),
                                        static_cast<long long>(std::floor(p.y() / cell)),
                                        static_cast<long long>(std::floor(p.z() / cell))};
    };
    for (int i = 0; i < data.rows(); ++i) grid[key(data.row(i).transpose())].push_back(i);
    std::vector<int> out(query.rows(), -1);
    for (int q = 0; q < query.rows(); ++q) {
        const Eigen::Vector3d p = query.row(q).transpose();
        const auto c = key(p);
        double best = 1e300;
        for (int ring = 0; ring < 64; ++ring) {
            for (long long dx = -ring; dx <= ring; ++dx)
                for (long long dy = -ring; dy <= ring; ++dy)
                    for (long long dz = -ring; dz <= ring; ++dz) {
                        if (std::max({std::llabs(dx), std::llabs(dy), std::llabs(dz)}) != ring) continue;
                        auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
                        if (it == grid.end()) continue;
                        for (int i : it->second) {
                            const double d = (data.row(i).transpose() - p).squaredNorm();
                            if (d < best) best = d, out[q] = i;
                        }
                    }
            // Everything within `ring` cells is searched; a hit closer than that is final.
            if (out[q] >= 0 && std::sqrt(best) <= ring * cell) break;
        }
        if (out[q] < 0)
            for (int i = 0; i < data.rows(); ++i) {
                const double d = (data.row(i).transpose() - p).squaredNorm();
                if (d < best) best = d, out[q] = i;
            }
        // Ties: every row within `tie` of the nearest lies in the nearest's cell or a neighbour (tie < cell).
        const double reach = std::sqrt(best) + tie;
        double agree = -2;
        const auto ck = key(data.row(out[q]).transpose());
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    auto it = grid.find({ck[0] + dx, ck[1] + dy, ck[2] + dz});
                    if (it == grid.end()) continue;
                    for (int i : it->second) {
                        if (!((data.row(i).transpose() - p).norm() <= reach)) continue;
                        // Normals that agree to 1e-9 are equal (smoothed across the contact); then the same index
                        // (a static copy of the reference keeps its layout), then the lower one.
                        const double a = dataN.row(i).dot(queryN.row(q));
                        const bool same = std::abs(a - agree) <= 1e-9;
                        if ((!same && a > agree) || (same && (i == q || (out[q] != q && i < out[q])))) agree = a, out[q] = i;
                    }
                }
    }
    return out;
}

}  // namespace

std::vector<std::vector<Influence>> stackedWeights(const Character& ch) {
    std::vector<std::vector<Influence>> out;
    for (const auto& m : ch.meshes)
        for (int v = 0; v < m.vertexCount(); ++v) out.push_back(m.skin.isEmpty() ? std::vector<Influence>{} : m.skin.weights[v]);
    return out;
}


std::vector<Eigen::MatrixX3d> poseByRotations(const Character& character, const std::vector<int>& jointOfRef,
                                               const std::vector<Eigen::Quaterniond>& refRotations) {
    const Skeleton& sk = character.skeleton;
    Matrix4dList local = bindLocalPose(sk);
    for (int j = 0; j < sk.jointCount(); ++j) {
        if (jointOfRef[j] < 0) continue;
        Eigen::Vector3d t, s;
        Eigen::Quaterniond r;
        decompose(local[j], t, r, s);
        local[j] = compose(t, refRotations[jointOfRef[j]], s);
    }
    const Matrix4dList skin = skinningMatrices(sk, globalPose(sk, local));
    std::vector<Eigen::MatrixX3d> out;
    for (const auto& m : character.meshes) out.push_back(skinMesh(m, skin));
    return out;
}

namespace {

std::string nameOr(const std::string& path, const char* placeholder) { return path.empty() ? placeholder : path; }

/// Joints by name: the bind position errors (in % of the diagonal, `pct`). Returns the reference joint of
/// each result joint (-1: no namesake).
std::vector<int> scoreJoints(RigEvaluation& ev, const Character& result, const Character& reference, double pct) {
    const Skeleton& rs = result.skeleton;
    const Skeleton& fs = reference.skeleton;
    std::vector<int> refOfRes(rs.jointCount(), -1);
    for (int j = 0; j < rs.jointCount(); ++j) refOfRes[j] = fs.find(rs.joints[j].name);
    std::vector<bool> weighted(fs.jointCount(), false);
    for (const Mesh& m : reference.meshes)
        for (const auto& list : m.skin.weights)
            for (const Influence& inf : list)
                if (inf.joint >= 0 && inf.joint < fs.jointCount() && inf.weight > 0) weighted[inf.joint] = true;
    double sum = 0, sumWeighted = 0;
    int countWeighted = 0;
    for (int j = 0; j < rs.jointCount(); ++j) {
        if (refOfRes[j] < 0) continue;
        const double d = (rs.joints[j].globalBind.block<3, 1>(0, 3) - fs.joints[refOfRes[j]].globalBind.block<3, 1>(0, 3)).norm();
        sum += d;
        if (weighted[refOfRes[j]]) sumWeighted += d, ++countWeighted;
        ++ev.matchedJoints;
        ev.jointErrors.emplace_back(rs.joints[j].name, d * pct);
        if (d * pct > ev.jointMax) ev.jointMax = d * pct, ev.worstJoint = rs.joints[j].name;
    }
    if (ev.matchedJoints == 0) throw InputError(nameOr(result.sourcePath, "<result>"), "no joint name matches the reference skeleton");
    ev.jointMean = sum / ev.matchedJoints * pct;
    ev.jointMeanWeighted = countWeighted > 0 ? sumWeighted / countWeighted * pct : 0.0;
    if (ev.matchedJoints < fs.jointCount())
        ev.warnings.push_back(std::to_string(fs.jointCount() - ev.matchedJoints) + " reference joints have no namesake");
    return refOfRes;
}

/// Weights by joint name: the L1 difference per reference vertex (`match`: its result vertex), by dominant joint.
void scoreWeights(RigEvaluation& ev, const Character& result, const Character& reference, const std::vector<int>& match,
                  const std::vector<int>& refOfRes) {
    const Skeleton& fs = reference.skeleton;
    const auto wRes = stackedWeights(result), wRef = stackedWeights(reference);
    const int n = static_cast<int>(match.size());
    double l1sum = 0;
    std::vector<double> dense(fs.jointCount());
    ev.weightL1ByJoint.resize(fs.jointCount());
    for (int k = 0; k < fs.jointCount(); ++k) ev.weightL1ByJoint[k].joint = fs.joints[k].name;
    for (int i = 0; i < n; ++i) {
        std::fill(dense.begin(), dense.end(), 0.0);
        double unmatched = 0;
        for (const Influence& w : wRef[i]) dense[w.joint] += w.weight;
        for (const Influence& w : wRes[match[i]]) {
            const int k = refOfRes[w.joint];
            if (k >= 0) dense[k] -= w.weight;
            else unmatched += w.weight;
        }
        double l1 = unmatched;
        for (double d : dense) l1 += std::abs(d);
        l1sum += l1;
        ev.weightL1Max = std::max(ev.weightL1Max, l1);
        int dominant = -1;
        double best = 0;
        for (const Influence& w : wRef[i])
            if (w.weight > best) best = w.weight, dominant = w.joint;
        if (dominant >= 0) {
            ev.weightL1ByJoint[dominant].l1Sum += l1;
            ++ev.weightL1ByJoint[dominant].vertices;
        }
    }
    ev.weightL1 = n > 0 ? l1sum / n : 0.0;
}

/// All meshes' posed vertices stacked, as stackedPositions stacks them.
Eigen::MatrixX3d stacked(const std::vector<Eigen::MatrixX3d>& meshes, Eigen::Index rows) {
    Eigen::MatrixX3d all(rows, 3);
    int row = 0;
    for (const auto& P : meshes) all.middleRows(row, P.rows()) = P, row += static_cast<int>(P.rows());
    return all;
}

/// Deformation over every frame of the reference clips: both rigs posed by the reference's rotations.
void scoreDeformation(RigEvaluation& ev, const Character& result, const Character& reference, const RigEvaluationParams& params,
                      const std::vector<int>& match, const std::vector<int>& refOfRes, Eigen::Index resultRows, double pct) {
    const Skeleton& fs = reference.skeleton;
    const int n = static_cast<int>(match.size());
    double dsum = 0;
    long long dcount = 0;
    std::vector<int> identity(fs.jointCount());
    for (int k = 0; k < fs.jointCount(); ++k) identity[k] = k;
    ev.vertexErrors.assign(n, {});
    for (int i = 0; i < n; ++i) ev.vertexErrors[i].resultVertex = match[i];
    for (int c = 0; c < static_cast<int>(reference.animations.size()); ++c) {
        const Animation& clip = reference.animations[c];
        if (!params.clip.empty() && clip.name != params.clip) continue;
        ++ev.clips;
        const int frames = std::max(1, static_cast<int>(std::round(clip.duration * params.framesPerSecond)) + 1);
        for (int f = 0; f < frames; ++f) {
            const double time = std::min(f / params.framesPerSecond, clip.duration);
            const Matrix4dList local = sampleLocalPose(fs, clip, time);
            std::vector<Eigen::Quaterniond> rot(fs.jointCount());
            for (int k = 0; k < fs.jointCount(); ++k) {
                Eigen::Vector3d t, s;
                decompose(local[k], t, rot[k], s);
            }
            const Eigen::MatrixX3d Aref = stacked(poseByRotations(reference, identity, rot), n);
            const Eigen::MatrixX3d Ares = stacked(poseByRotations(result, refOfRes, rot), resultRows);
            for (int i = 0; i < n; ++i) {
                const double d = (Ares.row(match[i]) - Aref.row(i)).norm() * pct;
                if (!std::isfinite(d)) throw SolverError("posed result has non-finite vertex positions");
                dsum += d;
                ++dcount;
                ev.deformMax = std::max(ev.deformMax, d);
                if (d > ev.vertexErrors[i].deformMax) ev.vertexErrors[i].deformMax = d, ev.vertexErrors[i].clip = clip.name;
            }
            ++ev.frames;
        }
    }
    if (!params.clip.empty() && ev.clips == 0)
        throw InputError(nameOr(reference.sourcePath, "<reference>"), "has no clip named '" + params.clip + "'");
    ev.deformMean = dcount > 0 ? dsum / dcount : 0.0;
}

}  // namespace

RigEvaluation evaluateRig(const Character& result, const Character& reference, const RigEvaluationParams& params) {
    if (!result.isRigged()) throw InputError(nameOr(result.sourcePath, "<result>"), "is not rigged");
    if (!reference.isRigged()) throw InputError(nameOr(reference.sourcePath, "<reference>"), "is not rigged");
    RigEvaluation ev;
    const Eigen::MatrixX3d Vref = stackedPositions(reference), Vres = stackedPositions(result);
    ev.diagonal = boundingBoxDiagonal(Vref);
    const double pct = 100.0 / std::max(ev.diagonal, 1e-300);
    const std::vector<int> refOfRes = scoreJoints(ev, result, reference, pct);

    // Vertices by position. Coincident vertices (the weld's tolerance) are told apart by their normals.
    const std::vector<int> match = nearestRows(Vres, Vref, std::max(ev.diagonal * 0.01, 1e-9), allNormals(result),
                                               allNormals(reference), 1e-7 * ev.diagonal);
    ev.matchedVertices = static_cast<int>(match.size());
    for (int i = 0; i < Vref.rows(); ++i)
        ev.maxVertexMismatch = std::max(ev.maxVertexMismatch, (Vres.row(match[i]) - Vref.row(i)).norm() * pct);
    if (ev.maxVertexMismatch > 1e-3)
        ev.warnings.push_back("result and reference vertices differ by up to " + std::to_string(ev.maxVertexMismatch) +
                              "% of the diagonal: not the same mesh?");
    scoreWeights(ev, result, reference, match, refOfRes);
    scoreDeformation(ev, result, reference, params, match, refOfRes, Vres.rows(), pct);
    return ev;
}

}  // namespace rt
