// rigtransfer-cli: the batch front end over rigtransfer_core.
// Exit codes: 0 ok, 1 other error, 2 bad input, 3 solver failure, 130 cancelled, 64 usage.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <new>
#include <stdexcept>

#include <signal.h>

#include "app/cli_common.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/io/inspect.h"

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int sig) {
    // First signal: ask the running stage to stop (it throws Cancelled at its next progress update, the
    // staged export folder is removed on the way out). Second: the default action, at once.
    if (g_interrupted.exchange(true)) {
        std::signal(sig, SIG_DFL);
        std::raise(sig);
    }
}

void installInterruptHandlers() {
    struct sigaction sa {};
    sa.sa_handler = onInterrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

namespace rt::cli {

const std::atomic<bool>* interruptFlag() { return &g_interrupted; }

Solver solverOption(const std::string& name) {
    try {
        return solverFromName(name);
    } catch (const InputError& e) {
        throw UsageError(std::string("--solver: ") + e.problem());
    }
}

Args::Args(std::vector<std::string> argv, std::vector<std::string> flags) {
    auto isFlag = [&](const std::string& n) {
        for (const auto& f : flags)
            if (f == n) return true;
        return false;
    };
    for (size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
            std::string name = a.substr(a[1] == '-' ? 2 : 1);
            std::string val;
            const auto eq = name.find('=');
            if (eq != std::string::npos) {
                val = name.substr(eq + 1);
                name = name.substr(0, eq);
            } else if (!isFlag(name)) {
                if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
                val = argv[++i];
            }
            if (name == "output") name = "o";  // the long form of -o, for every command that has it
            if (!m_options.count(name)) m_order.push_back(name);
            m_options[name].push_back(val);
        } else {
            m_positional.push_back(a);
        }
    }
}

std::vector<std::string> Args::names() const { return m_order; }

std::vector<std::string> knownOptions(const Command& command) {
    std::vector<std::string> out;
    const std::string text = command.synopsis;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '-' || (i > 0 && text[i - 1] != ' ' && text[i - 1] != '[' && text[i - 1] != '|' && text[i - 1] != '/'))
            continue;
        size_t j = i + 1 < text.size() && text[i + 1] == '-' ? i + 2 : i + 1;
        const size_t from = j;
        while (j < text.size() && (std::islower(static_cast<unsigned char>(text[j])) || (j > from && text[j] == '-'))) ++j;
        if (j > from) out.push_back(text.substr(from, j - from));
        i = j;
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

namespace {

/// Edits (insert, delete, replace) from a to b.
size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = up;
        }
    }
    return row[b.size()];
}

}  // namespace

void rejectUnknownOptions(const Command& command, const Args& args) {
    const std::vector<std::string> known = knownOptions(command);
    for (const std::string& name : args.names()) {
        if (std::find(known.begin(), known.end(), name) != known.end()) continue;
        std::string nearest;
        size_t best = std::string::npos;
        for (const std::string& k : known)
            if (const size_t d = editDistance(name, k); d < best) best = d, nearest = k;
        const auto spelled = [](const std::string& n) { return (n.size() == 1 ? "-" : "--") + n; };
        std::string text = "unknown option " + spelled(name) + " for " + command.name;
        if (!nearest.empty() && best <= std::max<size_t>(2, name.size() / 3))
            text += " (did you mean " + spelled(nearest) + "?)";
        throw UsageError(text);
    }
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
    auto it = m_options.find(name);
    return it == m_options.end() ? fallback : it->second.back();
}

std::vector<std::string> Args::values(const std::string& name) const {
    auto it = m_options.find(name);
    return it == m_options.end() ? std::vector<std::string>{} : it->second;
}

double Args::number(const std::string& name, double fallback) const {
    if (!has(name)) return fallback;
    try {
        size_t used = 0;
        const double v = std::stod(value(name), &used);
        if (used != value(name).size()) throw std::invalid_argument("trailing");
        return v;
    } catch (const std::exception&) {
        throw UsageError("option --" + name + " expects a number, got '" + value(name) + "'");
    }
}

int Args::integer(const std::string& name, int fallback) const {
    const double v = number(name, fallback);
    if (v != static_cast<int>(v)) throw UsageError("option --" + name + " expects a whole number");
    return static_cast<int>(v);
}

/// The importer's repairs and notes (issue 14: each repair of a tolerant import is said).
void printLoadWarnings(const std::string& file, const Character& ch) {
    for (const auto& w : ch.warnings) std::cerr << "warning: " << file << ": " << w << "\n";
}

int runInspect(const Args& args) {
    if (args.positional().empty()) throw UsageError("inspect needs a FILE");
    int rc = 0;
    for (const auto& file : args.positional()) {
        const Character ch = loadCharacter(file);
        printLoadWarnings(file, ch);
        std::cout << (args.has("json") ? describeCharacterJson(ch) : describeCharacter(ch));
    }
    return rc;
}

int runConvert(const Args& args) {
    if (args.positional().size() != 2) throw UsageError("convert needs IN and OUT");
    ExportOptions options;
    options.maxInfluences = args.integer("max-influences", options.maxInfluences);
    if (options.maxInfluences < 1 || options.maxInfluences > 8) throw UsageError("--max-influences must be 1..8");
    const Character ch = loadCharacter(args.positional()[0]);
    printLoadWarnings(args.positional()[0], ch);
    saveCharacter(ch, args.positional()[1], options);
    std::cout << "wrote " << args.positional()[1] << "\n";
    return 0;
}

const std::vector<Command>& commands() {
    static const std::vector<Command> table = {
        {"inspect", "inspect FILE... [--json]       meshes, counts, joint tree, influences, clips, bounds", runInspect,
         {"json"}},
        {"convert", "convert IN OUT [--max-influences N]   re-export a character (.glb .gltf .dae .fbx .obj)", runConvert, {}},
        {"transfer", "transfer --source S --target T [--markers M.json] -o OUT.glb [more --target/--markers/-o] [--jobs J.json] [--solver NAME] [--max-influences N] [--baseline [nearest]] [--closest-point] [--max-distance F] [--max-angle DEG] [--smooth N] [--skin-stiffness S] [--marker-pull F] [--no-pose-fit] [--param NAME=VALUE] [--snap-markers] [--strict] [--quiet]", runTransfer,
         {"baseline", "closest-point", "quiet", "no-pose-fit", "snap-markers", "strict"}},
        {"evaluate", "evaluate --result OUT.glb --reference REF.gltf [--baseline B.glb] [--clip NAME] [--joints N] [--vertices N] [--json]   joint, weight, deformation error", runEvaluate,
         {"json"}},
        {"candidates", "candidates MESH -k K [--geodesic|--euclidean] [--seed S] -o heads.json   marker candidates", runCandidates, {"geodesic", "euclidean"}},
        {"correspond", "correspond --source S --target T --markers M.json [--solver cholesky|lbfgs|cg|lm] [--rounds N] -o corr.json", runCorrespond, {}},
        {"suggest-markers", "suggest-markers --source S --target T [-k N] [--min-confidence C] [--param suggest.NAME=VALUE] -o M.json [--quiet]   marker pairs proposed with a confidence each", runSuggestMarkers, {"quiet"}},
    };
    return table;
}

}  // namespace rt::cli

namespace {

void printHelp(std::ostream& out) {
    out << "rigtransfer-cli " RT_VERSION " - transfer a character's skeleton, skin and animations to a static mesh\n\n"
           "usage: rigtransfer-cli COMMAND [options]\n\ncommands:\n";
    for (const auto& c : rt::cli::commands()) out << "  " << c.synopsis << "\n";
    out << "\nexit codes: 0 ok, 1 error, 2 bad input, 3 solver failure, 64 usage, 130 cancelled\n";
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        printHelp(std::cout);
        return args.empty() ? 64 : 0;
    }
    if (args[0] == "--version") {
        std::cout << "rigtransfer-cli " RT_VERSION "\n";
        return 0;
    }
    for (const auto& cmd : rt::cli::commands()) {
        if (args[0] != cmd.name) continue;
        // COMMAND --help (or -h) anywhere: its synopsis, exit 0, nothing run.
        if (std::any_of(args.begin() + 1, args.end(), [](const std::string& a) { return a == "--help" || a == "-h"; })) {
            std::cout << "usage: rigtransfer-cli " << cmd.synopsis << "\n";
            return 0;
        }
        try {
            const rt::cli::Args parsed(std::vector<std::string>(args.begin() + 1, args.end()), cmd.flags);
            rt::cli::rejectUnknownOptions(cmd, parsed);
            installInterruptHandlers();
            const int rc = cmd.run(parsed);
            // Interrupted where no stage looks at the flag (loading, writing): the work done is whole.
            if (g_interrupted.load()) throw rt::Cancelled();
            return rc;
        } catch (const rt::cli::UsageError& e) {
            std::cerr << "usage error: " << e.what() << "\n  " << cmd.synopsis << "\n";
            return 64;
        } catch (const rt::InputError& e) {
            std::cerr << "error: " << e.what() << "\n";
            return 2;
        } catch (const rt::SolverError& e) {
            std::cerr << "error: " << e.what() << "\n";
            return 3;
        } catch (const rt::Cancelled&) {
            std::cerr << "error: cancelled\n";
            return 130;
        } catch (const std::bad_alloc&) {
            std::cerr << "error: not enough memory\n";
            return 1;
        } catch (const std::exception& e) {
            std::cerr << "error: " << e.what() << "\n";
            return 1;
        }
    }
    std::cerr << "error: unknown command '" << args[0] << "'\n\n";
    printHelp(std::cerr);
    return 64;
}
