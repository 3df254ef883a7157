#pragma once
#include <string>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

struct ImportOptions {
    bool convertToYUp = true;  ///< rotate Z-up files (as declared in their metadata) to Y-up
    int maxInfluences = 8;     ///< joint influences kept per vertex on import
};

/// Loads a rigged character or a static mesh through Assimp (glTF 2, Collada, FBX, OBJ, X, ...).
/// Geometry ends up in character space (node transforms above the meshes applied), triangulated.
/// \throws InputError naming the file and the problem (missing, unreadable, unsupported, empty,
///         corrupt, no triangles, non-finite coordinates, weights on joints missing from the file).
Character loadCharacter(const std::string& path, const ImportOptions& options = {});

struct ExportOptions {
    int maxInfluences = 4;  ///< per vertex, renormalised (glTF readers commonly expect 4)
};

/// Writes `character` as `.glb`/`.gltf` (glTF 2), `.dae` (Collada) or `.fbx` (binary FBX 7.4) with skeleton, skin and clips,
/// or `.obj` (static meshes only). Files appear atomically: written aside, then renamed into place.
/// The files are written into a staging folder `.rt-export-PID-N/` beside `path` first; stale ones left by
/// killed processes are removed first (removeStaleStagingFolders). Errors name `path` (or the file beside it,
/// e.g. the `.bin` of a `.gltf`), never the staged copy.
/// \throws InputError for an unsupported extension or an unwritable location (full disk: "write failed").
void saveCharacter(const Character& character, const std::string& path, const ExportOptions& options = {});

/// Name prefix of saveCharacter's staging folders.
constexpr const char* kStagingPrefix = ".rt-export-";
/// Removes the staging folders in `folder` that no running process owns: `.rt-export-PID-N` whose PID is
/// gone (a kill -9 or a crash mid-export), and older `.rt-export-N` (no PID) after an hour. Returns how many.
int removeStaleStagingFolders(const std::string& folder);

/// Lower-case extensions (with dot) that loadCharacter accepts.
std::vector<std::string> supportedImportExtensions();

}  // namespace rt
