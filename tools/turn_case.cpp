// rigtransfer-turn-case: one test-set case turned about the vertical (issue 18's measurement,
// scripts/suggest_set.sh): the reference turned as the set's invariance cases are (transformCharacter),
// its static copy as the target (OBJ) and the marker file with its target side moved along.
// With --mirror-depth the target is the reference's static copy mirrored in depth (z → −z, faces turned
// over so that normals still point out) and then turned; a left/right symmetric body so mirrored stands like
// the reference turned by 180° more, which is then the reference (the anatomically right rig of that
// shape: its left arm is the arm on the mirrored body's left) and the markers' target side goes along
// (turned by 180° more, then snapped to the nearest vertex of the mirrored target). How far the two differ
// (the body's own asymmetry) is what `evaluate` reports as the vertex mismatch.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "core/evaluation/target_maker.h"

namespace {

/// The static copy of `c` mirrored in depth (z → −z) and moved by `A`: positions and normals, faces turned over.
rt::Character mirroredInDepth(const rt::Character& c, const Eigen::Matrix4d& A) {
    rt::Character out = rt::staticCharacter(c);
    const Eigen::Matrix3d R = A.block<3, 3>(0, 0);
    const Eigen::Vector3d t = A.block<3, 1>(0, 3);
    for (rt::Mesh& m : out.meshes) {
        for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
            Eigen::Vector3d p = m.V.row(v).transpose();
            p.z() = -p.z();
            m.V.row(v) = (R * p + t).transpose();
            if (v < m.N.rows()) {
                Eigen::Vector3d n = m.N.row(v).transpose();
                n.z() = -n.z();
                m.N.row(v) = (R * n).transpose();
            }
        }
        m.F.col(1).swap(m.F.col(2));
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace rt;
    const bool mirror = argc == 7 && !std::strcmp(argv[1], "--mirror-depth");
    if (mirror) --argc, ++argv;
    if (argc != 6) {
        std::cerr << "usage: rigtransfer-turn-case [--mirror-depth] SOURCE REFERENCE MARKERS DEGREES OUT_PREFIX\n"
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
        const auto turn = [](double deg) { return similarityTransform(1.0, Eigen::Vector3d::UnitY(), deg, Eigen::Vector3d::Zero()); };
        const Character turned = transformCharacter(reference, turn(mirror ? degrees + 180 : degrees));
        const MarkerSet markers = loadMarkers(argv[3], weldSurface(source).mesh, weldSurface(reference).mesh);
        saveCharacter(turned, prefix + ".gltf");
        MarkerSet moved = moveMarkerTargets(markers, weldSurface(turned).mesh);
        if (mirror) {
            const Character target = mirroredInDepth(reference, turn(degrees));
            saveCharacter(target, prefix + ".obj");
            moved = snapMarkerTargets(moved, weldSurface(target).mesh);
        } else {
            saveCharacter(staticCharacter(turned), prefix + ".obj");
        }
        saveMarkers(moved, prefix + ".json");
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
    }
}
