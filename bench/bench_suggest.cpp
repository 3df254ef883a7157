// rigtransfer-bench-suggest: wall time of suggestMarkers (issue 18: ≤ 2 s for a 25k ↔ 25k pair) for
// m_naked onto f_dress and horse_celtic onto horse_tessalian, both sides subdivided (midpoints; a new
// vertex takes the mean weights of the old vertices next to it) to about 2k, 7k and 27k vertices.
// usage: rigtransfer-bench-suggest [--repeat N] [--stages]   (--stages: seconds per progress step of the last run)
#include <chrono>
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
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--stages")) stages = true;
    }
    const std::string samples = RT_BENCH_SAMPLES;
    std::printf("| pair | source vertices | target vertices | pairs | best of %d, s |\n| --- | ---: | ---: | ---: | ---: |\n", repeat);
    for (const auto& [from, to] : {std::pair{"m_naked.gltf", "f_dress.obj"}, {"horse_celtic.gltf", "horse_tessalian.obj"}}) {
        const Character source = loadCharacter(samples + "/" + from);
        const WeldedSurface sw = weldSurface(source);
        TriMesh src = sw.mesh, dst = weldSurface(loadCharacter(samples + "/" + to)).mesh;
        std::vector<std::vector<Influence>> weights = weldedWeights(source, sw);
        for (int level = 0; level <= 3; ++level) {
            if (level > 0) subdivide(src, &weights), subdivide(dst, nullptr);
            double best = 1e300;
            size_t pairs = 0;
            std::map<std::string, double> stageSeconds;  // --stages: where the time goes (last run)
            for (int r = 0; r < repeat; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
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
                best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                pairs = s.pairs.size();
            }
            std::printf("| %s → %s | %d | %d | %zu | %.3f |\n", from, to, src.vertexCount(), dst.vertexCount(), pairs, best);
            if (stages)
                for (const auto& [name, sec] : stageSeconds) std::printf("|   %s | | | | %.3f |\n", name.c_str(), sec);
            std::fflush(stdout);
        }
    }
    return 0;
}
