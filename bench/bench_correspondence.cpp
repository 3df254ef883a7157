// rigtransfer-bench-corr: wall time and peak memory per stage (candidates, alignment, fairing,
// fitting, correspondence) and per solver, m_naked onto f_dress at ~2k/25k/100k/250k target vertices.
// Large meshes are the samples refined by 1:4 midpoint subdivision (rt::subdivideMidpoint) and 1:3
// centroid splits (same surface; original vertex indices and so the marker files stay valid).
// Each measurement runs in a forked child so its peak RSS (VmHWM) is its own.
//
// usage: rigtransfer-bench-corr [SAMPLES_DIR MARKERS_DIR] [--quick] [--cholesky-only] [--huge]
// --huge: only the large-input check, a 1.2M-triangle target (f_dress, two 1:4 and four 1:3 splits)
// against the 250k-vertex source, Cholesky only.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "bench/bench_process.h"
#include "core/correspondence/correspondence.h"
#include "core/io/character_io.h"
#include "core/markers/candidates.h"
#include "core/markers/marker_io.h"

namespace {

using rt::bench::cpuSeconds;
using rt::bench::peakMiB;
using Clock = std::chrono::steady_clock;

rt::TriMesh splitCentroids(const rt::TriMesh& m) {
    rt::TriMesh out;
    const int n = m.vertexCount();
    out.V.resize(n + m.faceCount(), 3);
    out.V.topRows(n) = m.V;
    out.F.resize(3 * m.faceCount(), 3);
    for (int f = 0; f < m.faceCount(); ++f) {
        const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2), d = n + f;
        out.V.row(d) = (m.V.row(a) + m.V.row(b) + m.V.row(c)) / 3.0;
        out.F.row(3 * f) << a, b, d;
        out.F.row(3 * f + 1) << b, c, d;
        out.F.row(3 * f + 2) << c, a, d;
    }
    return out;
}

rt::TriMesh refine(rt::TriMesh m, int midpoint, int centroid) {
    for (int i = 0; i < midpoint; ++i) m = rt::subdivideMidpoint(m);
    for (int i = 0; i < centroid; ++i) m = splitCentroids(m);
    return m;
}

struct Level {
    const char* label;
    int midpoint, centroid;
    int targetMidpoint = -1, targetCentroid = -1;  ///< -1: as the source
};

struct Row {
    int sourceV = 0, targetV = 0, targetF = 0;
    double candidates = 0, alignment = 0, fairing = 0, fitting = 0, correspondence = 0, total = 0, peak = 0;
    double meanResidual = 0;
    double cpu = 0;  // user+sys seconds of the correspondence run
};

Row measure(const std::string& samples, const std::string& markers, const Level& level, rt::Solver solver,
            bool withCandidates) {
    const rt::TriMesh s0 = rt::weldSurface(rt::loadCharacter(samples + "/m_naked.gltf")).mesh;
    const rt::TriMesh t0 = rt::weldSurface(rt::loadCharacter(samples + "/f_dress.gltf")).mesh;
    const rt::MarkerSet m = rt::loadMarkers(markers + "/m_naked_to_f_dress.json", s0, t0);
    const rt::TriMesh s = refine(s0, level.midpoint, level.centroid);
    const rt::TriMesh t = level.targetMidpoint < 0 ? refine(t0, level.midpoint, level.centroid)
                                                   : refine(t0, level.targetMidpoint, level.targetCentroid);
    Row row;
    row.sourceV = s.vertexCount();
    row.targetV = t.vertexCount();
    row.targetF = t.faceCount();
    if (withCandidates) {
        const auto c0 = Clock::now();
        rt::CandidateParams cp;
        cp.count = 100;
        rt::computeCandidates(t, cp);
        row.candidates = std::chrono::duration<double>(Clock::now() - c0).count();
    }
    std::string step;
    const double cpu0 = cpuSeconds();
    auto mark = Clock::now();
    const auto start = mark;
    double* slot = nullptr;
    auto sink = [&](double, std::string_view st) {
        if (st == step) return;
        const auto now = Clock::now();
        if (slot) *slot += std::chrono::duration<double>(now - mark).count();
        mark = now;
        step = std::string(st);
        slot = step == "alignment" ? &row.alignment : step == "fairing" ? &row.fairing
             : step == "fitting"   ? &row.fitting   : &row.correspondence;
    };
    rt::CorrespondenceParams params;
    params.solver = solver;
    if (const char* e = std::getenv("RT_BENCH_SAMPLES_N")) params.maxSamples = std::atoi(e);
    if (const char* e = std::getenv("RT_BENCH_NODES")) params.reducedNodes = std::atoi(e);
    if (const char* e = std::getenv("RT_BENCH_ROUNDS")) params.fairingRounds = std::atoi(e);
    const rt::CorrespondenceResult r = rt::computeCorrespondence(s, t, m, params, rt::Progress(sink));
    const auto end = Clock::now();
    if (slot) *slot += std::chrono::duration<double>(end - mark).count();
    row.total = std::chrono::duration<double>(end - start).count();
    row.cpu = cpuSeconds() - cpu0;
    for (double d : r.targetResidual) row.meanResidual += d;
    row.meanResidual /= r.targetResidual.size();
    row.peak = peakMiB();
    return row;
}

}  // namespace

int main(int argc, char** argv) {
    std::string samples = RT_BENCH_SAMPLES, markers = RT_BENCH_MARKERS;
    bool quick = false, cholOnly = false, huge = false;
    std::vector<std::string> pos;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--quick") == 0) quick = true;
        else if (std::strcmp(argv[i], "--cholesky-only") == 0) cholOnly = true;
        else if (std::strcmp(argv[i], "--huge") == 0) huge = cholOnly = true;
        else pos.emplace_back(argv[i]);
    }
    if (pos.size() == 2) {
        samples = pos[0];
        markers = pos[1];
    }
    // 1:4 midpoint levels 1, 3, 4 of f_dress (1.9k, 30k, 119k) and level 3 + two 1:3 splits (266k).
    std::vector<Level> levels = {{"2k", 1, 0}, {"25k", 3, 0}, {"100k", 4, 0}, {"250k", 3, 2}};
    if (huge) levels = {{"1.2M triangles", 3, 2, 2, 4}};
    std::vector<std::pair<rt::Solver, const char*>> solvers;
    for (const std::string& name : rt::solverNames()) solvers.emplace_back(rt::solverFromName(name), rt::solverName(rt::solverFromName(name)));
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) < 0) load[0] = -1;
    std::printf("load average at start: %.2f (2-core machine; wall times grow with other load, CPU times less so)\n", load[0]);
    std::printf("m_naked -> f_dress, default parameters (20 rounds, per-vertex up to 5000 source vertices else 600 nodes, <= 2500 samples), 1 thread\n");
    std::printf("| target V (F) | source V | solver   | candidates k=100 (s) | alignment (s) | fairing (s) | fitting (s) | correspondence (s) | total corr. wall (s) | total corr. CPU (s) | peak RSS (MiB) | mean residual |\n");
    std::printf("|---------:|---------:|----------|------:|------:|------:|------:|------:|------:|------:|------:|------:|\n");
    std::fflush(stdout);
    for (size_t li = 0; li < levels.size(); ++li) {
        if (quick && li > 1) break;
        for (size_t si = 0; si < solvers.size(); ++si) {
            // The first-order and LM solvers are measured up to 100k (they are for comparison).
            if (si > 0 && (li > 2 || cholOnly)) continue;
            int fd[2];
            if (pipe(fd) != 0) return 1;
            const pid_t pid = fork();
            if (pid == 0) {
                close(fd[0]);
                Row row;
                try {
                    row = measure(samples, markers, levels[li], solvers[si].first, si == 0);
                } catch (const std::exception& e) {
                    std::fprintf(stderr, "error: %s\n", e.what());
                    _exit(1);
                }
                if (write(fd[1], &row, sizeof row) != sizeof row) _exit(1);
                _exit(0);
            }
            close(fd[1]);
            Row row;
            const bool ok = read(fd[0], &row, sizeof row) == sizeof row;
            close(fd[0]);
            int status = 0;
            waitpid(pid, &status, 0);
            if (!ok) {
                std::printf("| %s | | %s | failed |\n", levels[li].label, solvers[si].second);
                continue;
            }
            char cand[32] = "";
            if (si == 0) std::snprintf(cand, sizeof cand, "%.3f", row.candidates);
            std::printf("| %d (%d) | %d | %-8s | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.0f | %.4f |\n", row.targetV,
                        row.targetF, row.sourceV, solvers[si].second, cand, row.alignment, row.fairing, row.fitting,
                        row.correspondence, row.total, row.cpu, row.peak, row.meanResidual);
            std::fflush(stdout);
        }
    }
    return 0;
}
