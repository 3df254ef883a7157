#pragma once
// Colour views of skin weights and of the transfer's trust, per welded vertex (VtkViewport::setVertexColors).
#include <QColor>
#include <vector>

#include "core/mesh/character.h"

namespace rt::ui {

/// Colour of joint `joint` (golden-angle hues: neighbouring joint indices differ clearly).
QColor jointColor(int joint);
/// Each vertex in the colour of the joint with its largest weight (grey: no weights).
std::vector<QColor> dominantJointColors(const std::vector<std::vector<Influence>>& weights);
/// The joints' colours blended by the weights (soft transitions show where influences overlap).
std::vector<QColor> blendedJointColors(const std::vector<std::vector<Influence>>& weights);
/// The transfer's trust per welded target vertex: green matched (reliability 1), orange inpainted, red
/// unreached (a part of the surface without any matched vertex, whose weights were copied).
std::vector<QColor> trustColors(const std::vector<double>& reliability, const TriMesh& welded);
inline const QColor kMatchedColor{70, 190, 90}, kInpaintedColor{245, 150, 40}, kUnreachedColor{215, 40, 40};

}  // namespace rt::ui
