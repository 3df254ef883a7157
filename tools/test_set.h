#pragma once
// Issue 12's test set: every case with a known answer, written by `rigtransfer-make-targets --set`.
#include <string>
#include <vector>

namespace rt::tools {

/// One row of the set: transfer `source` onto `target` with `markers`, score against `reference`.
struct SetCase {
    std::string name;   ///< unique, also the file stem of generated cases
    std::string group;  ///< issue4, human, human-clothed, horse, reversed, invariance, multi-part, real, naming
    std::string source, target, reference, markers;  ///< paths
    std::string how;                                 ///< one line: how the target and its known answer were made
    std::string sameAs;  ///< naming cases: the unrenamed case whose numbers this one must equal (else empty)
};

/// Writes every generated target (NAME.gltf = the reference, NAME.obj = the target, SOURCE_to_NAME.json =
/// the markers with their target side moved along) into `outDir`, and returns all cases, the committed
/// sample pairs included (their files stay where they are). Prints one line per written case.
std::vector<SetCase> writeTestSet(const std::string& samplesDir, const std::string& markersDir,
                                  const std::string& outDir);

/// The cases as a tab-separated table with a header line (name group source target reference markers how
/// same_as).
void writeCaseTable(const std::vector<SetCase>& cases, const std::string& path);

}  // namespace rt::tools
