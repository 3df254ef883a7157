#pragma once
// A committed sample pair for tests: m_naked (the source) onto a sample, whose artist rig is the reference
// and whose committed marker file holds the hand-placed pairs. Header-only: it needs the core's io, which
// rt_test_support (base only) does not link; every test including it links the core.
#include <string>

#include "core/io/character_io.h"
#include "core/markers/marker_io.h"
#include "tests/support/shapes.h"

namespace rt::test {

struct SamplePair {
    Character source, target, reference;
    MarkerSet markers;
};

/// The target: the sample's own OBJ (`fromObj`), or the static copy of its artist rig (the same surface,
/// its meshes as the glTF has them).
inline SamplePair loadSamplePair(const std::string& name, bool fromObj = true) {
    const std::string samples = RT_SAMPLES_DIR, markers = RT_TEST_DATA_DIR "/markers";
    SamplePair s;
    s.source = loadCharacter(samples + "/m_naked.gltf");
    s.reference = loadCharacter(samples + "/" + name + ".gltf");
    s.target = fromObj ? loadCharacter(samples + "/" + name + ".obj") : staticCopy(s.reference);
    s.markers = loadMarkers(markers + "/m_naked_to_" + name + ".json", weldSurface(s.source).mesh, weldSurface(s.target).mesh);
    return s;
}

}  // namespace rt::test
