#pragma once
// A loaded character as the viewports draw it: its meshes in one surface, its texture, its welding.
#include "ui/viewports/vtk_viewport.h"

namespace rt::ui {

struct LoadedCharacter;

ViewportSurface surfaceOf(const LoadedCharacter& lc);

}  // namespace rt::ui
