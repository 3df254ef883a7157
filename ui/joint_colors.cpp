#include "ui/joint_colors.h"

#include <cmath>
#include <numeric>

namespace rt::ui {

QColor jointColor(int joint) {
    const double hue = std::fmod(0.1 + joint * 0.618033988749895, 1.0);
    return QColor::fromHsvF(hue, joint % 2 ? 0.65 : 0.9, joint % 3 ? 0.95 : 0.8);
}

std::vector<QColor> dominantJointColors(const std::vector<std::vector<Influence>>& weights) {
    std::vector<QColor> out(weights.size(), QColor(190, 190, 190));
    for (size_t v = 0; v < weights.size(); ++v) {
        const Influence* best = nullptr;
        for (const auto& inf : weights[v])
            if (!best || inf.weight > best->weight) best = &inf;
        if (best && best->weight > 0) out[v] = jointColor(best->joint);
    }
    return out;
}

std::vector<QColor> blendedJointColors(const std::vector<std::vector<Influence>>& weights) {
    std::vector<QColor> out(weights.size(), QColor(190, 190, 190));
    for (size_t v = 0; v < weights.size(); ++v) {
        double r = 0, g = 0, b = 0, sum = 0;
        for (const auto& inf : weights[v]) {
            const QColor c = jointColor(inf.joint);
            r += inf.weight * c.redF(), g += inf.weight * c.greenF(), b += inf.weight * c.blueF(), sum += inf.weight;
        }
        if (sum > 0) out[v] = QColor::fromRgbF(float(r / sum), float(g / sum), float(b / sum));
    }
    return out;
}

std::vector<QColor> trustColors(const std::vector<double>& reliability, const TriMesh& welded) {
    const int n = welded.vertexCount();
    if (static_cast<int>(reliability.size()) != n) return {};
    // Connected parts of the surface; a part without a matched vertex was unreached.
    std::vector<int> part;
    const int parts = connectedComponents(welded, part);
    std::vector<char> reached(std::max(parts, 0), 0);
    for (int v = 0; v < n; ++v)
        if (reliability[v] >= 0.5 && part[v] >= 0) reached[part[v]] = 1;
    std::vector<QColor> out(n);
    for (int v = 0; v < n; ++v)
        out[v] = reliability[v] >= 0.5 ? kMatchedColor : (part[v] >= 0 && reached[part[v]]) ? kInpaintedColor : kUnreachedColor;
    return out;
}

}  // namespace rt::ui
