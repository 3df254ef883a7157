#pragma once
// Shared by the harnesses: the readers take file paths, so each input is written to a scratch file.
// They live in $TMPDIR (scripts/fuzz.sh points it at a folder it removes afterwards), else /tmp.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace rt::fuzz {

/// The folder for scratch files: $TMPDIR when set, else /tmp.
inline std::string scratchDir() {
    const char* dir = std::getenv("TMPDIR");
    return dir && *dir ? std::string(dir) : std::string("/tmp");
}

/// Writes `data` to <scratch>/rt-fuzz-<name>-<pid><ext>; returns the path, or "" if it cannot be written.
inline std::string writeInput(const char* name, const char* ext, const uint8_t* data, size_t size) {
    const std::string path = scratchDir() + "/rt-fuzz-" + std::string(name) + "-" + std::to_string(getpid()) + ext;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return {};
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path;
}

}  // namespace rt::fuzz
