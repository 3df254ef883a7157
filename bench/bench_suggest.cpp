// rigtransfer-bench-suggest: wall time of suggestMarkers (issue 18: ≤ 2 s for a 25k ↔ 25k pair) for
// m_naked onto f_dress and horse_celtic onto horse_tessalian, both sides subdivided (midpoints; a new
// vertex takes the mean weights of the old vertices next to it) to about 2k, 7k and 27k vertices.
// usage: rigtransfer-bench-suggest [--repeat N] [--stages] [--level L]
//   --stages: seconds per progress step of the last run; --level: only that subdivision level (0..3).
// Wall time (best of N) and the process's CPU time of that run (all threads): on a shared machine the
// wall time waits for the other processes, the CPU time does not.
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

#include "core/io/character_io.h"
#include "core/markers/suggest_markers.h"

using namespace rt;

namespace {

void subdivide(TriMesh& mesh, std::vector<std::vector<Influence>>* weights) {
    const int n0 = mesh.vertexCount();
    mesh = subdivideMidpoint(mesh);
    if (!weights) return;
    std::vector<std::map<int, double>> sum(mesh.vertexCount());
    for (int f = 0; f < mesh.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int v = mesh.F(f, k);
            if (v < n0) continue;
            for (int l = 0; l < 3; ++l) {
                const int u = mesh.F(f, l);
                if (u < n0)
                    for (const Influence& inf : (*weights)[u]) sum[v][inf.joint] += inf.weight;
            }
        }
    weights->resize(mesh.vertexCount());
    for (int v = n0; v < mesh.vertexCount(); ++v) {
        double total = 0;
        for (const auto& [j, w] : sum[v]) total += w;
        (*weights)[v].clear();
        for (const auto& [j, w] : sum[v]) (*weights)[v].push_back({j, w / total});
    }
}

}  // namespace

int main(int argc, char** argv) {
    int repeat = 3;
    bool stages = false;
    int onlyLevel = -1;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--level") && i + 1 < argc) onlyLevel = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--stages")) stages = true;
    }
    const std::string samples = RT_BENCH_SAMPLES;
    std::printf("| pair | source vertices | target vertices | pairs | digest | best of %d, s | CPU s |\n| --- | ---: | ---: | ---: | --- | ---: | ---: |\n", repeat);
    for (const auto& [from, to] : {std::pair{"m_naked.gltf", "f_dress.obj"}, {"horse_celtic.gltf", "horse_tessalian.obj"}}) {
        const Character source = loadCharacter(samples + "/" + from);
        const WeldedSurface sw = weldSurface(source);
        TriMesh src = sw.mesh, dst = weldSurface(loadCharacter(samples + "/" + to)).mesh;
        std::vector<std::vector<Influence>> weights = weldedWeights(source, sw);
        for (int level = 0; level <= 3; ++level) {
            if (level > 0) subdivide(src, &weights), subdivide(dst, nullptr);
            if (onlyLevel >= 0 && level != onlyLevel) continue;
            double best = 1e300, bestCpu = 0;
            unsigned long long digest = 0;
            size_t pairs = 0;
            std::map<std::string, double> stageSeconds;  // --stages: where the time goes (last run)
            for (int r = 0; r < repeat; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                const std::clock_t c0 = std::clock();
                std::string step;
                auto last = t0;
                stageSeconds.clear();
                const Progress progress([&](double, std::string_view name) {
                    const auto now = std::chrono::steady_clock::now();
                    if (!step.empty()) stageSeconds[step] += std::chrono::duration<double>(now - last).count();
                    last = now;
                    if (!name.empty()) step = std::string(name);
                });
                const MarkerSuggestion s = suggestMarkers(source.skeleton, src, weights, dst, {}, progress);
                const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (wall < best) best = wall, bestCpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
                pairs = s.pairs.size();
                digest = 1469598103934665603ull;  // FNV-1a of the pairs (indices, confidence to 1e-9): a change shows
                for (const SuggestedPair& p : s.pairs)
                    for (long long x : {static_cast<long long>(p.pair.source), static_cast<long long>(p.pair.target),
                                        std::llround(p.confidence * 1e9)})
                        digest = (digest ^ static_cast<unsigned long long>(x)) * 1099511628211ull;
            }
            std::printf("| %s → %s | %d | %d | %zu | %016llx | %.3f | %.3f |\n", from, to, src.vertexCount(), dst.vertexCount(), pairs,
                        digest, best, bestCpu);
            if (stages)
                for (const auto& [name, sec] : stageSeconds) std::printf("|   %s | | | | | %.3f | |\n", name.c_str(), sec);
            std::fflush(stdout);
        }
    }
    return 0;
}
