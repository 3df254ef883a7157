#pragma once
// Weight touch-up edits (issue 15): per welded target vertex, the weights the user set; applied on top of
// every transfer, saved next to the project (PROJECT.rtproj.weights.json) and exported with the rig.
#include <QString>
#include <map>
#include <memory>
#include <vector>

#include "core/mesh/character.h"

namespace rt::ui {

using WeightEdits = std::map<int, std::vector<Influence>>;  ///< welded target vertex → its weights

/// `rig` with the edited welded vertices' weights written to every split vertex of theirs (`welded` is the
/// rig's welded surface, whose vertex order the edits use). Edits beyond the surface are ignored.
std::shared_ptr<const Character> withWeightEdits(const Character& rig, const WeldedSurface& welded, const WeightEdits& edits);

/// The edit file next to a project.
QString weightEditsPath(const QString& projectPath);
/// Writes `edits` (joints by name, from `skeleton`); removes the file when there are none. \throws rt::Error.
void saveWeightEdits(const QString& path, const WeightEdits& edits, const Skeleton& skeleton);
/// Reads an edit file; joints by name in `skeleton` (unknown names are skipped). No file: no edits.
/// \throws rt::InputError naming the file when it is not an edit file.
WeightEdits loadWeightEdits(const QString& path, const Skeleton& skeleton);

}  // namespace rt::ui
