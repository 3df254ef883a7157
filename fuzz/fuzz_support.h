#pragma once
// Shared by the harnesses: the readers take file paths, so each input is written to a scratch file.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace rt::fuzz {

/// Writes `data` to /tmp/rt-fuzz-<name>-<pid><ext>; returns the path, or "" if it cannot be written.
inline std::string writeInput(const char* name, const char* ext, const uint8_t* data, size_t size) {
    const std::string path = "/tmp/rt-fuzz-" + std::string(name) + "-" + std::to_string(getpid()) + ext;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return {};
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path;
}

}  // namespace rt::fuzz
