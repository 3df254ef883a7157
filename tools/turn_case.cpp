// rigtransfer-turn-case: one test-set case turned about the vertical (issue 18's measurement,
// scripts/suggest_set.sh): the reference turned as the set's invariance cases are (transformCharacter),
// its static copy as the target (OBJ) and the marker file with its target side moved along.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/evaluation/target_maker.h"

int main(int argc, char** argv) {
    using namespace rt;
    if (argc != 6) {
        std::cerr << "usage: rigtransfer-turn-case SOURCE REFERENCE MARKERS DEGREES OUT_PREFIX\n"
                     "  writes OUT_PREFIX.gltf (reference), OUT_PREFIX.obj (target), OUT_PREFIX.json (markers)\n";
        return 64;
    }
    char* end = nullptr;
    const double degrees = std::strtod(argv[4], &end);
    if (*argv[4] == '\0' || *end != '\0' || !std::isfinite(degrees)) {
        std::cerr << "usage error: DEGREES must be a number, got '" << argv[4] << "'\n";
        return 64;
    }
    try {
        const std::string prefix = argv[5];
        const Character source = loadCharacter(argv[1]);
        const Character reference = loadCharacter(argv[2]);
        const Character turned = transformCharacter(
            reference, similarityTransform(1.0, Eigen::Vector3d::UnitY(), degrees, Eigen::Vector3d::Zero()));
        const MarkerSet markers = loadMarkers(argv[3], weldSurface(source).mesh, weldSurface(reference).mesh);
        saveCharacter(turned, prefix + ".gltf");
        saveCharacter(staticCharacter(turned), prefix + ".obj");
        saveMarkers(moveMarkerTargets(markers, weldSurface(turned).mesh), prefix + ".json");
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    }
}
