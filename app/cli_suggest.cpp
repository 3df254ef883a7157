// rigtransfer-cli suggest-markers: marker pairs proposed without a hand-placed marker (issue 18).
#include <iomanip>
#include <iostream>

#include "app/cli_common.h"
#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/suggest_markers.h"

namespace rt::cli {

void printLoadWarnings(const std::string& file, const Character& ch);  // cli_main.cpp

int runSuggestMarkers(const Args& args) {
    const std::string source = args.value("source"), target = args.value("target");
    std::string output = args.value("o");  // or --output (Args)
    if (source.empty() || target.empty() || output.empty())
        throw UsageError("suggest-markers needs --source S --target T -o M.json");
    for (const std::string& assignment : args.values("param"))
        if (assignment.rfind("suggest.", 0) != 0)
            throw UsageError("suggest-markers takes only --param suggest.NAME=VALUE, got '" + assignment + "'");
    SuggestMarkersParams params = suggestParamsFromOptions(args);
    params.count = args.integer("k", params.count);
    if (params.count < 3) throw UsageError("-k must be at least 3");
    params.minConfidence = args.number("min-confidence", params.minConfidence);
    if (!(params.minConfidence >= 0 && params.minConfidence <= 1)) throw UsageError("--min-confidence must be in 0..1");
    const Character src = loadCharacter(source), dst = loadCharacter(target);
    printLoadWarnings(source, src);
    printLoadWarnings(target, dst);
    const MarkerSuggestion s = suggestMarkers(src, dst, params, Progress({}, interruptFlag()));
    for (const auto& w : s.warnings) std::cerr << "warning: " << w << "\n";
    saveSuggestedMarkers(s, output, {source, target, "suggested by rigtransfer-cli suggest-markers"});
    if (!args.has("quiet")) {
        std::cout << std::fixed << std::setprecision(3);
        for (const SuggestedPair& p : s.pairs)
            std::cout << "  " << std::left << std::setw(24) << p.pair.name << std::right << " confidence " << p.confidence
                      << (p.chainCover ? "  (covers its chain)" : "") << "\n";
    }
    if (!args.has("quiet") && !s.searchDegrees.empty()) {
        std::cout << "limb search, turned first (degrees):";
        for (size_t j = 0; j < s.searchDegrees.size(); ++j)
            if (s.searchDegrees[j] > 0) std::cout << " " << src.skeleton.joints[j].name << " " << std::setprecision(1) << s.searchDegrees[j];
        std::cout << "\n";
    }
    if (!args.has("quiet") && s.fit.posed) {
        std::cout << (s.startPoses.empty() ? "posed the source by its skeleton (degrees):" : "then posed by its skeleton (degrees):");
        for (size_t j = 0; j < s.fit.turnDegrees.size(); ++j)
            if (s.fit.turnDegrees[j] > 0) std::cout << " " << src.skeleton.joints[j].name << " " << std::setprecision(1) << s.fit.turnDegrees[j];
        std::cout << "\n";
    }
    std::cout << "wrote " << output << ": " << s.pairs.size() << " suggested pairs (" << s.dropped.size()
              << " dropped), alignment distance " << std::setprecision(4) << 100 * s.alignmentDistance << " % of the diagonal, "
              << std::setprecision(2) << s.seconds << " s\n";
    return 0;
}

}  // namespace rt::cli
