#pragma once
// Weight touch-up edits (issue 15): per welded target vertex, the weights the user set; applied on top of
// every transfer, kept in the project file (Project::weightEdits, joints by name) and exported with the rig.
#include <map>
#include <memory>
#include <vector>

#include "core/mesh/character.h"
#include "core/project/project.h"

namespace rt::ui {

using WeightEdits = std::map<int, std::vector<Influence>>;  ///< welded target vertex → its weights

/// `rig` with the edited welded vertices' weights written to every split vertex of theirs (`welded` is the
/// rig's welded surface, whose vertex order the edits use). Edits beyond the surface are ignored.
std::shared_ptr<const Character> withWeightEdits(const Character& rig, const WeldedSurface& welded, const WeightEdits& edits);

/// The edits as the project file keeps them (joints by name, from `skeleton`).
std::vector<WeightEdit> namedWeightEdits(const WeightEdits& edits, const Skeleton& skeleton);
/// The project file's edits with `skeleton`'s joint indices; joints it does not have are skipped.
WeightEdits indexedWeightEdits(const std::vector<WeightEdit>& edits, const Skeleton& skeleton);

}  // namespace rt::ui
