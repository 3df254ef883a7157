#pragma once
#include <string>

#include "core/mesh/character.h"

namespace rt {

/// Human-readable report of a character: meshes, counts, joint tree, influences, clips, bounds, up axis.
std::string describeCharacter(const Character& character);
/// The same facts as a JSON document (pretty-printed).
std::string describeCharacterJson(const Character& character);

}  // namespace rt
