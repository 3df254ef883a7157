// libFuzzer harness: arbitrary bytes as a .rtproj project file. loadProject must either return a
// project or throw rt::InputError; a loaded project must save and load again to the same content.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/project/project.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string dir = rt::fuzz::scratchDir() + "/rt-fuzz-project-" + std::to_string(getpid());
    static const bool made = [] { return mkdir(dir.c_str(), 0700) == 0 || errno == EEXIST; }();
    if (!made) return 0;
    const std::string path = rt::fuzz::writeInput("project", ".rtproj", data, size);
    if (path.empty()) return 0;
    try {
        const rt::Project p = rt::loadProject(path);
        const std::string again = dir + "/again.rtproj";
        rt::saveProject(p, again);
        const rt::Project q = rt::loadProject(again);
        if (q.markers.size() != p.markers.size() || q.sourcePath != p.sourcePath || q.targetPath != p.targetPath)
            __builtin_trap();  // a project that loads must survive its own save
    } catch (const rt::InputError&) {
    }
    return 0;
}
