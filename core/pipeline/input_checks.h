#pragma once
#include <string>

#include "core/error.h"
#include "core/mesh/character.h"

namespace rt {

/// The files of one job, for the placeholders that stages below the pipeline throw with.
struct JobFiles {
    std::string source;   ///< stands for "<source>"
    std::string target;   ///< stands for "<target>"
    std::string markers;  ///< stands for "<markers>" (the app: a description of its marker pairs)
};

/// `e` naming the file its placeholder path stands for ("<source>", "<target>", "<markers>"; for
/// "<correspondence input>" the mesh its problem starts with), else `e` unchanged.
InputError nameInputFile(const InputError& e, const JobFiles& files);

/// Refuses a character whose welded surface cannot stand for it: a vertex so far outside the rest
/// (1e4 × the spread of the others) that it dominates bounds and tolerances, or a weld that merged away
/// more than half of the faces. The message names the vertex (mesh, index, position) or the count.
/// \throws InputError naming `path`.
void checkWeldedSurface(const Character& character, const WeldedSurface& surface, const std::string& path);

/// "not enough memory for FILE (N vertices)" (or the file's size when `vertices` < 0): the message for a
/// std::bad_alloc while FILE is loaded or transferred.
std::string outOfMemoryMessage(const std::string& file, long long vertices);

}  // namespace rt
