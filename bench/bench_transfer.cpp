// rigtransfer-bench-transfer: the whole transfer (load, weld, pose fit, correspondence, skeleton, skin, clips,
// export: runTransferJob, as `rigtransfer-cli transfer` runs it) of m_naked onto f_dress with BOTH sides
// detailed: the rigged source and the target's artist rig subdivided alike (rt::subdivideCharacter: 1:4
// midpoint levels, then 1:3 centroid splits; same surfaces, weights interpolated), the target written as a
// static OBJ, the committed marker file (resolved by position). Each row runs in a forked child, so its peak
// memory (VmHWM) and CPU time are its own; the files are written beforehand. After the timing the child
// scores the written result against the subdivided artist rig (evaluateRig, as `rigtransfer-cli evaluate`).
// "exp" = log(total_i / total_{i-1}) / log(size_i / size_{i-1}), size = source V + target V.
//
// usage: rigtransfer-bench-transfer [--rows LIST] [--blender] [--coarse] [--repeat N] [--max-vertices V]
//   --rows: comma-separated row labels (default all): L0 L1 L2 L3 L4 250k 1M
//   --blender: beside each row, Blender's Data Transfer (bench/blender_data_transfer.py, headless Blender)
//              on the same pair as a whole process, and the ratio RigTransfer / Blender
//   --coarse: the former table instead (616-vertex m_naked onto m_robe subdivided; best of --repeat, ms)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_process.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/mesh/subdivide_character.h"
#include "core/pipeline/transfer_pipeline.h"
#include "core/evaluation/rig_evaluation.h"

using namespace rt;

namespace {

using Clock = std::chrono::steady_clock;
using bench::cpuSeconds;
using bench::peakMiB;

double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

struct Level {
    const char* label;
    int sourceMidpoint, sourceCentroid, targetMidpoint, targetCentroid;
};

const Level kLevels[] = {{"L0", 0, 0, 0, 0}, {"L1", 1, 0, 1, 0}, {"L2", 2, 0, 2, 0}, {"L3", 3, 0, 3, 0},
                         {"L4", 4, 0, 4, 0}, {"250k", 3, 2, 3, 2}, {"1M", 0, 0, 4, 2}};

const char* kStages[] = {"load", "weld", "pose fit", "correspondence", "skeleton", "skin", "clips", "export"};
constexpr int kStageCount = 8;

struct Row {
    int sourceV = 0, targetV = 0;
    double stage[kStageCount] = {};
    double total = 0, cpu = 0, peak = 0;
    double deformMean = -1, deformMax = -1, jointMean = -1, weightL1 = -1;
    bool ok = false;
    char error[200] = "";
};

struct Files {
    std::string source, target, reference, output;
};

Files writePair(const std::string& dir, const Level& level, const Character& source, const Character& reference) {
    Files f;
    const std::string stem = dir + "/" + level.label;
    f.source = stem + "_m_naked.glb";
    f.target = stem + "_f_dress.obj";
    f.reference = stem + "_f_dress.glb";
    f.output = stem + "_result.glb";
    if (!std::filesystem::exists(f.reference)) {
        saveCharacter(subdivideCharacter(source, level.sourceMidpoint, level.sourceCentroid), f.source);
        const Character ref = subdivideCharacter(reference, level.targetMidpoint, level.targetCentroid);
        saveCharacter(staticCharacter(ref), f.target);
        saveCharacter(ref, f.reference);
    }
    return f;
}

Row measure(const Files& f, const std::string& markers) {
    Row row;
    TransferJob job;
    job.source = f.source;
    job.target = f.target;
    job.markers = markers;
    job.output = f.output;
    const double cpu0 = cpuSeconds();
    const auto t0 = Clock::now();
    const TransferResult res = runTransferJob(job);
    row.total = seconds(t0);
    row.cpu = cpuSeconds() - cpu0;
    row.peak = peakMiB();
    for (const StageTiming& t : res.timings)
        for (int k = 0; k < kStageCount; ++k)
            if (t.stage == kStages[k]) row.stage[k] += t.seconds;
    row.targetV = res.targetSurface.mesh.vertexCount();
    row.sourceV = weldSurface(loadCharacter(f.source)).mesh.vertexCount();
    const RigEvaluation e = evaluateRig(loadCharacter(f.output), loadCharacter(f.reference));
    row.deformMean = e.deformMean;
    row.deformMax = e.deformMax;
    row.jointMean = e.jointMean;
    row.weightL1 = e.weightL1;
    row.ok = true;
    return row;
}

/// Runs `work` in a forked child and returns its Row.
template <typename F>
Row inChild(F work) {
    int fd[2];
    if (pipe(fd) != 0) return {};
    std::fflush(stdout);  // else the child's exit or freopen writes the parent's buffered output again
    const pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        Row row;
        try {
            row = work();
        } catch (const std::exception& e) {
            std::snprintf(row.error, sizeof row.error, "%s", e.what());
        }
        if (write(fd[1], &row, sizeof row) != sizeof row) _exit(1);
        _exit(0);
    }
    close(fd[1]);
    Row row;
    if (read(fd[0], &row, sizeof row) != sizeof row) std::snprintf(row.error, sizeof row.error, "child died");
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return row;
}

struct BlenderRun {
    double wall = -1, cpu = -1, transfer = -1;
};

/// Blender's Data Transfer (weights only) on the pair as a whole process; `transfer` = the script's own
/// timing of the data-transfer step (import and export excluded).
BlenderRun runBlender(const Files& f, const std::string& script) {
    BlenderRun b;
    const std::string log = f.output + ".blender.log";
    const std::string out = f.output + ".blender.glb";
    const double cpu0 = cpuSeconds(RUSAGE_CHILDREN);
    const auto t0 = Clock::now();
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
        if (!freopen(log.c_str(), "w", stdout) || !freopen(log.c_str(), "a", stderr)) _exit(127);
        execlp("blender", "blender", "-b", "--factory-startup", "--python-exit-code", "1", "-P", script.c_str(), "--",
               f.source.c_str(), f.target.c_str(), out.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    b.wall = seconds(t0);
    b.cpu = cpuSeconds(RUSAGE_CHILDREN) - cpu0;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        b.wall = -1;
        return b;
    }
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("RT_BLENDER transfer_seconds=", 0) == 0) b.transfer = std::stod(line.substr(28));
    std::filesystem::remove(out);
    return b;
}

int coarseTable(int repeat, int maxVertices) {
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
                const auto t0 = Clock::now();
                const TransferResult res = transferRig(source, target, markers);
                const auto t1 = Clock::now();
                saveCharacter(res.character, out);
                best[6] = std::min(best[6], seconds(t1));
                best[7] = std::min(best[7], seconds(t0));
                for (int k = 0; k < 6; ++k)
                    for (const StageTiming& t : res.timings)
                        if (t.stage == stages[k]) best[k] = std::min(best[k], t.seconds);
            }
            std::printf("%9d", mesh.vertexCount());
            for (double b : best) std::printf(" %8.1f", b * 1e3);
            std::printf("\n");
            std::fflush(stdout);
        }
        mesh = subdivideMidpoint(mesh);
    }
    std::filesystem::remove(out);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int repeat = 3, maxVertices = 120000;
    bool blender = false, coarse = false;
    std::string rows;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--max-vertices") && i + 1 < argc) maxVertices = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--rows") && i + 1 < argc) rows = "," + std::string(argv[++i]) + ",";
        else if (!std::strcmp(argv[i], "--blender")) blender = true;
        else if (!std::strcmp(argv[i], "--coarse")) coarse = true;
        else {
            std::fprintf(stderr, "usage: rigtransfer-bench-transfer [--rows L0,L1,L2,L3,L4,250k,1M] [--blender] [--coarse [--repeat N] [--max-vertices V]]\n");
            return 2;
        }
    }
    if (coarse) return coarseTable(repeat, maxVertices);

    const std::string samples = RT_BENCH_SAMPLES, markers = std::string(RT_BENCH_MARKERS) + "/m_naked_to_f_dress.json";
    const std::string script = std::string(RT_BENCH_DIR) + "/blender_data_transfer.py";
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rt_bench_detailed";
    std::filesystem::create_directories(dir);
    const Character source = loadCharacter(samples + "/m_naked.gltf");
    const Character reference = loadCharacter(samples + "/f_dress.gltf");

    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) < 0) load[0] = -1;
    const char* threads = std::getenv("OMP_NUM_THREADS");
    const char* dynamic = std::getenv("OMP_DYNAMIC");
    std::printf("m_naked -> f_dress, both subdivided (Ln: n 1:4 midpoint levels; 250k: 3 + two 1:3 centroid splits; 1M: the\n"
                "616-vertex source onto f_dress 4 + 2), whole runTransferJob in a forked child; load average at start %.2f, "
                "%ld cores online, OMP_NUM_THREADS=%s, OMP_DYNAMIC=%s\n",
                load[0], sysconf(_SC_NPROCESSORS_ONLN), threads ? threads : "(unset)", dynamic ? dynamic : "(unset: dynamic)");
    std::printf("| row | source V | target V | load | weld | pose fit | corresp. | skeleton | skin | clips | export | total wall (s) | CPU (s) | exp | peak MiB | deform mean %% | deform max %% | joint mean %% | weight L1 |%s\n",
                blender ? " Blender wall (s) | Blender transfer (s) | ratio |" : "");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|%s\n", blender ? "---:|---:|---:|" : "");
    std::fflush(stdout);
    double prevTotal = 0, prevSize = 0;
    for (const Level& level : kLevels) {
        if (!rows.empty() && rows.find("," + std::string(level.label) + ",") == std::string::npos) continue;
        const Files f = writePair(dir.string(), level, source, reference);
        const Row row = inChild([&] { return measure(f, markers); });
        if (!row.ok) {
            std::printf("| %s | failed: %s |\n", level.label, row.error);
            continue;
        }
        std::printf("| %s | %d | %d |", level.label, row.sourceV, row.targetV);
        for (double s : row.stage) std::printf(" %.3f |", s);
        const double size = row.sourceV + row.targetV;
        char exponent[16] = "";
        if (prevSize > 0) std::snprintf(exponent, sizeof exponent, "%.2f", std::log(row.total / prevTotal) / std::log(size / prevSize));
        std::printf(" %.3f | %.3f | %s | %.0f | %.3f | %.3f | %.3f | %.3f |", row.total, row.cpu, exponent, row.peak,
                    row.deformMean, row.deformMax, row.jointMean, row.weightL1);
        prevTotal = row.total;
        prevSize = size;
        if (blender) {
            const BlenderRun b = runBlender(f, script);
            if (b.wall < 0) std::printf(" failed (%s.blender.log) | | |", f.output.c_str());
            else std::printf(" %.3f | %.3f | %.2f |", b.wall, b.transfer, row.total / b.wall);
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
