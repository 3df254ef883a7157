#include "core/io/gltf_writer.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/io/collada_writer.h"
#include "core/mesh/skinning.h"

namespace rt::detail {

namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUShort = 5123, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

class GltfBuilder {
public:
    json doc;
    std::vector<unsigned char> bin;

    GltfBuilder() {
        doc["asset"] = {{"version", "2.0"}, {"generator", "RigTransfer " RT_VERSION}};
        for (const char* k : {"accessors", "bufferViews", "nodes", "meshes", "materials", "skins", "animations", "images",
                              "textures"})
            doc[k] = json::array();
    }

    int view(const void* data, size_t bytes, int target) {
        while (bin.size() % 4) bin.push_back(0);
        const size_t offset = bin.size();
        bin.resize(offset + bytes);
        std::memcpy(bin.data() + offset, data, bytes);
        json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
        if (target) v["target"] = target;
        doc["bufferViews"].push_back(v);
        return static_cast<int>(doc["bufferViews"].size()) - 1;
    }

    template <typename T>
    int accessor(const std::vector<T>& data, int components, int componentType, const char* type, int target,
                 bool withBounds = false) {
        const size_t count = data.size() / components;
        json a = {{"bufferView", view(data.data(), data.size() * sizeof(T), target)},
                  {"componentType", componentType},
                  {"count", count},
                  {"type", type}};
        if (withBounds && count > 0) {
            std::vector<double> lo(components, 1e300), hi(components, -1e300);
            for (size_t i = 0; i < count; ++i)
                for (int c = 0; c < components; ++c) {
                    lo[c] = std::min<double>(lo[c], data[i * components + c]);
                    hi[c] = std::max<double>(hi[c], data[i * components + c]);
                }
            a["min"] = lo;
            a["max"] = hi;
        }
        doc["accessors"].push_back(a);
        return static_cast<int>(doc["accessors"].size()) - 1;
    }
};

std::string base64(const std::vector<unsigned char>& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    for (size_t i = 0; i < in.size(); i += 3) {
        const unsigned v = (in[i] << 16) | ((i + 1 < in.size() ? in[i + 1] : 0) << 8) | (i + 2 < in.size() ? in[i + 2] : 0);
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

/// The skeleton and clips to write.
struct Rig {
    Skeleton skeleton;
    std::vector<Animation> animations;
};

/// `ch`'s rig with the transform above the root joints moved into the root joints and their keys, when that
/// transform is a rotation, translation and uniform scale. Blender's glTF importer parents a root-level
/// skinned mesh to the armature object without undoing the armature's transform, so the whole character
/// showed up offset by it; with an identity armature node every reader agrees.
Rig rootParentInJoints(const Character& ch) {
    Rig out{ch.skeleton, ch.animations};
    Skeleton& sk = out.skeleton;
    const Eigen::Matrix4d P = sk.rootParent;
    if (sk.isEmpty() || P.isIdentity(1e-12)) return out;
    const Eigen::Matrix3d A = P.block<3, 3>(0, 0);
    const double scale = std::cbrt(A.determinant());
    if (!(scale > 0) || !(A / scale).isUnitary(1e-9) || !P.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1))) return out;
    const Eigen::Quaterniond R(A / scale);
    const Eigen::Vector3d t = P.block<3, 1>(0, 3);
    for (Joint& j : sk.joints)
        if (j.parent < 0) j.localBind = P * j.localBind;
    sk.rootParent.setIdentity();
    for (Animation& clip : out.animations)
        for (JointTrack& track : clip.tracks) {
            if (track.joint < 0 || track.joint >= sk.jointCount() || sk.joints[track.joint].parent >= 0) continue;
            for (auto& k : track.translation) k.value = scale * (R * k.value) + t;
            for (auto& k : track.rotation) k.value = (R * k.value).normalized();
            for (auto& k : track.scale) k.value *= scale;
        }
    return out;
}

/// The materials (always at least one); returns how many.
size_t addMaterials(GltfBuilder& g, const Character& ch, const std::string& outputDir) {
    json& doc = g.doc;
    const size_t materialCount = std::max<size_t>(1, ch.materials.size());
    for (size_t i = 0; i < materialCount; ++i) {
        const Material m = i < ch.materials.size() ? ch.materials[i] : Material{"default", {}, Eigen::Vector4d::Ones()};
        json pbr = {{"baseColorFactor", {m.baseColor[0], m.baseColor[1], m.baseColor[2], m.baseColor[3]}},
                    {"metallicFactor", 0.0},
                    {"roughnessFactor", 1.0}};
        const std::string uri = textureUriFor(ch, m.baseColorTexture, outputDir);
        if (!uri.empty()) {
            doc["images"].push_back({{"uri", uri}});
            doc["textures"].push_back({{"source", doc["images"].size() - 1}});
            pbr["baseColorTexture"] = {{"index", doc["textures"].size() - 1}};
        }
        doc["materials"].push_back({{"name", m.name.empty() ? "material" + std::to_string(i) : m.name},
                                    {"pbrMetallicRoughness", pbr}});
    }
    return materialCount;
}

/// JOINTS_n / WEIGHTS_n of a skinned mesh: four influences per set, a second set beyond four.
void addSkinAttributes(GltfBuilder& g, const Skin& meshSkin, int n, const ExportOptions& options, json& attributes) {
    Skin skin = meshSkin;
    skin.limitInfluences(std::clamp(options.maxInfluences, 1, 8));
    const int sets = skin.maxInfluenceCount() > 4 ? 2 : 1;
    for (int s = 0; s < sets; ++s) {
        std::vector<uint16_t> joints(4 * n, 0);
        std::vector<float> weights(4 * n, 0.f);
        for (int v = 0; v < n; ++v)
            for (int k = 0; k < 4; ++k) {
                const size_t idx = 4 * s + k;
                if (idx < skin.weights[v].size()) {
                    joints[4 * v + k] = static_cast<uint16_t>(skin.weights[v][idx].joint);
                    weights[4 * v + k] = static_cast<float>(skin.weights[v][idx].weight);
                }
            }
        attributes["JOINTS_" + std::to_string(s)] = g.accessor(joints, 4, kUShort, "VEC4", kArrayBuffer);
        attributes["WEIGHTS_" + std::to_string(s)] = g.accessor(weights, 4, kFloat, "VEC4", kArrayBuffer);
    }
}

/// Mesh `mi` of `ch` with its node (a scene root: a skinned mesh's node must not have a parent).
void addMesh(GltfBuilder& g, const Character& ch, size_t mi, bool rigged, size_t materialCount, const ExportOptions& options) {
    json& doc = g.doc;
    const Mesh& m = ch.meshes[mi];
    const int n = m.vertexCount();
    json attributes;
    std::vector<float> pos(3 * n);
    for (int v = 0; v < n; ++v)
        for (int c = 0; c < 3; ++c) pos[3 * v + c] = static_cast<float>(m.V(v, c));
    attributes["POSITION"] = g.accessor(pos, 3, kFloat, "VEC3", kArrayBuffer, true);
    if (m.N.rows() == n) {
        std::vector<float> nor(3 * n);
        for (int v = 0; v < n; ++v) {
            Eigen::Vector3d nv = m.N.row(v).transpose();
            if (nv.norm() > 0) nv.normalize();
            else nv = Eigen::Vector3d::UnitY();  // glTF requires unit normals
            for (int c = 0; c < 3; ++c) nor[3 * v + c] = static_cast<float>(nv[c]);
        }
        attributes["NORMAL"] = g.accessor(nor, 3, kFloat, "VEC3", kArrayBuffer);
    }
    if (m.UV.rows() == n) {
        std::vector<float> uv(2 * n);
        for (int v = 0; v < n; ++v) {
            uv[2 * v] = static_cast<float>(m.UV(v, 0));
            uv[2 * v + 1] = static_cast<float>(1.0 - m.UV(v, 1));  // model: origin bottom-left; glTF: top-left
        }
        attributes["TEXCOORD_0"] = g.accessor(uv, 2, kFloat, "VEC2", kArrayBuffer);
    }
    if (rigged && !m.skin.isEmpty()) addSkinAttributes(g, m.skin, n, options, attributes);
    std::vector<uint32_t> idx(3 * m.faceCount());
    for (int f = 0; f < m.faceCount(); ++f)
        for (int c = 0; c < 3; ++c) idx[3 * f + c] = static_cast<uint32_t>(m.F(f, c));
    const int indices = g.accessor(idx, 1, kUInt, "SCALAR", kElementArrayBuffer);
    const int material = m.material >= 0 && m.material < static_cast<int>(materialCount) ? m.material : 0;
    doc["meshes"].push_back({{"name", m.name},
                             {"primitives", {{{"attributes", attributes}, {"indices", indices}, {"material", material}, {"mode", 4}}}}});
    json node = {{"name", meshNodeName(ch, mi)}, {"mesh", mi}};
    if (rigged && !m.skin.isEmpty()) node["skin"] = 0;
    doc["nodes"].push_back(node);
}

/// The armature node, a node per joint (TRS of its local bind) and the skin with its inverse bind matrices.
void addSkeleton(GltfBuilder& g, const Skeleton& sk, int armatureNode, int jointNodeBase) {
    json& doc = g.doc;
    json armature = {{"name", "Armature"}, {"children", json::array()}};
    std::vector<double> rp(sk.rootParent.data(), sk.rootParent.data() + 16);  // column-major, as glTF
    if (!sk.rootParent.isIdentity(1e-12)) armature["matrix"] = rp;
    doc["nodes"].push_back(armature);
    for (int j = 0; j < sk.jointCount(); ++j) {
        Eigen::Vector3d t, s;
        Eigen::Quaterniond r;
        decompose(sk.joints[j].localBind, t, r, s);
        json node = {{"name", sk.joints[j].name},
                     {"translation", {t.x(), t.y(), t.z()}},
                     {"rotation", {r.x(), r.y(), r.z(), r.w()}},
                     {"scale", {s.x(), s.y(), s.z()}}};
        const auto kids = sk.children(j);
        if (!kids.empty()) {
            node["children"] = json::array();
            for (int c : kids) node["children"].push_back(jointNodeBase + c);
        }
        doc["nodes"].push_back(node);
        if (sk.joints[j].parent < 0) doc["nodes"][armatureNode]["children"].push_back(jointNodeBase + j);
    }
    std::vector<float> ibm(16 * sk.jointCount());
    json jointList = json::array();
    for (int j = 0; j < sk.jointCount(); ++j) {
        for (int c = 0; c < 16; ++c) ibm[16 * j + c] = static_cast<float>(sk.joints[j].inverseBind.data()[c]);
        jointList.push_back(jointNodeBase + j);
    }
    doc["skins"].push_back({{"name", "skin"},
                            {"joints", jointList},
                            {"skeleton", armatureNode},
                            {"inverseBindMatrices", g.accessor(ibm, 16, kFloat, "MAT4", 0)}});
}

/// One clip: a sampler and channel per joint track and key kind (linear).
void addClip(GltfBuilder& g, const Animation& clip, const Skeleton& sk, int jointNodeBase) {
    json channels = json::array(), samplers = json::array();
    auto addSampler = [&](const std::vector<float>& times, const std::vector<float>& values, int comps,
                          const char* type, int node, const char* pathName) {
        const int in = g.accessor(times, 1, kFloat, "SCALAR", 0, true);
        const int out = g.accessor(values, comps, kFloat, type, 0);
        samplers.push_back({{"input", in}, {"output", out}, {"interpolation", "LINEAR"}});
        channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", pathName}}}});
    };
    const auto addVec3Track = [&](const auto& keys, int node, const char* pathName) {
        if (keys.empty()) return;
        std::vector<float> times, vals;
        for (const auto& k : keys) {
            times.push_back(static_cast<float>(k.time));
            for (int c = 0; c < 3; ++c) vals.push_back(static_cast<float>(k.value[c]));
        }
        addSampler(times, vals, 3, "VEC3", node, pathName);
    };
    for (const JointTrack& t : clip.tracks) {
        if (t.joint < 0 || t.joint >= sk.jointCount()) continue;
        const int node = jointNodeBase + t.joint;
        addVec3Track(t.translation, node, "translation");
        if (!t.rotation.empty()) {
            std::vector<float> times, vals;
            for (const auto& k : t.rotation) {
                times.push_back(static_cast<float>(k.time));
                const Eigen::Quaterniond q = k.value.normalized();
                for (double c : {q.x(), q.y(), q.z(), q.w()}) vals.push_back(static_cast<float>(c));
            }
            addSampler(times, vals, 4, "VEC4", node, "rotation");
        }
        addVec3Track(t.scale, node, "scale");
    }
    if (!channels.empty()) g.doc["animations"].push_back({{"name", clip.name}, {"channels", channels}, {"samplers", samplers}});
}

/// The document and its buffer to `path`: one .glb (JSON and BIN chunks) or a .gltf with the buffer inline.
void writeFile(GltfBuilder& g, const std::string& path, bool binary) {
    json& doc = g.doc;
    while (g.bin.size() % 4) g.bin.push_back(0);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot be opened for writing");
    if (binary) {
        doc["buffers"] = {{{"byteLength", g.bin.size()}}};
        std::string text = doc.dump();
        while (text.size() % 4) text.push_back(' ');
        const uint32_t total = 12 + 8 + static_cast<uint32_t>(text.size()) + 8 + static_cast<uint32_t>(g.bin.size());
        auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
        out.write("glTF", 4);
        u32(2);
        u32(total);
        u32(static_cast<uint32_t>(text.size()));
        out.write("JSON", 4);
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        u32(static_cast<uint32_t>(g.bin.size()));
        out.write("BIN\0", 4);
        out.write(reinterpret_cast<const char*>(g.bin.data()), static_cast<std::streamsize>(g.bin.size()));
    } else {
        doc["buffers"] = {{{"byteLength", g.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(g.bin)}}};
        out << doc.dump(1);
    }
    out.flush();
    if (!out) throw InputError(path, "write failed (disk full?)");
}

}  // namespace

void writeGltf(const Character& ch, const std::string& path, const std::string& outputDir, bool binary,
               const ExportOptions& options) {
    const Rig rig = rootParentInJoints(ch);
    GltfBuilder g;
    json& doc = g.doc;
    const Skeleton& sk = rig.skeleton;
    const bool rigged = !sk.isEmpty();
    const size_t materialCount = addMaterials(g, ch, outputDir);

    // Nodes: the mesh nodes, then the armature and the joints. Mesh nodes and the armature are the scene's
    // roots: a skinned mesh's node must not have a parent (the validator's NODE_SKINNED_MESH_NON_ROOT).
    json sceneNodes = json::array();
    const int meshNodeBase = 0;
    const int armatureNode = meshNodeBase + static_cast<int>(ch.meshes.size());
    const int jointNodeBase = armatureNode + 1;
    for (size_t mi = 0; mi < ch.meshes.size(); ++mi) {
        addMesh(g, ch, mi, rigged, materialCount, options);
        sceneNodes.push_back(meshNodeBase + static_cast<int>(mi));
    }
    if (rigged) {
        addSkeleton(g, sk, armatureNode, jointNodeBase);
        sceneNodes.push_back(armatureNode);
        for (const Animation& clip : rig.animations) addClip(g, clip, sk, jointNodeBase);
    }
    for (const char* k : {"skins", "animations", "images", "textures"})
        if (doc[k].empty()) doc.erase(k);
    doc["scenes"] = {{{"name", "Scene"}, {"nodes", sceneNodes}}};
    doc["scene"] = 0;
    writeFile(g, path, binary);
}

}  // namespace rt::detail
