#include "core/io/collada_writer.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/mesh/skinning.h"

namespace rt::detail {

namespace {

std::string xmlEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

/// An id / sid safe for any joint name: letters, digits, '_' and '-' kept, anything else '_'. Dots go too:
/// Assimp's Collada reader splits channel targets at dots (`upper_arm.L.01/transform` lost its channel),
/// and Blender's at '.' and '(' as well. The joint's own name stays in the node's name attribute.
std::string ncName(const std::string& s) {
    std::string out;
    for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
    if (out.empty() || !(std::isalpha(static_cast<unsigned char>(out[0])) || out[0] == '_')) out = "_" + out;
    return out;
}

void writeMatrix(std::ostream& out, const Eigen::Matrix4d& m) {  // Collada: row-major
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out << (r || c ? " " : "") << m(r, c);
}

void floatSource(std::ostream& out, const std::string& id, const std::vector<double>& data, int stride,
                 const std::vector<const char*>& params, const char* type = "float") {
    out << "        <source id=\"" << id << "\">\n          <float_array id=\"" << id << "-array\" count=\"" << data.size()
        << "\">";
    for (size_t i = 0; i < data.size(); ++i) out << (i ? " " : "") << data[i];
    out << "</float_array>\n          <technique_common><accessor source=\"#" << id << "-array\" count=\""
        << data.size() / stride << "\" stride=\"" << stride << "\">";
    for (const char* p : params) out << "<param name=\"" << p << "\" type=\"" << type << "\"/>";
    out << "</accessor></technique_common>\n        </source>\n";
}

}  // namespace

std::string meshNodeName(const Character& ch, size_t mesh) {
    std::string name = ch.meshes[mesh].name.empty() ? "mesh" + std::to_string(mesh) : ch.meshes[mesh].name;
    while (ch.skeleton.find(name) >= 0) name += "_mesh";
    return name;
}

std::string textureUriFor(const Character& ch, const std::string& texture, const std::string& outputDir) {
    namespace fs = std::filesystem;
    if (texture.empty() || texture[0] == '*') return {};  // embedded textures are not carried over
    fs::path p(texture);
    if (p.is_relative() && !ch.sourcePath.empty()) p = fs::path(ch.sourcePath).parent_path() / p;
    std::error_code ec;
    const fs::path rel = fs::relative(fs::absolute(p, ec), fs::absolute(outputDir, ec), ec);
    return ec || rel.empty() ? p.generic_string() : rel.generic_string();
}

namespace {

/// Each joint's id: its name as an NCName, made unique against the writer's own ids and the other joints.
std::vector<std::string> jointIds(const Character& ch) {
    const Skeleton& sk = ch.skeleton;
    std::vector<std::string> jointId(sk.jointCount());
    std::set<std::string> used{"Armature", "Scene"};  // the writer's own ids, which a joint must not take
    for (const char* base : {"mesh", "geometry", "skin", "material", "effect", "image", "clip", "animation"})
        for (size_t i = 0; i <= std::max({ch.meshes.size(), ch.materials.size(), ch.animations.size()}); ++i)
            used.insert(base + std::to_string(i));
    for (int j = 0; j < sk.jointCount(); ++j) {
        std::string id = ncName(sk.joints[j].name);
        while (used.count(id)) id += "_";
        used.insert(id);
        jointId[j] = id;
    }
    return jointId;
}

/// library_images, library_effects and library_materials (always at least one material).
void writeMaterials(std::ostream& out, const Character& ch, const std::string& outputDir, size_t materialCount) {
    auto material = [&](size_t i) {
        return i < ch.materials.size() ? ch.materials[i] : Material{"default", {}, Eigen::Vector4d::Ones()};
    };
    out << "  <library_images>\n";
    for (size_t i = 0; i < materialCount; ++i) {
        const std::string uri = textureUriFor(ch, material(i).baseColorTexture, outputDir);
        if (!uri.empty()) out << "    <image id=\"image" << i << "\"><init_from>" << xmlEscape(uri) << "</init_from></image>\n";
    }
    out << "  </library_images>\n  <library_effects>\n";
    for (size_t i = 0; i < materialCount; ++i) {
        const Material m = material(i);
        const bool textured = !textureUriFor(ch, m.baseColorTexture, outputDir).empty();
        out << "    <effect id=\"effect" << i << "\"><profile_COMMON>";
        if (textured)
            out << "<newparam sid=\"surface" << i << "\"><surface type=\"2D\"><init_from>image" << i
                << "</init_from></surface></newparam><newparam sid=\"sampler" << i << "\"><sampler2D><source>surface" << i
                << "</source></sampler2D></newparam>";
        out << "<technique sid=\"common\"><lambert><diffuse>";
        if (textured) out << "<texture texture=\"sampler" << i << "\" texcoord=\"UVSET0\"/>";
        else out << "<color>" << m.baseColor[0] << " " << m.baseColor[1] << " " << m.baseColor[2] << " " << m.baseColor[3] << "</color>";
        out << "</diffuse></lambert></technique></profile_COMMON></effect>\n";
    }
    out << "  </library_effects>\n  <library_materials>\n";
    for (size_t i = 0; i < materialCount; ++i) {
        const std::string name = material(i).name.empty() ? "material" + std::to_string(i) : material(i).name;
        out << "    <material id=\"material" << i << "\" name=\"" << xmlEscape(name) << "\"><instance_effect url=\"#effect" << i
            << "\"/></material>\n";
    }
    out << "  </library_materials>\n";
}

/// One mesh as a geometry: positions, normals and UVs when present, and its triangles.
void writeGeometry(std::ostream& out, const Mesh& m, size_t mi, size_t materialCount) {
    const std::string g = "geometry" + std::to_string(mi);
    const int n = m.vertexCount();
    out << "    <geometry id=\"" << g << "\" name=\"" << xmlEscape(m.name) << "\"><mesh>\n";
    std::vector<double> buf;
    for (int v = 0; v < n; ++v) for (int c = 0; c < 3; ++c) buf.push_back(m.V(v, c));
    floatSource(out, g + "-positions", buf, 3, {"X", "Y", "Z"});
    const bool normals = m.N.rows() == n, uvs = m.UV.rows() == n;
    if (normals) {
        buf.clear();
        for (int v = 0; v < n; ++v) for (int c = 0; c < 3; ++c) buf.push_back(m.N(v, c));
        floatSource(out, g + "-normals", buf, 3, {"X", "Y", "Z"});
    }
    if (uvs) {
        buf.clear();
        for (int v = 0; v < n; ++v) for (int c = 0; c < 2; ++c) buf.push_back(m.UV(v, c));  // origin bottom-left, as Collada
        floatSource(out, g + "-uv", buf, 2, {"S", "T"});
    }
    out << "        <vertices id=\"" << g << "-vertices\"><input semantic=\"POSITION\" source=\"#" << g
        << "-positions\"/></vertices>\n";
    const int mat = m.material >= 0 && m.material < static_cast<int>(materialCount) ? m.material : 0;
    out << "        <triangles count=\"" << m.faceCount() << "\" material=\"material" << mat << "\">"
        << "<input semantic=\"VERTEX\" source=\"#" << g << "-vertices\" offset=\"0\"/>";
    if (normals) out << "<input semantic=\"NORMAL\" source=\"#" << g << "-normals\" offset=\"0\"/>";
    if (uvs) out << "<input semantic=\"TEXCOORD\" source=\"#" << g << "-uv\" offset=\"0\" set=\"0\"/>";
    out << "<p>";
    for (int f = 0; f < m.faceCount(); ++f)
        for (int c = 0; c < 3; ++c) out << (f || c ? " " : "") << m.F(f, c);
    out << "</p></triangles>\n      </mesh></geometry>\n";
}

/// A skinned mesh's controller: the joints, their inverse bind matrices and the vertex weights.
void writeController(std::ostream& out, const Mesh& m, size_t mi, const Skeleton& sk, const std::vector<std::string>& jointId,
                     const ExportOptions& options) {
    Skin skin = m.skin;
    skin.limitInfluences(std::clamp(options.maxInfluences, 1, 8));
    const std::string c = "skin" + std::to_string(mi);
    out << "    <controller id=\"" << c << "\"><skin source=\"#geometry" << mi << "\">\n        <bind_shape_matrix>";
    writeMatrix(out, Eigen::Matrix4d::Identity());
    out << "</bind_shape_matrix>\n        <source id=\"" << c << "-joints\"><Name_array id=\"" << c
        << "-joints-array\" count=\"" << sk.jointCount() << "\">";
    for (int j = 0; j < sk.jointCount(); ++j) out << (j ? " " : "") << jointId[j];
    out << "</Name_array><technique_common><accessor source=\"#" << c << "-joints-array\" count=\"" << sk.jointCount()
        << "\" stride=\"1\"><param name=\"JOINT\" type=\"name\"/></accessor></technique_common></source>\n";
    std::vector<double> binds;
    for (int j = 0; j < sk.jointCount(); ++j)
        for (int r = 0; r < 4; ++r)
            for (int k = 0; k < 4; ++k) binds.push_back(sk.joints[j].inverseBind(r, k));
    floatSource(out, c + "-bind", binds, 16, {"TRANSFORM"}, "float4x4");
    std::vector<double> weights;
    std::ostringstream vcount, v;
    for (int i = 0; i < m.vertexCount(); ++i) {
        vcount << (i ? " " : "") << skin.weights[i].size();
        for (const auto& w : skin.weights[i]) {
            v << w.joint << " " << weights.size() << " ";
            weights.push_back(w.weight);
        }
    }
    floatSource(out, c + "-weights", weights, 1, {"WEIGHT"});
    out << "        <joints><input semantic=\"JOINT\" source=\"#" << c << "-joints\"/><input semantic=\"INV_BIND_MATRIX\" source=\"#"
        << c << "-bind\"/></joints>\n        <vertex_weights count=\"" << m.vertexCount()
        << "\"><input semantic=\"JOINT\" source=\"#" << c << "-joints\" offset=\"0\"/><input semantic=\"WEIGHT\" source=\"#"
        << c << "-weights\" offset=\"1\"/><vcount>" << vcount.str() << "</vcount><v>" << v.str()
        << "</v></vertex_weights>\n      </skin></controller>\n";
}

/// One joint track of clip `aid` as an animation of the joint's local matrix, sampled at the track's key times.
void writeTrack(std::ostream& out, const std::string& aid, const JointTrack& t, const Skeleton& sk,
                const std::vector<std::string>& jointId) {
    std::set<double> times;
    for (const auto& k : t.translation) times.insert(k.time);
    for (const auto& k : t.rotation) times.insert(k.time);
    for (const auto& k : t.scale) times.insert(k.time);
    if (times.empty()) return;
    Animation single;
    single.tracks = {t};
    std::vector<double> input(times.begin(), times.end()), output;
    for (double time : input) {
        const Eigen::Matrix4d local = sampleLocalPose(sk, single, time)[t.joint];
        for (int r = 0; r < 4; ++r)
            for (int k = 0; k < 4; ++k) output.push_back(local(r, k));
    }
    const std::string s = aid + "-" + jointId[t.joint];
    out << "      <animation id=\"" << s << "\">\n";
    floatSource(out, s + "-input", input, 1, {"TIME"});
    floatSource(out, s + "-output", output, 16, {"TRANSFORM"}, "float4x4");
    out << "        <source id=\"" << s << "-interpolation\"><Name_array id=\"" << s << "-interpolation-array\" count=\""
        << input.size() << "\">";
    for (size_t i = 0; i < input.size(); ++i) out << (i ? " " : "") << "LINEAR";
    out << "</Name_array><technique_common><accessor source=\"#" << s << "-interpolation-array\" count=\""
        << input.size() << "\" stride=\"1\"><param name=\"INTERPOLATION\" type=\"name\"/></accessor></technique_common></source>\n";
    out << "        <sampler id=\"" << s << "-sampler\"><input semantic=\"INPUT\" source=\"#" << s
        << "-input\"/><input semantic=\"OUTPUT\" source=\"#" << s << "-output\"/><input semantic=\"INTERPOLATION\" source=\"#"
        << s << "-interpolation\"/></sampler>\n        <channel source=\"#" << s << "-sampler\" target=\""
        << jointId[t.joint] << "/transform\"/>\n      </animation>\n";
}

/// library_controllers, library_animations and library_animation_clips of a rigged character.
void writeRig(std::ostream& out, const Character& ch, const std::vector<std::string>& jointId, const ExportOptions& options) {
    const Skeleton& sk = ch.skeleton;
    out << "  <library_controllers>\n";
    for (size_t mi = 0; mi < ch.meshes.size(); ++mi)
        if (!ch.meshes[mi].skin.isEmpty()) writeController(out, ch.meshes[mi], mi, sk, jointId, options);
    out << "  </library_controllers>\n  <library_animations>\n";
    std::ostringstream clips;
    for (size_t a = 0; a < ch.animations.size(); ++a) {
        const Animation& clip = ch.animations[a];
        const std::string aid = "animation" + std::to_string(a);
        out << "    <animation id=\"" << aid << "\" name=\"" << xmlEscape(clip.name) << "\">\n";
        for (const JointTrack& t : clip.tracks)
            if (t.joint >= 0 && t.joint < sk.jointCount()) writeTrack(out, aid, t, sk, jointId);
        out << "    </animation>\n";
        clips << "    <animation_clip id=\"clip" << a << "\" name=\"" << xmlEscape(clip.name) << "\" start=\"0\" end=\""
              << clip.duration << "\"><instance_animation url=\"#" << aid << "\"/></animation_clip>\n";
    }
    out << "  </library_animations>\n";
    if (!ch.animations.empty()) out << "  <library_animation_clips>\n" << clips.str() << "  </library_animation_clips>\n";
}

/// The visual scene: the armature with its joint tree, then a node per mesh (skinned: its controller).
void writeScene(std::ostream& out, const Character& ch, const std::vector<std::string>& jointId, size_t materialCount) {
    const Skeleton& sk = ch.skeleton;
    const bool rigged = !sk.isEmpty();
    out << "  <library_visual_scenes>\n    <visual_scene id=\"Scene\" name=\"Scene\">\n";
    std::function<void(int, int)> writeJoint = [&](int j, int depth) {
        const std::string indent(6 + 2 * depth, ' ');
        out << indent << "<node id=\"" << jointId[j] << "\" name=\"" << xmlEscape(sk.joints[j].name) << "\" sid=\"" << jointId[j]
            << "\" type=\"JOINT\"><matrix sid=\"transform\">";
        writeMatrix(out, sk.joints[j].localBind);
        out << "</matrix>\n";
        for (int c : sk.children(j)) writeJoint(c, depth + 1);
        out << indent << "</node>\n";
    };
    if (rigged) {
        out << "      <node id=\"Armature\" name=\"Armature\" type=\"NODE\"><matrix sid=\"transform\">";
        writeMatrix(out, sk.rootParent);
        out << "</matrix>\n";
        for (int j = 0; j < sk.jointCount(); ++j)
            if (sk.joints[j].parent < 0) writeJoint(j, 1);
        out << "      </node>\n";
    }
    for (size_t mi = 0; mi < ch.meshes.size(); ++mi) {
        const Mesh& m = ch.meshes[mi];
        const int mat = m.material >= 0 && m.material < static_cast<int>(materialCount) ? m.material : 0;
        const std::string bind = "<bind_material><technique_common><instance_material symbol=\"material" + std::to_string(mat) +
                                 "\" target=\"#material" + std::to_string(mat) +
                                 "\"><bind_vertex_input semantic=\"UVSET0\" input_semantic=\"TEXCOORD\" input_set=\"0\"/>"
                                 "</instance_material></technique_common></bind_material>";
        out << "      <node id=\"mesh" << mi << "\" name=\"" << xmlEscape(m.name.empty() ? "mesh" + std::to_string(mi) : m.name + "_node")
            << "\" type=\"NODE\">";
        if (rigged && !m.skin.isEmpty()) {
            out << "<instance_controller url=\"#skin" << mi << "\">";
            for (int j = 0; j < sk.jointCount(); ++j)
                if (sk.joints[j].parent < 0) out << "<skeleton>#" << jointId[j] << "</skeleton>";
            out << bind << "</instance_controller>";
        } else {
            out << "<instance_geometry url=\"#geometry" << mi << "\">" << bind << "</instance_geometry>";
        }
        out << "</node>\n";
    }
    out << "    </visual_scene>\n  </library_visual_scenes>\n";
}

}  // namespace

void writeCollada(const Character& ch, const std::string& path, const std::string& outputDir,
                  const ExportOptions& options) {
    std::ostringstream out;
    out << std::setprecision(9);
    const std::vector<std::string> jointId = jointIds(ch);
    out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
           "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
           "  <asset><contributor><authoring_tool>RigTransfer " RT_VERSION "</authoring_tool></contributor>"
           "<unit name=\"meter\" meter=\"1\"/><up_axis>Y_UP</up_axis></asset>\n";
    const size_t materialCount = std::max<size_t>(1, ch.materials.size());
    writeMaterials(out, ch, outputDir, materialCount);
    out << "  <library_geometries>\n";
    for (size_t mi = 0; mi < ch.meshes.size(); ++mi) writeGeometry(out, ch.meshes[mi], mi, materialCount);
    out << "  </library_geometries>\n";
    if (!ch.skeleton.isEmpty()) writeRig(out, ch, jointId, options);
    writeScene(out, ch, jointId, materialCount);
    out << "  <scene><instance_visual_scene url=\"#Scene\"/></scene>\n</COLLADA>\n";

    std::ofstream file(path, std::ios::trunc);
    if (!file) throw InputError(path, "cannot be opened for writing");
    file << out.str();
    file.flush();
    if (!file) throw InputError(path, "write failed (disk full?)");
}

}  // namespace rt::detail
