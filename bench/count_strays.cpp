// Counts the stray vertices of rigged characters (SkinTransferParams::strayHops, replaceStrayWeights): the
// sweep that chose the rule's constant (docs/quality.md, issue 12, session 17). For each file, at each count of
// bones: how many vertices have a dominant joint at least that many bones from every neighbour's, or lie in a
// small patch of such vertices on another branch (session 21).
// usage: rigtransfer-count-strays [--hops 2,3,4] FILE...   (exit 2 when a file cannot be read as a rigged character)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/mesh/character.h"
#include "core/rig/weight_touchup.h"

int main(int argc, char** argv) {
    std::vector<int> hops = {2, 3, 4};
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--hops") && i + 1 < argc) {
            hops.clear();
            for (const char* p = argv[++i]; *p;) {
                char* end = nullptr;
                const long h = std::strtol(p, &end, 10);
                if (end == p || h < 1) {
                    std::fprintf(stderr, "usage error: --hops needs whole numbers >= 1 separated by commas\n");
                    return 64;
                }
                hops.push_back(static_cast<int>(h));
                p = *end == ',' ? end + 1 : end;
            }
        } else {
            files.emplace_back(argv[i]);
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: rigtransfer-count-strays [--hops 2,3,4] FILE...\n");
        return 64;
    }
    std::printf("| file | vertices |");
    for (int h : hops) std::printf(" >= %d bones |", h);
    std::printf("\n| --- | ---: |");
    for (size_t k = 0; k < hops.size(); ++k) std::printf(" ---: |");
    std::printf("\n");
    int failed = 0;
    for (const std::string& file : files) {
        try {
            const rt::Character c = rt::loadCharacter(file);
            if (!c.isRigged()) throw rt::InputError(file, "not a rigged character (no skeleton or no skin weights)");
            const rt::WeldedSurface surface = rt::weldSurface(c);
            const auto neighbours = rt::vertexAdjacency(surface.mesh);
            std::printf("| %s | %d |", file.c_str(), surface.mesh.vertexCount());
            for (int h : hops) {
                rt::VertexWeights W = rt::weldedWeights(c, surface);
                std::printf(" %d |", rt::replaceStrayWeights(W, neighbours, c.skeleton, h));
            }
            std::printf("\n");
        } catch (const rt::InputError& e) {
            std::fprintf(stderr, "%s\n", e.what());
            ++failed;
        }
    }
    return failed > 0 ? 2 : 0;
}
