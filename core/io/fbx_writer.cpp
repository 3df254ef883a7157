#include "core/io/fbx_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <stdexcept>

#include "core/error.h"
#include "core/io/collada_writer.h"
#include "core/mesh/skinning.h"

namespace rt::detail {

namespace {

constexpr int64_t kTicksPerSecond = 46186158000LL;  // FBX's KTime
constexpr double kDegrees = 180.0 / 3.14159265358979323846;

/// One node record of the binary format: a name, typed properties and nested records.
class FbxNode {
public:
    explicit FbxNode(std::string name) : m_name(std::move(name)) {}

    FbxNode& add(const std::string& name) { return m_children.emplace_back(name); }

    FbxNode& i32(int32_t v) { return scalar('I', v); }
    FbxNode& i64(int64_t v) { return scalar('L', v); }
    FbxNode& f64(double v) { return scalar('D', v); }
    FbxNode& boolean(bool v) { return scalar('C', static_cast<char>(v ? 'T' : 'F')); }
    FbxNode& str(const std::string& s) { return sized('S', s); }
    FbxNode& raw(const std::string& bytes) { return sized('R', bytes); }
    template <typename T>
    FbxNode& array(char type, const std::vector<T>& values) {
        m_props += type;
        put(static_cast<uint32_t>(values.size()));
        put(uint32_t{0});  // not compressed
        put(static_cast<uint32_t>(values.size() * sizeof(T)));
        m_props.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
        ++m_count;
        return *this;
    }
    FbxNode& f64s(const std::vector<double>& v) { return array('d', v); }
    FbxNode& f32s(const std::vector<float>& v) { return array('f', v); }
    FbxNode& i32s(const std::vector<int32_t>& v) { return array('i', v); }
    FbxNode& i64s(const std::vector<int64_t>& v) { return array('l', v); }

    /// A child with one property, as `Version: 100`.
    FbxNode& value(const std::string& name, int32_t v) { return add(name).i32(v), *this; }
    FbxNode& text(const std::string& name, const std::string& v) { return add(name).str(v), *this; }

    const std::string& name() const { return m_name; }
    const std::deque<FbxNode>& children() const { return m_children; }

    /// Appends the record (FBX 7.4: 32-bit offsets, absolute within `out`).
    void write(std::string& out) const {
        const size_t start = out.size();
        putTo(out, uint32_t{0});
        putTo(out, m_count);
        putTo(out, static_cast<uint32_t>(m_props.size()));
        out += static_cast<char>(m_name.size());
        out += m_name;
        out += m_props;
        for (const FbxNode& c : m_children) c.write(out);
        if (!m_children.empty() || m_count == 0) out.append(13, '\0');  // the nested list's end
        if (out.size() > UINT32_MAX) throw std::length_error("over 4 GB, more than FBX 7.4's 32-bit offsets reach");
        const auto end = static_cast<uint32_t>(out.size());
        std::memcpy(&out[start], &end, 4);
    }

private:
    template <typename T>
    static void putTo(std::string& out, T v) {
        out.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <typename T>
    void put(T v) {
        putTo(m_props, v);
    }
    FbxNode& sized(char type, const std::string& bytes) {  // a length, then the bytes
        m_props += type;
        put(static_cast<uint32_t>(bytes.size()));
        m_props += bytes;
        ++m_count;
        return *this;
    }
    template <typename T>
    FbxNode& scalar(char type, T v) {
        m_props += type;
        put(v);
        ++m_count;
        return *this;
    }

    std::string m_name;
    std::string m_props;
    uint32_t m_count = 0;
    std::deque<FbxNode> m_children;  // stable references while children are added
};

/// `Properties70` entries: P: name, type, label, flags, values.
class Props70 {
public:
    explicit Props70(FbxNode& parent) : m_node(parent.add("Properties70")) {}
    FbxNode& p(const std::string& name, const std::string& type, const std::string& label, const std::string& flags) {
        return m_node.add("P").str(name).str(type).str(label).str(flags);
    }
    void vec(const std::string& name, const std::string& type, const Eigen::Vector3d& v) {
        p(name, type, "", "A").f64(v.x()).f64(v.y()).f64(v.z());
    }
    void integer(const std::string& name, int v) { p(name, "int", "Integer", "").i32(v); }
    void number(const std::string& name, double v) { p(name, "double", "Number", "").f64(v); }
    void time(const std::string& name, int64_t v) { p(name, "KTime", "Time", "").i64(v); }

private:
    FbxNode& m_node;
};

std::string objectName(const std::string& name, const char* cls) { return name + std::string("\0\1", 2) + cls; }

std::vector<double> matrixArray(const Eigen::Matrix4d& m) { return {m.data(), m.data() + 16}; }  // column-major

/// Euler angles (radians) for order XYZ, R = Rz · Ry · Rx.
Eigen::Vector3d eulerXYZ(const Eigen::Matrix3d& m) {
    const double sy = std::clamp(-m(2, 0), -1.0, 1.0);
    if (std::abs(sy) > 1 - 1e-12) return {std::atan2(-m(1, 2), m(1, 1)), std::asin(sy), 0.0};
    return {std::atan2(m(2, 1), m(2, 2)), std::asin(sy), std::atan2(m(1, 0), m(0, 0))};
}

/// The Euler triple for `q` nearest to `previous` (either of the two solutions, each turned by whole turns):
/// curves that do not jump by 360° between keys.
Eigen::Vector3d continuousEuler(const Eigen::Quaterniond& q, const Eigen::Vector3d& previous) {
    const double pi = 3.14159265358979323846;
    const Eigen::Vector3d a = eulerXYZ(q.normalized().toRotationMatrix());
    const Eigen::Vector3d b(a.x() + pi, pi - a.y(), a.z() + pi);
    auto unwrap = [&](Eigen::Vector3d e) {
        for (int k = 0; k < 3; ++k) e[k] += 2 * pi * std::round((previous[k] - e[k]) / (2 * pi));
        return e;
    };
    const Eigen::Vector3d ua = unwrap(a), ub = unwrap(b);
    return (ua - previous).squaredNorm() <= (ub - previous).squaredNorm() ? ua : ub;
}

class FbxBuilder {
public:
    FbxBuilder(const Character& ch, const std::string& outputDir, const ExportOptions& options)
        : m_ch(ch), m_outputDir(outputDir), m_options(options) {}

    std::string build() {
        header();
        settings();
        documents();
        m_top.emplace_back("References");
        FbxNode& definitions = m_top.emplace_back("Definitions");
        FbxNode& objects = m_top.emplace_back("Objects");
        m_objects = &objects;
        m_connections = &m_top.emplace_back("Connections");
        materials();
        skeleton();
        for (size_t mi = 0; mi < m_ch.meshes.size(); ++mi) mesh(static_cast<int>(mi));
        bindPose();
        for (const Animation& clip : m_ch.animations) animation(clip);
        countObjects(definitions);
        takes();

        std::string out("Kaydara FBX Binary  \0\x1a\0", 23);
        const uint32_t version = 7400;
        out.append(reinterpret_cast<const char*>(&version), 4);
        for (const FbxNode& n : m_top) n.write(out);
        out.append(13, '\0');
        static const unsigned char footId[16] = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66,
                                                 0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
        out.append(reinterpret_cast<const char*>(footId), 16);
        out.append(4, '\0');
        out.append(16 - out.size() % 16, '\0');
        out.append(reinterpret_cast<const char*>(&version), 4);
        out.append(120, '\0');
        static const unsigned char magic[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e,
                                                0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};
        out.append(reinterpret_cast<const char*>(magic), 16);
        return out;  // FbxNode::write refuses offsets past 4 GB
    }

private:
    int64_t newId() { return m_nextId++; }
    void connect(int64_t child, int64_t parent) { m_connections->add("C").str("OO").i64(child).i64(parent); }
    void connect(int64_t child, int64_t parent, const std::string& property) {
        m_connections->add("C").str("OP").i64(child).i64(parent).str(property);
    }
    FbxNode& object(const char* type, int64_t id, const std::string& name, const char* cls,
                    const std::string& subclass) {
        return m_objects->add(type).i64(id).str(objectName(name, cls)).str(subclass);
    }

    void header() {
        FbxNode& h = m_top.emplace_back("FBXHeaderExtension");
        h.value("FBXHeaderVersion", 1003).value("FBXVersion", 7400).text("Creator", "RigTransfer " RT_VERSION);
    }

    /// What the FBX SDK (Unity, Unreal, Maya) expects around the objects: file id, creation time, the scene
    /// document, the object counts per type and one take per clip.
    void documents() {
        m_top.emplace_back("FileId").raw(std::string("\x28\xb3\x2a\xeb\xb6\x24\xcc\xc2\xbf\xc8\xb0\x2a\xa9\x2b\xfc\xf1", 16));
        m_top.emplace_back("CreationTime").str("1970-01-01 10:00:00:000");
        m_top.emplace_back("Creator").str("RigTransfer " RT_VERSION);
        FbxNode& docs = m_top.emplace_back("Documents");
        docs.value("Count", 1);
        FbxNode& doc = docs.add("Document").i64(newId()).str("Scene").str("Scene");
        Props70 p(doc);
        p.p("SourceObject", "object", "", "");
        p.p("ActiveAnimStackName", "KString", "", "").str(m_ch.animations.empty() ? "" : m_ch.animations[0].name);
        doc.add("RootNode").i64(0);
    }

    void countObjects(FbxNode& definitions) {
        std::map<std::string, int> counts{{"GlobalSettings", 1}};
        for (const FbxNode& o : m_objects->children()) ++counts[o.name()];
        int total = 0;
        for (const auto& [type, n] : counts) total += n;
        definitions.value("Version", 100).value("Count", total);
        for (const auto& [type, n] : counts) definitions.add("ObjectType").str(type).value("Count", n);
    }

    void takes() {
        FbxNode& t = m_top.emplace_back("Takes");
        t.text("Current", m_ch.animations.empty() ? "" : m_ch.animations[0].name);
        for (const Animation& clip : m_ch.animations) {
            const int64_t stop = std::llround(clip.duration * static_cast<double>(kTicksPerSecond));
            FbxNode& take = t.add("Take").str(clip.name);
            take.text("FileName", clip.name + ".tak");
            take.add("LocalTime").i64(0).i64(stop);
            take.add("ReferenceTime").i64(0).i64(stop);
        }
    }

    void settings() {
        FbxNode& g = m_top.emplace_back("GlobalSettings");
        g.value("Version", 1000);
        Props70 p(g);
        p.integer("UpAxis", 1);
        p.integer("UpAxisSign", 1);
        p.integer("FrontAxis", 2);
        p.integer("FrontAxisSign", 1);
        p.integer("CoordAxis", 0);
        p.integer("CoordAxisSign", 1);
        p.integer("OriginalUpAxis", 1);
        p.integer("OriginalUpAxisSign", 1);
        p.number("UnitScaleFactor", 100.0);  // centimetres per unit: the model is in metres
        p.number("OriginalUnitScaleFactor", 100.0);
        p.p("TimeMode", "enum", "", "").i32(6);  // 30 frames per second
        p.number("CustomFrameRate", 30.0);
    }

    void materials() {
        const size_t count = std::max<size_t>(1, m_ch.materials.size());
        for (size_t i = 0; i < count; ++i) {
            const Material m =
                i < m_ch.materials.size() ? m_ch.materials[i] : Material{"default", {}, Eigen::Vector4d::Ones()};
            const int64_t id = newId();
            m_materialIds.push_back(id);
            FbxNode& mat =
                object("Material", id, m.name.empty() ? "material" + std::to_string(i) : m.name, "Material", "");
            mat.value("Version", 102).text("ShadingModel", "lambert").value("MultiLayer", 0);
            Props70 p(mat);
            p.vec("DiffuseColor", "Color", m.baseColor.head<3>());
            p.p("DiffuseFactor", "Number", "", "A").f64(1.0);
            p.p("Opacity", "Number", "", "A").f64(m.baseColor[3]);
            const std::string uri = textureUriFor(m_ch, m.baseColorTexture, m_outputDir);
            if (uri.empty()) continue;
            const int64_t tex = newId();
            FbxNode& t = object("Texture", tex, m.name + "_texture", "Texture", "");
            t.text("Type", "TextureVideoClip")
                .value("Version", 202)
                .text("TextureName", objectName(m.name + "_texture", "Texture"));
            t.text("Media", "").text("FileName", uri).text("RelativeFilename", uri);
            Props70 tp(t);
            tp.p("UseMaterial", "bool", "", "").i32(1);
            connect(tex, id, "DiffuseColor");
        }
    }

    void skeleton() {
        const Skeleton& sk = m_ch.skeleton;
        if (sk.isEmpty()) return;
        m_armature = newId();
        model(m_armature, "Armature", "Null", sk.rootParent);
        connect(m_armature, 0);
        for (int j = 0; j < sk.jointCount(); ++j) {
            const int64_t id = newId(), attribute = newId();
            m_jointIds.push_back(id);
            model(id, sk.joints[j].name, "LimbNode", sk.joints[j].localBind);
            FbxNode& a = object("NodeAttribute", attribute, sk.joints[j].name, "NodeAttribute", "LimbNode");
            a.text("TypeFlags", "Skeleton");
            connect(attribute, id);
            connect(id, sk.joints[j].parent >= 0 ? m_jointIds[sk.joints[j].parent] : m_armature);
        }
    }

    void model(int64_t id, const std::string& name, const char* type, const Eigen::Matrix4d& local) {
        Eigen::Vector3d t, s;
        Eigen::Quaterniond r;
        decompose(local, t, r, s);
        FbxNode& m = object("Model", id, name, "Model", type);
        m.value("Version", 232);
        Props70 p(m);
        p.integer("DefaultAttributeIndex", 0);
        p.vec("Lcl Translation", "Lcl Translation", t);
        p.vec("Lcl Rotation", "Lcl Rotation", eulerXYZ(r.toRotationMatrix()) * kDegrees);
        p.vec("Lcl Scaling", "Lcl Scaling", s);
        m.add("Shading").boolean(true);
        m.text("Culling", "CullingOff");
    }

    void mesh(int mi) {
        const Mesh& m = m_ch.meshes[mi];
        const std::string name = m.name.empty() ? "mesh" + std::to_string(mi) : m.name;
        const int64_t modelId = newId(), geometryId = newId();
        m_meshModels.push_back(modelId);
        model(modelId, meshNodeName(m_ch, static_cast<size_t>(mi)), "Mesh", Eigen::Matrix4d::Identity());
        connect(modelId, 0);
        FbxNode& g = object("Geometry", geometryId, name, "Geometry", "Mesh");
        connect(geometryId, modelId);
        const int material = m.material >= 0 && m.material < static_cast<int>(m_materialIds.size()) ? m.material : 0;
        connect(m_materialIds[material], modelId);

        std::vector<double> vertices(m.V.rows() * 3);
        for (int v = 0; v < m.vertexCount(); ++v)
            for (int c = 0; c < 3; ++c) vertices[3 * v + c] = m.V(v, c);
        std::vector<int32_t> polygon(m.F.rows() * 3);
        for (int f = 0; f < m.faceCount(); ++f)
            for (int c = 0; c < 3; ++c) polygon[3 * f + c] = c == 2 ? ~m.F(f, c) : m.F(f, c);  // last corner: -(i+1)
        g.add("Vertices").f64s(vertices);
        g.add("PolygonVertexIndex").i32s(polygon);
        g.value("GeometryVersion", 124);
        FbxNode& layer = g.add("Layer");
        layer.i32(0);
        layer.value("Version", 100);
        auto layerElement = [&](const char* type) {
            FbxNode& e = layer.add("LayerElement");
            e.text("Type", type).value("TypedIndex", 0);
        };
        if (m.N.rows() == m.V.rows()) {
            FbxNode& n = g.add("LayerElementNormal");
            n.i32(0);
            n.value("Version", 101).text("Name", "").text("MappingInformationType", "ByPolygonVertex");
            n.text("ReferenceInformationType", "Direct");
            std::vector<double> normals;
            normals.reserve(polygon.size() * 3);
            for (int f = 0; f < m.faceCount(); ++f)
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 3; ++k) normals.push_back(m.N(m.F(f, c), k));
            n.add("Normals").f64s(normals);
            layerElement("LayerElementNormal");
        }
        if (m.UV.rows() == m.V.rows()) {
            FbxNode& u = g.add("LayerElementUV");
            u.i32(0);
            u.value("Version", 101).text("Name", "UVMap").text("MappingInformationType", "ByPolygonVertex");
            u.text("ReferenceInformationType", "IndexToDirect");
            std::vector<double> uv(m.UV.rows() * 2);
            for (int v = 0; v < m.vertexCount(); ++v) uv[2 * v] = m.UV(v, 0), uv[2 * v + 1] = m.UV(v, 1);
            std::vector<int32_t> index(polygon.size());
            for (int f = 0; f < m.faceCount(); ++f)
                for (int c = 0; c < 3; ++c) index[3 * f + c] = m.F(f, c);
            u.add("UV").f64s(uv);
            u.add("UVIndex").i32s(index);
            layerElement("LayerElementUV");
        }
        FbxNode& mat = g.add("LayerElementMaterial");
        mat.i32(0);
        mat.value("Version", 101).text("Name", "").text("MappingInformationType", "AllSame");
        mat.text("ReferenceInformationType", "IndexToDirect");
        mat.add("Materials").i32s({0});
        layerElement("LayerElementMaterial");

        if (!m.skin.isEmpty() && !m_jointIds.empty()) skin(m, geometryId);
    }

    void skin(const Mesh& m, int64_t geometryId) {
        Skin s = m.skin;
        s.limitInfluences(std::clamp(m_options.maxInfluences, 1, 8));
        const Skeleton& sk = m_ch.skeleton;
        std::vector<std::vector<int32_t>> indexes(sk.jointCount());
        std::vector<std::vector<double>> weights(sk.jointCount());
        for (int v = 0; v < m.vertexCount(); ++v)
            for (const Influence& w : s.weights[v])
                if (w.joint >= 0 && w.joint < sk.jointCount()) {
                    indexes[w.joint].push_back(v);
                    weights[w.joint].push_back(w.weight);
                }
        const int64_t skinId = newId();
        FbxNode& deformer = object("Deformer", skinId, "Skin", "Deformer", "Skin");
        deformer.value("Version", 101);
        deformer.add("Link_DeformAcuracy").f64(50.0);
        connect(skinId, geometryId);
        for (int j = 0; j < sk.jointCount(); ++j) {
            if (indexes[j].empty()) continue;
            const int64_t id = newId();
            FbxNode& c = object("Deformer", id, sk.joints[j].name, "SubDeformer", "Cluster");
            c.value("Version", 100);
            c.add("UserData").str("").str("");
            c.add("Indexes").i32s(indexes[j]);
            c.add("Weights").f64s(weights[j]);
            c.add("Transform").f64s(matrixArray(sk.joints[j].inverseBind));  // mesh at the origin
            c.add("TransformLink").f64s(matrixArray(sk.joints[j].globalBind));
            connect(id, skinId);
            connect(m_jointIds[j], id);
        }
    }

    void bindPose() {
        const Skeleton& sk = m_ch.skeleton;
        if (sk.isEmpty()) return;
        FbxNode& pose = object("Pose", newId(), "BindPose", "Pose", "BindPose");
        pose.text("Type", "BindPose").value("Version", 100);
        pose.add("NbPoseNodes").i32(static_cast<int32_t>(m_meshModels.size() + sk.joints.size()));
        // Node + Matrix (character space) per mesh and joint.
        for (int64_t id : m_meshModels) {
            FbxNode& pn = pose.add("PoseNode");
            pn.add("Node").i64(id);
            pn.add("Matrix").f64s(matrixArray(Eigen::Matrix4d::Identity()));
        }
        for (int j = 0; j < sk.jointCount(); ++j) {
            FbxNode& pn = pose.add("PoseNode");
            pn.add("Node").i64(m_jointIds[j]);
            pn.add("Matrix").f64s(matrixArray(sk.joints[j].globalBind));
        }
    }

    void curveNode(int64_t layer, int64_t model, const char* shortName, const char* property,
                   const std::vector<double>& times, const std::vector<Eigen::Vector3d>& values) {
        const int64_t node = newId();
        FbxNode& cn = object("AnimationCurveNode", node, shortName, "AnimCurveNode", "");
        Props70 p(cn);
        static const char* axes[3] = {"d|X", "d|Y", "d|Z"};
        for (int k = 0; k < 3; ++k) p.p(axes[k], "Number", "", "A").f64(values.front()[k]);
        connect(node, layer);
        connect(node, model, property);
        std::vector<int64_t> keyTimes;
        for (double t : times) keyTimes.push_back(std::llround(t * static_cast<double>(kTicksPerSecond)));
        for (int k = 0; k < 3; ++k) {
            const int64_t curve = newId();
            FbxNode& c = object("AnimationCurve", curve, "", "AnimCurve", "");
            std::vector<float> v;
            for (const auto& value : values) v.push_back(static_cast<float>(value[k]));
            c.add("Default").f64(values.front()[k]);
            c.value("KeyVer", 4008);
            c.add("KeyTime").i64s(keyTimes);
            c.add("KeyValueFloat").f32s(v);
            c.add("KeyAttrFlags").i32s({24836});  // linear keys (as Blender's exporter writes them)
            c.add("KeyAttrDataFloat").f32s({0.f, 0.f, 9.419963346924634e-30f, 0.f});
            c.add("KeyAttrRefCount").i32s({static_cast<int32_t>(times.size())});
            connect(curve, node, axes[k]);
        }
    }

    void animation(const Animation& clip) {
        const Skeleton& sk = m_ch.skeleton;
        if (sk.isEmpty()) return;
        const int64_t stack = newId(), layer = newId();
        FbxNode& st = object("AnimationStack", stack, clip.name, "AnimStack", "");
        const int64_t stop = std::llround(clip.duration * static_cast<double>(kTicksPerSecond));
        {
            Props70 p(st);
            p.time("LocalStart", 0);
            p.time("LocalStop", stop);
            p.time("ReferenceStart", 0);
            p.time("ReferenceStop", stop);
        }
        object("AnimationLayer", layer, "BaseLayer", "AnimLayer", "").add("Properties70");  // readers want a scope
        connect(layer, stack);
        for (const JointTrack& t : clip.tracks) {
            if (t.joint < 0 || t.joint >= sk.jointCount()) continue;
            const int64_t model = m_jointIds[t.joint];
            auto vectorCurve = [&](const std::vector<Key<Eigen::Vector3d>>& keys, const char* shortName,
                                   const char* property) {
                if (keys.empty()) return;
                std::vector<double> times;
                std::vector<Eigen::Vector3d> values;
                for (const auto& k : keys) times.push_back(k.time), values.push_back(k.value);
                curveNode(layer, model, shortName, property, times, values);
            };
            vectorCurve(t.translation, "T", "Lcl Translation");
            if (!t.rotation.empty()) {
                std::vector<double> times;
                std::vector<Eigen::Vector3d> values;
                Eigen::Vector3d previous = eulerXYZ(t.rotation.front().value.normalized().toRotationMatrix());
                for (const auto& k : t.rotation) {
                    previous = continuousEuler(k.value, previous);
                    times.push_back(k.time);
                    values.push_back(previous * kDegrees);
                }
                curveNode(layer, model, "R", "Lcl Rotation", times, values);
            }
            vectorCurve(t.scale, "S", "Lcl Scaling");
        }
    }

    const Character& m_ch;
    std::string m_outputDir;
    ExportOptions m_options;
    std::deque<FbxNode> m_top;
    FbxNode* m_objects = nullptr;
    FbxNode* m_connections = nullptr;
    int64_t m_nextId = 1000000000LL;
    int64_t m_armature = 0;
    std::vector<int64_t> m_materialIds, m_jointIds, m_meshModels;
};

}  // namespace

void writeFbx(const Character& character, const std::string& path, const std::string& outputDir,
              const ExportOptions& options) {
    std::string bytes;
    try {
        bytes = FbxBuilder(character, outputDir, options).build();
    } catch (const std::length_error& e) {
        throw InputError(path, std::string("cannot be written as FBX: ") + e.what());
    }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot be opened for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw InputError(path, "write failed (disk full?)");
}

}  // namespace rt::detail
