// libFuzzer harness: arbitrary bytes as a marker file. loadMarkers must either return pairs or throw
// rt::InputError; resolving against small meshes must never read out of range.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/markers/marker_io.h"
#include "fuzz/fuzz_support.h"

namespace {

rt::TriMesh tetrahedron() {
    rt::TriMesh m;
    m.V.resize(4, 3);
    m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    m.F.resize(4, 3);
    m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
    return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const rt::TriMesh mesh = tetrahedron();
    const std::string path = rt::fuzz::writeInput("markers", ".json", data, size);
    if (path.empty()) return 0;
    try {
        std::vector<std::string> warnings;
        const rt::MarkerSet set = rt::loadMarkers(path, mesh, mesh, &warnings);
        for (const auto& p : set.pairs)
            if (p.source < 0 || p.source >= mesh.vertexCount() || p.target < 0 || p.target >= mesh.vertexCount())
                __builtin_trap();  // resolved markers must index the meshes
    } catch (const rt::InputError&) {
    }
    return 0;
}
