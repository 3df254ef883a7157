#pragma once
#include <QColor>
#include <cmath>

namespace rt::ui {
/// Colour of the marker pair with colour key `key` (markerKey(); same in both viewports and the table).
/// Golden-angle hues in three shades: neighbouring keys differ clearly, and no colour repeats.
inline QColor markerColor(int key) {
    const double hue = std::fmod(0.02 + key * 0.618033988749895, 1.0);
    static const double saturation[3] = {0.85, 0.55, 1.0}, value[3] = {1.0, 0.95, 0.75};
    return QColor::fromHsvF(hue, saturation[key % 3], value[key % 3]);
}
}  // namespace rt::ui
