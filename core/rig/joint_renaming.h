#pragma once
#include <string>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

/// Joint naming conventions of common rigs (examples: the left upper arm / a centre joint).
enum class NamingStyle {
    SuffixUnderscore,  ///< arm_L, spine (0 A.D. bipeds)
    PrefixLower,       ///< l_arm, spine (0 A.D. horses)
    SuffixDot,         ///< Arm.L, Spine (Blender)
    Rigify,            ///< upper_arm.L.01, spine (Blender Rigify)
    LeftRightWord,     ///< LeftArm, Spine
    Mixamo,            ///< mixamorig:LeftArm, mixamorig:Spine
    Biped,             ///< Bip01 L UpperArm, Bip01 Spine (3ds Max Biped)
};

/// Every style, in declaration order.
std::vector<NamingStyle> allNamingStyles();
/// "suffix_underscore", "prefix_lower", "suffix_dot", "rigify", "left_right_word", "mixamo", "biped".
std::string namingStyleName(NamingStyle style);
/// The style called `name` (namingStyleName, case and '-'/'_' insensitive). \throws InputError for others.
NamingStyle parseNamingStyle(const std::string& name);

/// A joint name in `style`: the side (_L/_R, .L/.R, l_/r_, Left/Right, " L "/" R ", with Rigify's trailing
/// number and the "mixamorig:" and "Bip01 " prefixes) and the words of the rest are read off the name and
/// written the style's way ("upperarm", "upper_arm", "UpperArm" → words; unsided names keep their words).
std::string renamedJoint(const std::string& name, NamingStyle style);

/// `character` with every joint renamed into `style` (renamedJoint; a name already taken gets "_2", "_3" ...).
/// Only names change: skins and clips refer to joints by index.
Character renameJoints(const Character& character, NamingStyle style);

}  // namespace rt
