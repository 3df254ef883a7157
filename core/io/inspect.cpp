#include "core/io/inspect.h"

#include <nlohmann/json.hpp>

#include <iomanip>
#include <sstream>

namespace rt {

namespace {

nlohmann::json toJson(const Character& ch) {
    using nlohmann::json;
    json j;
    j["file"] = ch.sourcePath;
    j["upAxis"] = std::string(1, ch.upAxis);
    j["unitScale"] = ch.unitScale;
    j["rigged"] = ch.isRigged();
    j["vertices"] = ch.vertexCount();
    j["faces"] = ch.faceCount();
    const WeldedSurface surface = weldSurface(ch);
    j["weldedVertices"] = surface.mesh.vertexCount();
    j["parts"] = surface.partCount;
    j["keptApart"] = surface.keptApart;  // welded vertices more than a position weld gives (touching parts)
    const auto box = ch.bounds();
    j["bounds"] = {{"min", {box.min().x(), box.min().y(), box.min().z()}},
                   {"max", {box.max().x(), box.max().y(), box.max().z()}},
                   {"diagonal", box.diagonal().norm()}};
    j["meshes"] = json::array();
    for (const auto& m : ch.meshes) {
        json jm = {{"name", m.name}, {"vertices", m.vertexCount()}, {"faces", m.faceCount()},
                   {"hasNormals", m.N.rows() == m.V.rows()}, {"hasUVs", m.UV.rows() == m.V.rows()},
                   {"skinned", !m.skin.isEmpty()}};
        if (m.material >= 0 && m.material < static_cast<int>(ch.materials.size())) {
            jm["material"] = ch.materials[m.material].name;
            jm["texture"] = ch.materials[m.material].baseColorTexture;
        }
        if (!m.skin.isEmpty()) {
            jm["maxInfluences"] = m.skin.maxInfluenceCount();
            jm["meanInfluences"] = m.skin.meanInfluenceCount();
        }
        j["meshes"].push_back(jm);
    }
    std::vector<int> weighted(ch.skeleton.jointCount(), 0);
    for (const auto& m : ch.meshes)
        for (const auto& list : m.skin.weights)
            for (const auto& w : list) weighted[w.joint] = 1;
    j["joints"] = json::array();
    for (int i = 0; i < ch.skeleton.jointCount(); ++i) {
        const Joint& jt = ch.skeleton.joints[i];
        const Eigen::Vector3d p = jt.globalBind.block<3, 1>(0, 3);
        j["joints"].push_back({{"name", jt.name},
                               {"parent", jt.parent >= 0 ? json(ch.skeleton.joints[jt.parent].name) : json(nullptr)},
                               {"weighted", weighted[i] == 1},
                               {"position", {p.x(), p.y(), p.z()}}});
    }
    int weightedCount = 0;
    for (int w : weighted) weightedCount += w;
    j["weightedJoints"] = weightedCount;
    j["clips"] = json::array();
    for (const auto& a : ch.animations)
        j["clips"].push_back({{"name", a.name}, {"duration", a.duration}, {"tracks", a.tracks.size()}, {"keys", a.keyCount()}});
    j["warnings"] = ch.warnings;
    return j;
}

void printTree(std::ostringstream& out, const Skeleton& sk, int joint, const std::vector<int>& weighted) {
    out << "    " << std::string(2 * sk.depth(joint), ' ') << sk.joints[joint].name << (weighted[joint] ? "" : "  (no weights)")
        << "\n";
    for (int c : sk.children(joint)) printTree(out, sk, c, weighted);
}

}  // namespace

std::string describeCharacterJson(const Character& character) { return toJson(character).dump(2) + "\n"; }

std::string describeCharacter(const Character& ch) {
    const nlohmann::json j = toJson(ch);
    std::ostringstream out;
    out << std::setprecision(4);
    out << "file:      " << ch.sourcePath << "\n";
    out << "kind:      " << (ch.isRigged() ? "rigged character" : "static mesh") << "\n";
    out << "up axis:   " << ch.upAxis << " (stored Y-up)   unit scale: " << ch.unitScale << " m/unit\n";
    out << "meshes:    " << ch.meshes.size() << "   vertices: " << ch.vertexCount() << "   faces: " << ch.faceCount()
        << "   welded surface vertices: " << j["weldedVertices"].get<int>() << "   parts: " << j["parts"].get<int>()
        << " (" << j["keptApart"].get<int>() << " vertices kept apart)\n";
    for (const auto& m : j["meshes"]) {
        out << "  - " << m["name"].get<std::string>() << ": " << m["vertices"].get<int>() << " vertices, "
            << m["faces"].get<int>() << " faces";
        if (m["skinned"].get<bool>())
            out << ", influences max " << m["maxInfluences"].get<int>() << " mean " << m["meanInfluences"].get<double>();
        if (m.contains("texture") && !m["texture"].get<std::string>().empty())
            out << ", texture " << m["texture"].get<std::string>();
        out << "\n";
    }
    const auto box = ch.bounds();
    out << "bounds:    min (" << box.min().transpose() << ")  max (" << box.max().transpose()
        << ")  diagonal " << box.diagonal().norm() << "\n";
    out << "joints:    " << ch.skeleton.jointCount() << " (" << j["weightedJoints"].get<int>() << " with weights)\n";
    std::vector<int> weighted;
    for (const auto& jt : j["joints"]) weighted.push_back(jt["weighted"].get<bool>() ? 1 : 0);
    for (int i = 0; i < ch.skeleton.jointCount(); ++i)
        if (ch.skeleton.joints[i].parent < 0) printTree(out, ch.skeleton, i, weighted);
    out << "clips:     " << ch.animations.size() << "\n";
    for (const auto& a : ch.animations)
        out << "  - " << a.name << ": " << a.duration << " s, " << a.tracks.size() << " tracks, " << a.keyCount()
            << " keys\n";
    for (const auto& w : ch.warnings) out << "warning:   " << w << "\n";
    return out.str();
}

}  // namespace rt
