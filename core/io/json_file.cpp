#include "core/io/json_file.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace rt {

namespace {

std::string megabytes(std::uintmax_t bytes) {
    char s[32];
    std::snprintf(s, sizeof s, "%.1f MB", static_cast<double>(bytes) / (1u << 20));
    return s;
}

}  // namespace

int jsonNestingDepth(const std::string& text, int stopAbove) {
    int depth = 0, deepest = 0;
    bool inString = false, escaped = false;
    for (const char c : text) {
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
            continue;
        }
        if (c == '"') inString = true;
        else if (c == '[' || c == '{') {
            if (++depth > deepest && (deepest = depth) > stopAbove) return deepest;
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return deepest;
}

std::string readJsonFileText(const std::string& path, const std::string& what, const JsonFileLimits& limits) {
    namespace fs = std::filesystem;
    std::error_code ec;
    // Size first, from the file system: a huge file is refused before a byte of it is read.
    const std::uintmax_t size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
    if (!ec && size > limits.maxBytes)
        throw InputError(path, "is " + megabytes(size) + "; a " + what + " is at most " + megabytes(limits.maxBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open " + what);
    std::string text;
    // Not a regular file (a pipe): read at most one byte past the limit.
    text.reserve(static_cast<std::size_t>(std::min<std::uintmax_t>(size, limits.maxBytes)));
    char buffer[65536];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
        text.append(buffer, static_cast<std::size_t>(in.gcount()));
        if (text.size() > limits.maxBytes)
            throw InputError(path, "is larger than " + megabytes(limits.maxBytes) + ", the limit for a " + what);
    }
    if (in.bad()) throw InputError(path, "cannot read " + what);
    const int depth = jsonNestingDepth(text, limits.maxDepth);
    if (depth > limits.maxDepth)
        throw InputError(path, "nests arrays or objects more than " + std::to_string(limits.maxDepth) +
                                   " levels deep; not a " + what);
    return text;
}

nlohmann::json parseJsonText(const std::string& text, const std::string& path, const std::string& problem) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path, problem + " (" + e.what() + ")");
    }
}

}  // namespace rt
