#include "core/correspondence/correspondence.h"

#include <Eigen/Geometry>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <random>
#include <unordered_map>
#include <sstream>

#include "core/correspondence/closest_matches.h"
#include "core/correspondence/closest_point.h"
#include "core/correspondence/contact_weld.h"
#include "core/correspondence/fit_solver.h"
#include "core/correspondence/threads.h"
#include "core/error.h"
#include "core/markers/candidates.h"
#include "core/markers/marker_spread.h"

namespace rt {
namespace {

constexpr const char* kInput = "<correspondence input>";

std::vector<std::pair<int, int>> uniqueEdges(const Eigen::MatrixX3i& F) {
    std::vector<std::pair<int, int>> e;
    e.reserve(F.rows() * 3);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int a = F(f, k), b = F(f, (k + 1) % 3);
            if (a != b) e.emplace_back(std::min(a, b), std::max(a, b));
        }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
}

void validate(const TriMesh& m, const char* which) {
    // "<source>" / "<target>": the pipeline (nameInputFile) puts in the file's name.
    const std::string file = std::string("<") + which + ">";
    if (m.vertexCount() == 0 || m.faceCount() == 0)
        throw InputError(file, std::string(which) + " mesh has no triangles");
    if (!m.V.allFinite()) throw InputError(file, std::string(which) + " mesh has non-finite coordinates");
    if (m.F.minCoeff() < 0 || m.F.maxCoeff() >= m.vertexCount())
        throw InputError(file, std::string(which) + " mesh has face indices out of range");
}

/// Runs `a` and `b` at the same time (two OpenMP sections; one after the other without threads) and
/// rethrows the first failure once both have ended (an exception must not leave a parallel region).
template <typename A, typename B>
void inParallel(A&& a, B&& b) {
    std::exception_ptr errors[2];
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
        try {
            a();
        } catch (...) {
            errors[0] = std::current_exception();
        }
#pragma omp section
        try {
            b();
        } catch (...) {
            errors[1] = std::current_exception();
        }
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// Implicit fairing with the markers pulled to common positions:
//   ((D+I) + t·(D − A) + w·Σ e_m e_mᵀ) X = (D+I) X0 + w·goal,   t = (length / mean edge length)²
// (uniform graph Laplacian; robust to degenerate triangles, where cotangent weights break).
Eigen::MatrixX3d fair(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& markerVertex,
                      const std::vector<Eigen::Vector3d>& goal, double length) {
    const int n = static_cast<int>(V.rows());
    const auto edges = uniqueEdges(F);
    double h = 0;
    int used = 0;
    for (const auto& [a, b] : edges) {
        const double l = (V.row(a) - V.row(b)).norm();
        if (l > 0) {
            h += l;
            ++used;
        }
    }
    if (used == 0 || length <= 0) return V;
    h /= used;
    const double t = std::pow(length / h, 2);
    std::vector<double> degree(n, 0.0);
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(edges.size() * 2 + n + markerVertex.size());
    for (const auto& [a, b] : edges) {
        degree[a] += 1;
        degree[b] += 1;
        trip.emplace_back(a, b, -t);
        trip.emplace_back(b, a, -t);
    }
    double meanDegree = 0;
    for (double d : degree) meanDegree += d;
    meanDegree /= std::max(n, 1);
    Eigen::MatrixX3d rhs(n, 3);
    for (int i = 0; i < n; ++i) {
        trip.emplace_back(i, i, degree[i] + 1 + t * degree[i]);
        rhs.row(i) = (degree[i] + 1) * V.row(i);
    }
    const double w = 1e3 * (1 + t) * (meanDegree + 1);
    for (size_t m = 0; m < markerVertex.size(); ++m) {
        trip.emplace_back(markerVertex[m], markerVertex[m], w);
        rhs.row(markerVertex[m]) += w * goal[m].transpose();
    }
    Eigen::SparseMatrix<double> K(n, n);
    K.setFromTriplets(trip.begin(), trip.end());
    // K is symmetric and diagonally dominant: Jacobi-preconditioned CG from the unfaired positions
    // converges in a few hundred iterations even at 250k vertices, far cheaper than a factorisation.
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg(K);
    cg.setTolerance(1e-7);
    cg.setMaxIterations(2000);
    Eigen::MatrixX3d X(n, 3);
    for (int k = 0; k < 3; ++k) {
        X.col(k) = cg.solveWithGuess(rhs.col(k), V.col(k));
        if (cg.info() != Eigen::Success && cg.error() > 1e-4) {
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);  // slow but certain
            if (ldlt.info() != Eigen::Success) throw SolverError("fairing: factorisation failed");
            X = ldlt.solve(rhs);
            break;
        }
    }
    if (!X.allFinite()) throw SolverError("fairing: solve failed");
    return X;
}

// Source vertex positions = rest + Σ weight·U[node]: every vertex its own node (small meshes) or a
// blend of the nearby geodesic P-center nodes (large meshes; the deformation is smooth anyway).
struct Embedding {
    int nodes = 0;
    std::vector<std::array<int, 4>> node;
    std::vector<std::array<double, 4>> weight;
    std::vector<int> count;
    std::vector<std::pair<int, int>> edges;
};

Embedding buildEmbedding(const TriMesh& mesh, int maxNodes, int reducedNodes, const Progress& progress) {
    Embedding e;
    const int n = mesh.vertexCount();
    e.node.resize(n);
    e.weight.resize(n);
    e.count.assign(n, 1);
    if (n <= maxNodes) {
        e.nodes = n;
        for (int i = 0; i < n; ++i) {
            e.node[i] = {i, 0, 0, 0};
            e.weight[i] = {1, 0, 0, 0};
        }
        e.edges = uniqueEdges(mesh.F);
        return e;
    }
    CandidateParams cp;
    cp.count = std::max(1, std::min(reducedNodes, maxNodes));
    cp.geodesic = true;
    cp.seed = 1;
    const CandidateResult cr = computeCandidates(mesh, cp, progress);
    e.nodes = static_cast<int>(cr.heads.size());
    std::vector<std::pair<int, int>> ne;
    for (const auto& [a, b] : uniqueEdges(mesh.F)) {
        const int ca = cr.clusterOf[a], cb = cr.clusterOf[b];
        if (ca != cb) ne.emplace_back(std::min(ca, cb), std::max(ca, cb));
    }
    std::sort(ne.begin(), ne.end());
    ne.erase(std::unique(ne.begin(), ne.end()), ne.end());
    e.edges = ne;
    std::vector<std::vector<int>> nbr(e.nodes);
    for (const auto& [a, b] : ne) {
        nbr[a].push_back(b);
        nbr[b].push_back(a);
    }
    std::vector<std::pair<double, int>> cand;
    for (int v = 0; v < n; ++v) {
        const int c = cr.clusterOf[v];
        cand.clear();
        const Eigen::RowVector3d p = mesh.V.row(v);
        cand.emplace_back((mesh.V.row(cr.heads[c]) - p).norm(), c);
        for (int o : nbr[c]) cand.emplace_back((mesh.V.row(cr.heads[o]) - p).norm(), o);
        std::sort(cand.begin(), cand.end());
        const int k = std::min<int>(4, static_cast<int>(cand.size()));
        const double dmax = cand.size() > 4 ? cand[4].first : 1.5 * cand[k - 1].first + 1e-12;
        double sum = 0;
        e.count[v] = k;
        for (int a = 0; a < k; ++a) {
            e.node[v][a] = cand[a].second;
            e.weight[v][a] = std::pow(std::max(0.0, 1 - cand[a].first / std::max(dmax, 1e-300)), 2);
            sum += e.weight[v][a];
        }
        if (sum <= 0) {
            e.count[v] = 1;
            e.node[v] = {c, 0, 0, 0};
            e.weight[v] = {1, 0, 0, 0};
        } else {
            for (int a = 0; a < k; ++a) e.weight[v][a] /= sum;
        }
    }
    return e;
}

Eigen::MatrixX3d deformed(const Eigen::MatrixX3d& rest, const Embedding& e, const Eigen::VectorXd& U) {
    Eigen::MatrixX3d Y = rest;
    const int n = static_cast<int>(rest.rows());
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i)
        for (int a = 0; a < e.count[i]; ++a) Y.row(i) += e.weight[i][a] * U.segment<3>(3 * e.node[i][a]).transpose();
    return Y;
}

struct FitTarget {
    TriMesh mesh;
    Eigen::MatrixX3d normals;
    ClosestPointTree tree;
    std::vector<Eigen::Vector3d> markerGoal;
};

FitTarget makeTarget(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const MarkerSet& markers) {
    FitTarget t;
    t.mesh.V = V;
    t.mesh.F = F;
    t.normals = vertexNormals(t.mesh);
    t.tree.build(t.mesh);
    for (const MarkerPair& p : markers.pairs) t.markerGoal.push_back(V.row(p.target).transpose());
    return t;
}

struct StageSettings {
    int rounds = 10;
    double stiffnessStart = 1, stiffnessEnd = 1e-3;
};

// Rounds of: closest points on the target (with rejection) → linearised energy → solve; stiffness
// decreasing geometrically.
double runStage(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& sourceF, const Embedding& emb,
                const std::vector<int>& samples, const std::vector<int>& targetSamples, const FitTarget& target, const MarkerSet& markers,
                const CorrespondenceParams& params, const StageSettings& stage, Eigen::VectorXd& U,
                std::vector<std::string>& warnings, const Progress& progress) {
    const double cosMax = std::cos(params.maxNormalAngle * M_PI / 180.0);
    const double invNs = 1.0 / std::max<size_t>(samples.size(), 1);
    double energy = 0;
    bool warnedUnconverged = false;
    std::vector<int> hint(rest.rows(), -1);  // last round's closest face per sample
    // Only the samples and their 1-rings are evaluated per round (not the whole, possibly huge, mesh).
    std::vector<std::vector<int>> facesOf(rest.rows());
    {
        std::vector<char> isSample(rest.rows(), 0);
        for (int j : samples) isSample[j] = 1;
        for (Eigen::Index f = 0; f < sourceF.rows(); ++f)
            for (int k = 0; k < 3; ++k)
                if (isSample[sourceF(f, k)]) facesOf[sourceF(f, k)].push_back(static_cast<int>(f));
    }
    std::vector<int> ring;
    for (int j : samples)
        for (int f : facesOf[j])
            for (int k = 0; k < 3; ++k) ring.push_back(sourceF(f, k));
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    Eigen::MatrixX3d Y = rest;
    std::vector<Eigen::Vector3d> sampleNormal(rest.rows(), Eigen::Vector3d::Zero());
    FitCache cache;                          // sparsity pattern and symbolic factorisation, reused
    std::vector<ClosestPointTree::Hit> hits(samples.size());
    for (int r = 0; r < stage.rounds; ++r) {
        const double s = stage.rounds > 1 ? double(r) / (stage.rounds - 1) : 1.0;
        FitProblem fp;
        fp.nodes = emb.nodes;
        fp.edges = emb.edges;
        fp.stiffness = stage.stiffnessStart * std::pow(stage.stiffnessEnd / stage.stiffnessStart, s);
        const int nring = static_cast<int>(ring.size()), nsamples = static_cast<int>(samples.size());
#pragma omp parallel for schedule(static)
        for (int r = 0; r < nring; ++r) {
            const int i = ring[r];
            Y.row(i) = rest.row(i);
            for (int a = 0; a < emb.count[i]; ++a) Y.row(i) += emb.weight[i][a] * U.segment<3>(3 * emb.node[i][a]).transpose();
        }
        // The samples' normals and closest points in parallel (each on its own), the terms in sample order.
#pragma omp parallel for schedule(static)
        for (int k = 0; k < nsamples; ++k) {
            const int j = samples[k];
            Eigen::Vector3d ns = Eigen::Vector3d::Zero();
            for (int f : facesOf[j]) {
                const Eigen::Vector3d a = Y.row(sourceF(f, 0)), b = Y.row(sourceF(f, 1)), c = Y.row(sourceF(f, 2));
                ns += (b - a).cross(c - a);
            }
            if (ns.squaredNorm() > 0) ns.normalize();
            sampleNormal[j] = ns;
            hits[k] = target.tree.closestWithin(Y.row(j).transpose(), params.maxDistance, hint[j]);
            hint[j] = hits[k].point.face;
        }
        fp.terms.reserve(samples.size() + markers.pairs.size());
        for (int k = 0; k < nsamples; ++k) {
            const int j = samples[k];
            const Eigen::Vector3d& ns = sampleNormal[j];
            const ClosestPointTree::Hit& hit = hits[k];
            if (!(hit.squaredDistance <= params.maxDistance * params.maxDistance)) continue;
            const auto f = target.mesh.F.row(hit.point.face);
            Eigen::Vector3d nt = hit.point.bary[0] * target.normals.row(f[0]) + hit.point.bary[1] * target.normals.row(f[1]) +
                                 hit.point.bary[2] * target.normals.row(f[2]);
            if (nt.squaredNorm() <= 0) continue;
            nt.normalize();
            if (ns.dot(nt) < cosMax) continue;
            FitTerm t;
            t.count = emb.count[j];
            t.node = emb.node[j];
            t.weight = emb.weight[j];
            t.offset = rest.row(j).transpose() - hit.position;
            t.normal = nt;
            t.wPlane = invNs;
            t.wPoint = 0.1 * invNs;
            fp.terms.push_back(t);
        }
        // Coverage (target → source): target samples pull the nearest source sample, so parts of the
        // target without an obvious counterpart (a skirt between the legs) still get covered.
        if (!targetSamples.empty() && params.coverageWeight > 0) {
            const double wCover = params.coverageWeight / targetSamples.size();
            // Uniform grid (cell = maxDistance) over the current sample positions: 27 cells per query.
            const double cell = std::max(params.maxDistance, 1e-6);
            auto key = [cell](const Eigen::Vector3d& p, int dx, int dy, int dz) {
                const long long x = static_cast<long long>(std::floor(p.x() / cell)) + dx + (1 << 20);
                const long long y = static_cast<long long>(std::floor(p.y() / cell)) + dy + (1 << 20);
                const long long z = static_cast<long long>(std::floor(p.z() / cell)) + dz + (1 << 20);
                return (x << 42) | (y << 21) | z;
            };
            std::unordered_map<long long, std::vector<int>> grid;
            for (int j : samples) grid[key(Y.row(j).transpose(), 0, 0, 0)].push_back(j);
            for (int t : targetSamples) {
                const Eigen::Vector3d q = target.mesh.V.row(t);
                int best = -1;
                double bestD = params.maxDistance * params.maxDistance;
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dz = -1; dz <= 1; ++dz) {
                            const auto it = grid.find(key(q, dx, dy, dz));
                            if (it == grid.end()) continue;
                            for (int j : it->second) {
                                const double d = (Y.row(j).transpose() - q).squaredNorm();
                                if (d < bestD) {
                                    bestD = d;
                                    best = j;
                                }
                            }
                        }
                if (best < 0) continue;
                const Eigen::Vector3d nt = target.normals.row(t);
                if (nt.squaredNorm() <= 0 || sampleNormal[best].dot(nt) < cosMax) continue;
                FitTerm term;
                term.count = emb.count[best];
                term.node = emb.node[best];
                term.weight = emb.weight[best];
                term.offset = rest.row(best).transpose() - q;
                term.normal = nt;
                term.wPlane = wCover;
                term.wPoint = 0.1 * wCover;
                fp.terms.push_back(term);
            }
        }
        for (size_t m = 0; m < markers.pairs.size(); ++m) {
            const int v = markers.pairs[m].source;
            FitTerm t;
            t.count = emb.count[v];
            t.node = emb.node[v];
            t.weight = emb.weight[v];
            t.offset = rest.row(v).transpose() - target.markerGoal[m];
            t.wPoint = params.markerWeight * invNs;
            fp.terms.push_back(t);
        }
        const FitSolveStats st = solveFit(fp, params.solver, U, progress.sub(s, s), &cache);
        if (!st.converged && !warnedUnconverged) {
            warnings.push_back(std::string("fitting (") + solverName(params.solver) +
                               ") stopped before full convergence in some rounds: " + st.message);
            warnedUnconverged = true;
        }
        energy = st.energy;
        progress.update(double(r + 1) / stage.rounds, "fitting");
    }
    return energy;
}

}  // namespace

Eigen::Matrix4d markerSimilarity(const TriMesh& source, const TriMesh& target, const MarkerSet& markers) {
    const int n = markers.size();
    if (n < 3) throw InputError("<markers>", "at least 3 marker pairs are needed for the alignment, got " + std::to_string(n));
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    for (int i = 0; i < n; ++i) {
        const MarkerPair& p = markers.pairs[i];
        src.col(i) = p.source >= 0 && p.source < source.vertexCount() ? Eigen::Vector3d(source.V.row(p.source))
                                                                        : p.sourcePosition;
        dst.col(i) = p.target >= 0 && p.target < target.vertexCount() ? Eigen::Vector3d(target.V.row(p.target))
                                                                        : p.targetPosition;
    }
    // Nearly collinear markers leave the rotation about their line to noise (kMinMarkerSpread).
    for (const auto& [X, side] : {std::pair<const Eigen::Matrix3Xd*, const char*>{&src, "source"}, {&dst, "target"}}) {
        const std::string problem = markerSpreadProblem(*X, markers, side);
        if (!problem.empty()) throw InputError("<markers>", problem);
    }
    Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
    if (!T.allFinite()) throw SolverError("marker alignment failed (non-finite similarity)");
    return T;
}

namespace {

/// Step 4-5 and the marker check of one fit; `result` holds steps 1-3 (alignment, residuals) on entry.
void fitOne(const TriMesh& source, const TriMesh& target, const MarkerSet& markers, const CorrespondenceParams& params,
            const Embedding& emb, const std::vector<int>& samples, const std::vector<int>& targetSamples,
            const Eigen::MatrixX3d& Vs, const Eigen::MatrixX3d& VsFair, const Eigen::MatrixX3d& Vt,
            const FitTarget& faired, const FitTarget& orig, double diag, const Eigen::RowVector3d& centre,
            CorrespondenceResult& result, const Progress& fitP, const Progress& outP);

/// Steps 1-5 of computeCorrespondence on the given surfaces, one result per entry of `stiffnessEnds` (the
/// alignment, fairing, deformation model, samples and target trees are shared; the fits run in parallel).
std::vector<CorrespondenceResult> fitAndReadOff(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                                const CorrespondenceParams& params, const std::vector<double>& stiffnessEnds,
                                                const Progress& progress) {
    validate(source, "source");
    validate(target, "target");
    if (markers.size() < 3)
        throw InputError("<markers>", "at least 3 marker pairs are needed, got " + std::to_string(markers.size()));
    for (int i = 0; i < markers.size(); ++i) {
        const MarkerPair& p = markers.pairs[i];
        if (p.source < 0 || p.source >= source.vertexCount() || p.target < 0 || p.target >= target.vertexCount())
            throw InputError("<markers>", "marker pair " + std::to_string(i) + " refers to a vertex out of range");
    }
    if (params.fairingRounds < 1) throw InputError(kInput, "fairingRounds must be at least 1");
    CorrespondenceResult result;

    // 1. Similarity alignment; everything below runs in target space scaled to unit diagonal.
    progress.update(0.0, "alignment");
    result.alignment = markerSimilarity(source, target, markers);
    const double diag = boundingBoxDiagonal(target.V);
    if (!(diag > 0)) throw InputError("<target>", "target mesh has zero extent");
    const Eigen::RowVector3d centre = 0.5 * (target.V.colwise().maxCoeff() + target.V.colwise().minCoeff());
    const Eigen::Matrix3d R = result.alignment.topLeftCorner<3, 3>();
    const Eigen::RowVector3d tr = result.alignment.topRightCorner<3, 1>().transpose();
    const Eigen::MatrixX3d Vs = (((source.V * R.transpose()).rowwise() + tr).rowwise() - centre) / diag;
    const Eigen::MatrixX3d Vt = (target.V.rowwise() - centre) / diag;
    for (const MarkerPair& p : markers.pairs)
        result.alignmentResidual.push_back((Vs.row(p.source) - Vt.row(p.target)).norm());
    progress.update(0.03, "alignment");

    // 2. Fair both meshes into smooth shapes that agree at the markers (their midpoints).
    const Progress fairP = progress.sub(0.03, 0.15);
    fairP.update(0.0, "fairing");
    std::vector<int> srcMarker, tgtMarker;
    std::vector<Eigen::Vector3d> common;
    for (const MarkerPair& p : markers.pairs) {
        srcMarker.push_back(p.source);
        tgtMarker.push_back(p.target);
        common.push_back(0.5 * (Vs.row(p.source) + Vt.row(p.target)).transpose());
    }
    // Both meshes at once (independent solves); a failure is rethrown after both ended.
    Eigen::MatrixX3d VsFair, VtFair;
    inParallel([&] { VsFair = fair(Vs, source.F, srcMarker, common, params.fairingLength); },
               [&] { VtFair = fair(Vt, target.F, tgtMarker, common, params.fairingLength); });
    fairP.update(1.0, "fairing");

    // 3. Deformation model and data samples of the source.
    const Progress fitP = progress.sub(0.15, 0.85);
    fitP.update(0.0, "fitting");
    const Embedding emb = buildEmbedding(TriMesh{Vs, source.F}, params.maxNodes, params.reducedNodes, Progress());
    result.nodes = emb.nodes;
    std::vector<int> samples;
    {
        std::vector<char> onFace(source.vertexCount(), 0);
        const Eigen::VectorXd A = faceAreas(source);
        for (int f = 0; f < source.faceCount(); ++f)
            if (A[f] > 0)
                for (int k = 0; k < 3; ++k) onFace[source.F(f, k)] = 1;
        for (int v = 0; v < source.vertexCount(); ++v)
            if (onFace[v]) samples.push_back(v);
        if (static_cast<int>(samples.size()) > params.maxSamples && params.maxSamples > 0) {
            std::mt19937 rng(7);
            std::shuffle(samples.begin(), samples.end(), rng);
            samples.resize(params.maxSamples);
            std::sort(samples.begin(), samples.end());
        }
    }

    std::vector<int> targetSamples;
    {
        std::vector<char> onFace(target.vertexCount(), 0);
        const Eigen::VectorXd A = faceAreas(target);
        for (int f = 0; f < target.faceCount(); ++f)
            if (A[f] > 0)
                for (int k = 0; k < 3; ++k) onFace[target.F(f, k)] = 1;
        for (int v = 0; v < target.vertexCount(); ++v)
            if (onFace[v]) targetSamples.push_back(v);
        const int cap = std::max(0, params.coverageSamples);
        if (static_cast<int>(targetSamples.size()) > cap) {
            std::mt19937 rng(11);
            std::shuffle(targetSamples.begin(), targetSamples.end(), rng);
            targetSamples.resize(cap);
            std::sort(targetSamples.begin(), targetSamples.end());
        }
    }

    // 4. Fit the faired source onto the faired target, then bring the detail back: each source vertex
    //    moves to the same face/barycentrics on the original target, and a finishing stage fits there.
    FitTarget faired, orig;
    inParallel([&] { faired = makeTarget(VtFair, target.F, markers); }, [&] { orig = makeTarget(Vt, target.F, markers); });
    const int fits = static_cast<int>(stiffnessEnds.size());
    std::vector<CorrespondenceResult> results(fits, result);
    std::vector<std::exception_ptr> errors(fits);
    // One fit per thread when there are several (their inner loops then run on that thread alone); the
    // first reports progress, the others only watch for cancellation.
#pragma omp parallel for schedule(static, 1) if (fits > 1)
    for (int k = 0; k < fits; ++k) {
        try {
            CorrespondenceParams pk = params;
            pk.stiffnessEnd = stiffnessEnds[k];
            const Progress p = k == 0 ? progress : progress.cancelOnly();
            fitOne(source, target, markers, pk, emb, samples, targetSamples, Vs, VsFair, Vt, faired, orig, diag, centre,
                   results[k], p.sub(0.15, 0.85), p.sub(0.85, 1.0));
        } catch (...) {
            errors[k] = std::current_exception();
        }
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return results;
}

void fitOne(const TriMesh& source, const TriMesh& target, const MarkerSet& markers, const CorrespondenceParams& params,
            const Embedding& emb, const std::vector<int>& samples, const std::vector<int>& targetSamples,
            const Eigen::MatrixX3d& Vs, const Eigen::MatrixX3d& VsFair, const Eigen::MatrixX3d& Vt,
            const FitTarget& faired, const FitTarget& orig, double diag, const Eigen::RowVector3d& centre,
            CorrespondenceResult& result, const Progress& fitP, const Progress& outP) {
    const int roundsA = std::max(1, (2 * params.fairingRounds) / 3);
    const int roundsB = std::max(1, params.fairingRounds - roundsA);
    result.rounds = roundsA + roundsB;
    StageSettings sa;
    sa.rounds = roundsA;
    sa.stiffnessStart = params.stiffnessStart;
    sa.stiffnessEnd = params.stiffnessEnd;
    Eigen::VectorXd U = Eigen::VectorXd::Zero(3 * emb.nodes);
    runStage(VsFair, source.F, emb, samples, targetSamples, faired, markers, params, sa, U, result.warnings, fitP.sub(0.0, 0.6));
    // Bring the detail back: the smooth deformation found between the faired shapes is applied to
    // the original source (same node displacements) and refined against the original target.
    fitP.update(0.6, "fitting");
    StageSettings sb;
    sb.rounds = roundsB;
    sb.stiffnessStart = std::min(params.stiffnessStart, 10 * params.stiffnessEnd);
    sb.stiffnessEnd = params.stiffnessEnd;
    result.finalEnergy =
        runStage(Vs, source.F, emb, samples, targetSamples, orig, markers, params, sb, U, result.warnings, fitP.sub(0.6, 1.0));
    const Eigen::MatrixX3d Y = deformed(Vs, emb, U);

    // 5. Read off the correspondence.
    outP.update(0.0, "correspondence");
    result.fittedSource.resize(Y.rows());
    result.sourceOnTarget.resize(Y.rows());
    const std::vector<ClosestPointTree::Hit> onTarget = orig.tree.closestAll(Y);
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
        result.fittedSource[i] = Y.row(i).transpose() * diag + centre.transpose();
        result.sourceOnTarget[i] = onTarget[i].position * diag + centre.transpose();
    }
    outP.update(0.3, "correspondence");
    for (int m = 0; m < markers.size(); ++m)
        result.markerResidual.push_back((Y.row(markers.pairs[m].source) - Vt.row(markers.pairs[m].target)).norm());
    ClosestPointTree fitted;
    fitted.build(TriMesh{Y, source.F});
    outP.update(0.5, "correspondence");
    result.targetToSource.resize(target.vertexCount());
    result.targetResidual.resize(target.vertexCount());
    // At a contact of two source parts the fitted copies of their coincident vertices are equally close:
    // the tie goes to the part whose normal (then whose part) agrees with the target vertex's.
    const TriMesh fittedMesh{Y, source.F};
    const std::vector<ClosestPointTree::Hit> hits = closestMatches(fitted, fittedMesh, TriMesh{Vt, target.F});
    for (int v = 0; v < target.vertexCount(); ++v) {
        result.targetToSource[v] = hits[v].point;
        result.targetResidual[v] = std::sqrt(hits[v].squaredDistance);
    }
    outP.update(1.0, "correspondence");
    // Inconsistent markers: pairs that the similarity cannot explain and the fit could not close.
    std::vector<int> order(markers.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return result.alignmentResidual[a] > result.alignmentResidual[b]; });
    std::vector<double> sorted = result.alignmentResidual;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::ostringstream worst;
    int listed = 0;
    for (int m : order) {
        const bool outlier = result.alignmentResidual[m] > std::max(4 * median, 0.08);
        const bool unresolved = result.markerResidual[m] > 0.02;
        if (!outlier && !unresolved) continue;
        if (listed == 5) break;
        const MarkerPair& p = markers.pairs[m];
        worst << (listed ? ", " : "") << "pair " << m << (p.name.empty() ? "" : " '" + p.name + "'")
              << " (aligned " << result.alignmentResidual[m] << ", fitted " << result.markerResidual[m] << ")";
        ++listed;
    }
    if (listed > 0)
        result.warnings.push_back("marker pairs look inconsistent (residuals in bbox-diagonal units), worst: " + worst.str());
}

}  // namespace

std::vector<CorrespondenceResult> computeCorrespondences(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                                         const CorrespondenceParams& params,
                                                         const std::vector<double>& stiffnessEnds, const Progress& progress) {
    if (stiffnessEnds.empty()) return {};
    useIdleCores();
    // Touching parts (kept apart by the weld for their weights) are one shape to the fit: fairing and fitting
    // run on the surfaces joined across their contacts, so a flap lying on a tunic is faired and fitted as
    // attached (as before parts were kept apart). The matches are then read off per part.
    const ContactWeld js = weldContacts(source), jt = weldContacts(target);
    if (!js.changed && !jt.changed) return fitAndReadOff(source, target, markers, params, stiffnessEnds, progress);
    MarkerSet joined = markers;
    for (MarkerPair& p : joined.pairs) {
        p.source = p.source >= 0 && p.source < source.vertexCount() ? js.joined[p.source] : -1;
        p.target = p.target >= 0 && p.target < target.vertexCount() ? jt.joined[p.target] : -1;
    }
    std::vector<CorrespondenceResult> results = fitAndReadOff(js.mesh, jt.mesh, joined, params, stiffnessEnds, progress);
    const double diag = boundingBoxDiagonal(target.V);
    for (CorrespondenceResult& r : results) {
        std::vector<Eigen::Vector3d> fitted(source.vertexCount()), onTarget(source.vertexCount());
        TriMesh fittedSource{Eigen::MatrixX3d(source.vertexCount(), 3), source.F};
        for (int v = 0; v < source.vertexCount(); ++v) {
            fitted[v] = r.fittedSource[js.joined[v]];
            onTarget[v] = r.sourceOnTarget[js.joined[v]];
            fittedSource.V.row(v) = fitted[v].transpose();
        }
        r.fittedSource = std::move(fitted);
        r.sourceOnTarget = std::move(onTarget);
        // Each target vertex on the fitted source as given: at a contact the tie goes to the part whose normal
        // (then whose part) agrees with the target vertex's own.
        ClosestPointTree tree;
        tree.build(fittedSource);
        const std::vector<ClosestPointTree::Hit> hits = closestMatches(tree, fittedSource, target);
        r.targetToSource.assign(target.vertexCount(), SurfacePoint{});
        r.targetResidual.assign(target.vertexCount(), 0.0);
        for (int v = 0; v < target.vertexCount(); ++v) {
            r.targetToSource[v] = hits[v].point;
            r.targetResidual[v] = std::sqrt(hits[v].squaredDistance) / diag;
        }
    }
    return results;
}

CorrespondenceResult computeCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                           const CorrespondenceParams& params, const Progress& progress) {
    return computeCorrespondences(source, target, markers, params, {params.stiffnessEnd}, progress).front();
}

}  // namespace rt
