#include "core/io/atomic_file.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include "core/error.h"

namespace rt {

namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, const std::string& text) {
    // The aside name is unique (random + a per-process count), so two saves at once cannot collide.
    static std::atomic<unsigned> saves{0};
    std::random_device entropy;
    char suffix[40];
    std::snprintf(suffix, sizeof suffix, ".tmp-%08x%04x", entropy(), saves.fetch_add(1) & 0xffffu);
    const fs::path tmp = path + suffix;
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw InputError(path, "cannot write (folder missing or not writable)");
        out << text;
        out.flush();
        if (!out) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw InputError(path, "write failed (disk full?)");
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw InputError(path, "cannot replace the file: " + ec.message());
    }
}

}  // namespace rt
