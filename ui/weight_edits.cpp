#include "ui/weight_edits.h"


namespace rt::ui {

std::shared_ptr<const Character> withWeightEdits(const Character& rig, const WeldedSurface& welded, const WeightEdits& edits) {
    auto out = std::make_shared<Character>(rig);
    for (size_t m = 0; m < out->meshes.size() && m < welded.meshOffset.size(); ++m) {
        Mesh& mesh = out->meshes[m];
        if (mesh.skin.weights.size() != static_cast<size_t>(mesh.vertexCount())) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            const auto it = edits.find(welded.welded(static_cast<int>(m), v));
            if (it != edits.end()) mesh.skin.weights[v] = it->second;
        }
    }
    return out;
}

std::vector<WeightEdit> namedWeightEdits(const WeightEdits& edits, const Skeleton& skeleton) {
    std::vector<WeightEdit> out;
    for (const auto& [v, list] : edits) {
        WeightEdit e;
        e.vertex = v;
        for (const Influence& i : list)
            if (i.joint >= 0 && i.joint < skeleton.jointCount()) e.weights.emplace_back(skeleton.joints[i.joint].name, i.weight);
        out.push_back(std::move(e));
    }
    return out;
}

WeightEdits indexedWeightEdits(const std::vector<WeightEdit>& edits, const Skeleton& skeleton) {
    WeightEdits out;
    for (const WeightEdit& e : edits) {
        if (e.vertex < 0) continue;
        std::vector<Influence> list;
        for (const auto& [name, weight] : e.weights)
            if (const int j = skeleton.find(name); j >= 0) list.push_back({j, weight});
        out[e.vertex] = list;
    }
    return out;
}

}  // namespace rt::ui
