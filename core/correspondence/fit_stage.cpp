#include "core/correspondence/fit_stage.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/correspondence/fit_solver.h"

namespace rt {

FitTarget makeTarget(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const MarkerSet& markers) {
    FitTarget t;
    t.mesh.V = V;
    t.mesh.F = F;
    t.normals = vertexNormals(t.mesh);
    t.tree.build(t.mesh);
    for (const MarkerPair& p : markers.pairs) t.markerGoal.push_back(V.row(p.target).transpose());
    return t;
}

namespace {

// A data term on the source vertex `v`: its nodes and weights (offset, normal and weights are the caller's).
FitTerm termAt(const Embedding& emb, int v) {
    FitTerm t;
    t.count = emb.count[v];
    t.node = emb.node[v];
    t.weight = emb.weight[v];
    return t;
}

// The working state of one stage: the inputs, the faces around each sample and the samples' 1-rings (only
// these are evaluated per round, not the whole, possibly huge, mesh), and per round the deformed positions
// of the rings, the samples' normals and their closest points on the target.
class Stage {
public:
    Stage(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& sourceF, const Embedding& emb, const std::vector<int>& samples,
          const std::vector<int>& targetSamples, const FitTarget& target, const MarkerSet& markers,
          const CorrespondenceParams& params)
        : m_rest(rest), m_sourceF(sourceF), m_emb(emb), m_samples(samples), m_targetSamples(targetSamples), m_target(target),
          m_markers(markers), m_params(params), m_cosMax(std::cos(params.maxNormalAngle * M_PI / 180.0)),
          m_invNs(1.0 / std::max<size_t>(samples.size(), 1)), m_hint(rest.rows(), -1), m_facesOf(rest.rows()), m_Y(rest),
          m_sampleNormal(rest.rows(), Eigen::Vector3d::Zero()), m_hits(samples.size()) {
        std::vector<char> isSample(rest.rows(), 0);
        for (int j : samples) isSample[j] = 1;
        for (Eigen::Index f = 0; f < sourceF.rows(); ++f)
            for (int k = 0; k < 3; ++k)
                if (isSample[sourceF(f, k)]) m_facesOf[sourceF(f, k)].push_back(static_cast<int>(f));
        for (int j : samples)
            for (int f : m_facesOf[j])
                for (int k = 0; k < 3; ++k) m_ring.push_back(sourceF(f, k));
        std::sort(m_ring.begin(), m_ring.end());
        m_ring.erase(std::unique(m_ring.begin(), m_ring.end()), m_ring.end());
    }

    // The rings deformed by U; the samples' normals and closest points in parallel (each on its own).
    void placeSamples(const Eigen::VectorXd& U) {
        const int nring = static_cast<int>(m_ring.size()), nsamples = static_cast<int>(m_samples.size());
#pragma omp parallel for schedule(static)
        for (int r = 0; r < nring; ++r) {
            const int i = m_ring[r];
            m_Y.row(i) = m_rest.row(i);
            for (int a = 0; a < m_emb.count[i]; ++a) m_Y.row(i) += m_emb.weight[i][a] * U.segment<3>(3 * m_emb.node[i][a]).transpose();
        }
#pragma omp parallel for schedule(static)
        for (int k = 0; k < nsamples; ++k) {
            const int j = m_samples[k];
            Eigen::Vector3d ns = Eigen::Vector3d::Zero();
            for (int f : m_facesOf[j]) {
                const Eigen::Vector3d a = m_Y.row(m_sourceF(f, 0)), b = m_Y.row(m_sourceF(f, 1)), c = m_Y.row(m_sourceF(f, 2));
                ns += (b - a).cross(c - a);
            }
            if (ns.squaredNorm() > 0) ns.normalize();
            m_sampleNormal[j] = ns;
            m_hits[k] = m_target.tree.closestWithin(m_Y.row(j).transpose(), m_params.maxDistance, m_hint[j]);
            m_hint[j] = m_hits[k].point.face;
        }
    }

    // Source → target: each sample's closest point (point-to-plane and point-to-point), in sample order.
    void addClosestPointTerms(std::vector<FitTerm>& terms) const {
        for (size_t k = 0; k < m_samples.size(); ++k) {
            const int j = m_samples[k];
            const Eigen::Vector3d& ns = m_sampleNormal[j];
            const ClosestPointTree::Hit& hit = m_hits[k];
            if (!(hit.squaredDistance <= m_params.maxDistance * m_params.maxDistance)) continue;
            const auto f = m_target.mesh.F.row(hit.point.face);
            Eigen::Vector3d nt = hit.point.bary[0] * m_target.normals.row(f[0]) + hit.point.bary[1] * m_target.normals.row(f[1]) +
                                 hit.point.bary[2] * m_target.normals.row(f[2]);
            if (nt.squaredNorm() <= 0) continue;
            nt.normalize();
            if (ns.dot(nt) < m_cosMax) continue;
            FitTerm t = termAt(m_emb, j);
            t.offset = m_rest.row(j).transpose() - hit.position;
            t.normal = nt;
            t.wPlane = m_invNs;
            t.wPoint = 0.1 * m_invNs;
            terms.push_back(t);
        }
    }

    // Coverage (target → source): target samples pull the nearest source sample, so parts of the target
    // without an obvious counterpart (a skirt between the legs) still get covered.
    void addCoverageTerms(std::vector<FitTerm>& terms) const {
        if (m_targetSamples.empty() || !(m_params.coverageWeight > 0)) return;
        const double wCover = m_params.coverageWeight / m_targetSamples.size();
        // Uniform grid (cell = maxDistance) over the current sample positions: 27 cells per query.
        const double cell = std::max(m_params.maxDistance, 1e-6);
        auto key = [cell](const Eigen::Vector3d& p, int dx, int dy, int dz) {
            const long long x = static_cast<long long>(std::floor(p.x() / cell)) + dx + (1 << 20);
            const long long y = static_cast<long long>(std::floor(p.y() / cell)) + dy + (1 << 20);
            const long long z = static_cast<long long>(std::floor(p.z() / cell)) + dz + (1 << 20);
            return (x << 42) | (y << 21) | z;
        };
        std::unordered_map<long long, std::vector<int>> grid;
        for (int j : m_samples) grid[key(m_Y.row(j).transpose(), 0, 0, 0)].push_back(j);
        for (int t : m_targetSamples) {
            const Eigen::Vector3d q = m_target.mesh.V.row(t);
            int best = -1;
            double bestD = m_params.maxDistance * m_params.maxDistance;
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const auto it = grid.find(key(q, dx, dy, dz));
                        if (it == grid.end()) continue;
                        for (int j : it->second) {
                            const double d = (m_Y.row(j).transpose() - q).squaredNorm();
                            if (d < bestD) {
                                bestD = d;
                                best = j;
                            }
                        }
                    }
            if (best < 0) continue;
            const Eigen::Vector3d nt = m_target.normals.row(t);
            if (nt.squaredNorm() <= 0 || m_sampleNormal[best].dot(nt) < m_cosMax) continue;
            FitTerm term = termAt(m_emb, best);
            term.offset = m_rest.row(best).transpose() - q;
            term.normal = nt;
            term.wPlane = wCover;
            term.wPoint = 0.1 * wCover;
            terms.push_back(term);
        }
    }

    // Each marker pair's source vertex pulled to its goal (point-to-point).
    void addMarkerTerms(std::vector<FitTerm>& terms) const {
        for (size_t m = 0; m < m_markers.pairs.size(); ++m) {
            const int v = m_markers.pairs[m].source;
            FitTerm t = termAt(m_emb, v);
            t.offset = m_rest.row(v).transpose() - m_target.markerGoal[m];
            t.wPoint = m_params.markerWeight * m_invNs;
            terms.push_back(t);
        }
    }

private:
    const Eigen::MatrixX3d& m_rest;
    const Eigen::MatrixX3i& m_sourceF;
    const Embedding& m_emb;
    const std::vector<int>& m_samples;
    const std::vector<int>& m_targetSamples;
    const FitTarget& m_target;
    const MarkerSet& m_markers;
    const CorrespondenceParams& m_params;
    const double m_cosMax, m_invNs;
    std::vector<int> m_hint;  // last round's closest face per sample
    std::vector<std::vector<int>> m_facesOf;
    std::vector<int> m_ring;
    Eigen::MatrixX3d m_Y;
    std::vector<Eigen::Vector3d> m_sampleNormal;
    std::vector<ClosestPointTree::Hit> m_hits;
};

}  // namespace

double runStage(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& sourceF, const Embedding& emb,
                const std::vector<int>& samples, const std::vector<int>& targetSamples, const FitTarget& target,
                const MarkerSet& markers, const CorrespondenceParams& params, const StageSettings& stage,
                Eigen::VectorXd& U, std::vector<std::string>& warnings, const Progress& progress) {
    Stage st(rest, sourceF, emb, samples, targetSamples, target, markers, params);
    double energy = 0;
    bool warnedUnconverged = false;
    FitCache cache;  // sparsity pattern and symbolic factorisation, reused
    for (int r = 0; r < stage.rounds; ++r) {
        const double s = stage.rounds > 1 ? double(r) / (stage.rounds - 1) : 1.0;
        FitProblem fp;
        fp.nodes = emb.nodes;
        fp.edges = emb.edges;
        fp.stiffness = stage.stiffnessStart * std::pow(stage.stiffnessEnd / stage.stiffnessStart, s);
        st.placeSamples(U);
        fp.terms.reserve(samples.size() + markers.pairs.size());
        st.addClosestPointTerms(fp.terms);
        st.addCoverageTerms(fp.terms);
        st.addMarkerTerms(fp.terms);
        const FitSolveStats stats = solveFit(fp, params.solver, U, progress.sub(s, s), &cache);
        if (!stats.converged && !warnedUnconverged) {
            warnings.push_back(std::string("fitting (") + solverName(params.solver) +
                               ") stopped before full convergence in some rounds: " + stats.message);
            warnedUnconverged = true;
        }
        energy = stats.energy;
        progress.update(double(r + 1) / stage.rounds, "fitting");
    }
    return energy;
}

}  // namespace rt
