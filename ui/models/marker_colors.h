#pragma once
#include <QColor>

namespace rt::ui {
/// Colour of marker pair `row` (same in both viewports and the table).
inline QColor markerColor(int row) {
    static const QColor palette[] = {{230, 25, 75},   {60, 180, 75},  {255, 225, 25}, {0, 130, 200},
                                     {245, 130, 48},  {145, 30, 180}, {70, 240, 240}, {240, 50, 230},
                                     {210, 245, 60},  {250, 190, 212}, {0, 128, 128}, {220, 190, 255}};
    return palette[row % 12];
}
}  // namespace rt::ui
