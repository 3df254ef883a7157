#pragma once
// Shared by the rigtransfer-cli command files: a small argument parser and the command table.
#include <atomic>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/correspondence/correspondence.h"

namespace rt {
struct SuggestMarkersParams;
}

namespace rt::cli {

/// Wrong command line: exit 64 with the command's synopsis.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// `--solver NAME` (rt::solverNames); any other name is a usage error naming the solvers.
Solver solverOption(const std::string& name);

/// `--name value`, `--flag`, `-o value` and positional arguments.
class Args {
public:
    Args(std::vector<std::string> argv, std::vector<std::string> flags);
    bool has(const std::string& name) const { return m_options.count(name) > 0; }
    std::string value(const std::string& name, const std::string& fallback = {}) const;
    std::vector<std::string> values(const std::string& name) const;
    double number(const std::string& name, double fallback) const;
    int integer(const std::string& name, int fallback) const;
    const std::vector<std::string>& positional() const { return m_positional; }
    /// The option names given (without dashes; `--output` as `o`), each once, in the order first given.
    std::vector<std::string> names() const;

private:
    std::map<std::string, std::vector<std::string>> m_options;
    std::vector<std::string> m_order;  ///< the option names, in the order first given
    std::vector<std::string> m_positional;
};

struct Command {
    const char* name;
    const char* synopsis;
    int (*run)(const Args& args);
    std::vector<std::string> flags;  ///< options that take no value
};

/// The options `command` takes: every `--name` and `-x` of its synopsis (Args reads `--output` as `-o`).
std::vector<std::string> knownOptions(const Command& command);

/// A usage error for the first option in `args` that `command` does not take (a typo such as `--marker` would
/// otherwise run the transfer without markers), naming the nearest known one.
void rejectUnknownOptions(const Command& command, const Args& args);

/// Set by SIGINT / SIGTERM (cli_main.cpp): long stages get it through their Progress and stop with
/// Cancelled (exit 130); a second signal ends the process at once.
const std::atomic<bool>* interruptFlag();

/// Every command; defined in cli_main.cpp.
const std::vector<Command>& commands();

int runInspect(const Args& args);
int runTransfer(const Args& args);
int runEvaluate(const Args& args);
int runCandidates(const Args& args);
int runCorrespond(const Args& args);
int runSuggestMarkers(const Args& args);

/// `--param suggest.NAME=VALUE` of the options (cli_transfer.cpp): the suggestion's constants, for `transfer`
/// without --markers and for `suggest-markers`; other names are left to the transfer (setTransferParam).
SuggestMarkersParams suggestParamsFromOptions(const Args& args);

}  // namespace rt::cli
