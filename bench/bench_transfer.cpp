// rigtransfer-bench-transfer: wall time of the whole transfer (correspondence + skeleton + skin + clips +
// .glb export) of m_naked onto m_robe subdivided to about 2k, 6k, 25k and 100k target vertices.
// usage: rigtransfer-bench-transfer [--repeat N] [--max-vertices V]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/pipeline/transfer_pipeline.h"

using namespace rt;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

int main(int argc, char** argv) {
    int repeat = 3;
    int maxVertices = 120000;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--max-vertices")) maxVertices = std::atoi(argv[++i]);
    }
    const std::string samples = RT_BENCH_SAMPLES, markerDir = RT_BENCH_MARKERS;
    const Character source = loadCharacter(samples + "/m_naked.gltf");
    const Character robe = loadCharacter(samples + "/m_robe.obj");
    const WeldedSurface sw = weldSurface(source), rw = weldSurface(robe);
    // Subdivision keeps the original vertices first, so marker indices stay valid.
    const MarkerSet markers = loadMarkers(markerDir + "/m_naked_to_m_robe.json", sw.mesh, rw.mesh);
    const std::string out = (std::filesystem::temp_directory_path() / "rt_bench_transfer.glb").string();

    std::printf("m_naked (%d vertices) -> m_robe subdivided, %d runs each, best wall time in ms\n", source.vertexCount(), repeat);
    const char* stages[] = {"weld", "pose fit", "correspondence", "skeleton", "skin", "clips"};
    std::printf("%9s %8s %8s %8s %8s %8s %8s %8s %9s\n", "target V", "weld", "pose fit", "corresp", "skeleton", "skin", "clips", "export", "total");
    TriMesh mesh = rw.mesh;
    while (mesh.vertexCount() <= maxVertices) {
        if (mesh.vertexCount() >= 1500) {
            Character target;
            target.sourcePath = "m_robe (subdivided)";
            Mesh m;
            m.name = "m_robe";
            m.V = mesh.V;
            m.F = mesh.F;
            target.meshes.push_back(m);
            double best[8] = {1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9};
            for (int r = 0; r < repeat; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                const TransferResult res = transferRig(source, target, markers);
                const auto t1 = std::chrono::steady_clock::now();
                saveCharacter(res.character, out);
                const double exportSeconds = seconds(t1);
                double total = seconds(t0);
                for (int k = 0; k < 6; ++k)
                    for (const StageTiming& t : res.timings)
                        if (t.stage == stages[k]) best[k] = std::min(best[k], t.seconds);
                best[6] = std::min(best[6], exportSeconds);
                best[7] = std::min(best[7], total);
            }
            std::printf("%9d %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %9.1f\n", mesh.vertexCount(), best[0] * 1e3, best[1] * 1e3,
                        best[2] * 1e3, best[3] * 1e3, best[4] * 1e3, best[5] * 1e3, best[6] * 1e3, best[7] * 1e3);
            std::fflush(stdout);
        }
        mesh = subdivideMidpoint(mesh);
    }
    std::filesystem::remove(out);
    return 0;
}
