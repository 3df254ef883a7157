#include "core/pipeline/input_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

namespace rt {

InputError nameInputFile(const InputError& e, const JobFiles& files) {
    const std::string& p = e.path();
    const std::string& problem = e.problem();
    const auto startsWith = [&](const char* word) { return problem.rfind(word, 0) == 0; };
    const std::string* file = nullptr;
    if (p == "<source>") file = &files.source;
    else if (p == "<target>") file = &files.target;
    else if (p == "<markers>") file = &files.markers;
    else if (p == "<correspondence input>" && startsWith("source")) file = &files.source;
    else if (p == "<correspondence input>" && startsWith("target")) file = &files.target;
    if (!file || file->empty()) return e;
    return InputError(*file, problem);
}

namespace {

std::string point(const Eigen::RowVector3d& x) {
    std::ostringstream s;
    s << "(" << x[0] << ", " << x[1] << ", " << x[2] << ")";
    return s.str();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

}  // namespace

void checkWeldedSurface(const Character& character, const WeldedSurface& surface, const std::string& path) {
    const int faces = character.faceCount();
    if (faces == 0 || character.vertexCount() == 0) return;  // "has no triangles" is reported elsewhere
    // Distances from the median position; the spread of the others is their 90th percentile. A median
    // ignores a few wild vertices, which bounding boxes and the weld tolerance do not.
    Eigen::RowVector3d centre;
    for (int k = 0; k < 3; ++k) {
        std::vector<double> c;
        for (const Mesh& m : character.meshes)
            for (int v = 0; v < m.vertexCount(); ++v) c.push_back(m.V(v, k));
        centre[k] = median(std::move(c));
    }
    std::vector<double> d;
    int worstMesh = -1, worstVertex = -1;
    double worst = -1.0;
    for (int mi = 0; mi < static_cast<int>(character.meshes.size()); ++mi) {
        const Mesh& m = character.meshes[mi];
        for (int v = 0; v < m.vertexCount(); ++v) {
            d.push_back((m.V.row(v) - centre).norm());
            if (d.back() > worst) worst = d.back(), worstMesh = mi, worstVertex = v;
        }
    }
    std::nth_element(d.begin(), d.begin() + static_cast<long>(0.9 * (d.size() - 1)), d.end());
    const double spread = d[static_cast<size_t>(0.9 * (d.size() - 1))];
    const int kept = surface.mesh.faceCount();
    const bool collapsed = kept * 2 < faces;
    const bool extreme = worst > 1e4 * spread;
    const Mesh& wm = character.meshes[worstMesh];
    bool used = false;
    for (int f = 0; f < wm.faceCount() && !used; ++f) used = (wm.F.row(f).array() == worstVertex).any();
    const std::string merged = "welding by position merged away " + std::to_string(faces - kept) + " of " +
                               std::to_string(faces) + " faces";
    if (extreme && (used || collapsed)) {
        char ratio[32];
        std::snprintf(ratio, sizeof ratio, "%.3g", spread > 0 ? worst / spread : HUGE_VAL);
        throw InputError(path, "vertex " + std::to_string(worstVertex) + " of mesh " + std::to_string(worstMesh) +
                                   (wm.name.empty() ? std::string() : " '" + wm.name + "'") + " lies at " +
                                   point(wm.V.row(worstVertex)) + ", " + ratio +
                                   " times farther out than the rest of the mesh (a stray or corrupt vertex" +
                                   (used ? "" : ", used by no face") + "); " +
                                   (collapsed ? merged : std::string("it would dominate bounds and tolerances")) +
                                   ". Remove it");
    }
    if (collapsed)
        throw InputError(path, merged + ": the mesh is degenerate");
}

std::string outOfMemoryMessage(const std::string& file, long long vertices) {
    std::string what;
    if (vertices >= 0) {
        what = std::to_string(vertices) + " vertices";
    } else {
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(file, ec);
        char s[48];
        std::snprintf(s, sizeof s, "a %.1f MB file", ec ? 0.0 : static_cast<double>(bytes) / (1u << 20));
        what = s;
    }
    return "not enough memory for " + file + " (" + what + ")";
}

}  // namespace rt
