// rt_save_loop PATH: saves a large project to PATH over and over (alternating two versions that
// differ in marker count) until killed. test_save_interrupted kills it mid-write.
#include <cstdio>
#include <string>

#include "core/project/project.h"

int main(int argc, char** argv) {
    if (argc != 2) return 64;
    rt::Project p;
    p.sourcePath = "/nonexistent/source.gltf";
    p.targetPath = "/nonexistent/target.obj";
    for (int i = 0; i < 8000; ++i) {
        rt::MarkerPair m;
        m.source = i;
        m.target = i;
        m.sourcePosition = Eigen::Vector3d(i * 0.001, 1.0, 2.0);
        m.targetPosition = Eigen::Vector3d(i * 0.002, 3.0, 4.0);
        p.markers.pairs.push_back(m);
    }
    std::printf("ready\n");
    std::fflush(stdout);
    for (long gen = 1;; ++gen) {
        // Odd generations carry 1000 more pairs: every readable file is one of the two versions.
        p.markers.pairs.resize(gen % 2 ? 9000 : 8000, p.markers.pairs.front());
        p.wizardStep = static_cast<int>(gen % 7);
        rt::saveProject(p, argv[1]);
    }
}
