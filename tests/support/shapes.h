#pragma once
// Known-answer shapes for tests: generated meshes and characters whose correct results are known.
#include "core/mesh/character.h"

namespace rt::test {

/// Closed cylinder along +Y from y=0 to y=`length`, `rings`+1 rings of `segments` vertices plus caps.
TriMesh cylinder(double radius, double length, int segments, int rings);
/// Icosphere of radius `r` with `subdivisions` 1:4 refinements.
TriMesh icosphere(double r, int subdivisions);
/// A two-bone cylinder character: joints "root" (y=0) and "tip" (y=length/2), smooth weights
/// blending across the middle, one clip "bend" rotating "tip" by 0..90° about Z over 1 s.
Character twoBoneCylinder(int segments = 16, int rings = 12, double length = 2.0);
/// Same mesh as `character`'s meshes but as an unrigged character.
Character staticCopy(const Character& character);

}  // namespace rt::test
