#pragma once
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace rt {

/// Limits on the JSON files RigTransfer reads (marker, project and job files): a parser builds a
/// node per bracket, so 50 MB of nested brackets would take about 2 GB before it is refused.
struct JsonFileLimits {
    std::size_t maxBytes = 64u << 20;  ///< larger files are refused before anything is parsed
    int maxDepth = 64;                 ///< deeper nesting of arrays and objects is refused
};
constexpr std::size_t kMarkerFileMaxBytes = 32u << 20;    ///< 32 MB: about 150,000 marker pairs
constexpr std::size_t kProjectFileMaxBytes = 512u << 20;  ///< 512 MB: a correspondence of about 5 M vertices
constexpr std::size_t kJobFileMaxBytes = 16u << 20;

/// The text of the JSON file `path` (`what` names the kind: "marker file"), checked against `limits`
/// without parsing: its size, and its nesting depth by a scan that skips strings.
/// \throws InputError naming `path`: missing or unreadable, too large (size and limit), nested too deeply.
std::string readJsonFileText(const std::string& path, const std::string& what, const JsonFileLimits& limits);

/// `text` (from readJsonFileText) parsed. \throws InputError(path, problem + " (" + the parser's message + ")").
nlohmann::json parseJsonText(const std::string& text, const std::string& path, const std::string& problem);

/// Nesting depth of arrays and objects in `text` (strings skipped; no other validation); stops
/// counting once `stopAbove` is exceeded and returns that depth.
int jsonNestingDepth(const std::string& text, int stopAbove);

}  // namespace rt
