#include "core/io/iqm_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "core/error.h"

namespace rt::detail {

namespace {

enum VertexArrayType : uint32_t { kPosition = 0, kTexcoord = 1, kNormal = 2, kBlendIndexes = 4, kBlendWeights = 5 };
enum Format : uint32_t { kUByte = 1, kFloat = 7 };

struct Header {
    uint32_t version, filesize, flags, numText, ofsText, numMeshes, ofsMeshes, numVertexArrays, numVertexes,
        ofsVertexArrays, numTriangles, ofsTriangles, ofsAdjacency, numJoints, ofsJoints, numPoses, ofsPoses, numAnims,
        ofsAnims, numFrames, numFrameChannels, ofsFrames, ofsBounds, numComment, ofsComment, numExtensions,
        ofsExtensions;
};

/// Bounds-checked reads from the whole file in memory.
class Bytes {
public:
    Bytes(std::string path, std::string data) : m_path(std::move(path)), m_data(std::move(data)) {}

    /// `count` records of `size` bytes at `offset`, or a refusal naming `what`.
    const char* at(uint64_t offset, uint64_t count, uint64_t size, const char* what) const {
        if (offset > m_data.size() || count * size > m_data.size() - offset)
            throw InputError(m_path, std::string("IQM ") + what + " lie outside the file (corrupt or truncated)");
        return m_data.data() + offset;
    }
    template <typename T>
    T get(const char* p) const {
        T v;
        std::memcpy(&v, p, sizeof(T));
        return v;
    }
    const std::string& path() const { return m_path; }
    uint64_t size() const { return m_data.size(); }

private:
    std::string m_path;
    std::string m_data;
};

class IqmReader {
public:
    IqmReader(const std::string& path, std::string data) : m_bytes(path, std::move(data)) {}

    Character read() {
        const char* h = m_bytes.at(0, 1, 16 + sizeof(Header), "header");
        if (std::memcmp(h, "INTERQUAKEMODEL\0", 16) != 0) fail("is not an IQM file (no INTERQUAKEMODEL header)");
        std::memcpy(&m_h, h + 16, sizeof(Header));
        if (m_h.version != 2) fail("is IQM version " + std::to_string(m_h.version) + "; only version 2 is read");
        if (m_h.filesize > m_bytes.size())
            fail("is truncated: " + std::to_string(m_bytes.size()) + " of the " + std::to_string(m_h.filesize) +
                 " bytes its header declares");
        m_text = m_bytes.at(m_h.ofsText, m_h.numText, 1, "texts");
        m_ch.sourcePath = m_bytes.path();
        m_ch.upAxis = 'Z';
        joints();
        meshes();
        animations();
        if (m_ch.meshes.empty()) fail("contains no triangle meshes");
        return std::move(m_ch);
    }

private:
    [[noreturn]] void fail(const std::string& problem) const { throw InputError(m_bytes.path(), problem); }

    std::string text(uint32_t offset) const {
        if (offset >= m_h.numText) return {};
        const char* s = m_text + offset;
        return std::string(s, strnlen(s, m_h.numText - offset));
    }

    /// IQM is Z up: (x, y, z) → (x, z, -y).
    static Eigen::Vector3d yUp(const Eigen::Vector3d& v) { return {v.x(), v.z(), -v.y()}; }

    void joints() {
        const char* p = m_bytes.at(m_h.ofsJoints, m_h.numJoints, 48, "joints");
        Skeleton& sk = m_ch.skeleton;
        sk.rootParent.setIdentity();
        sk.rootParent.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, 1, 0, -1, 0;
        for (uint32_t j = 0; j < m_h.numJoints; ++j, p += 48) {
            Joint joint;
            joint.name = text(m_bytes.get<uint32_t>(p));
            if (joint.name.empty()) joint.name = "joint" + std::to_string(j);
            joint.parent = m_bytes.get<int32_t>(p + 4);
            if (joint.parent >= static_cast<int>(j) || joint.parent < -1)
                fail("joint " + std::to_string(j) + " has parent " + std::to_string(joint.parent) +
                     " (parents must come first)");
            float f[10];
            std::memcpy(f, p + 8, sizeof(f));
            joint.localBind = compose(f);
            sk.joints.push_back(joint);
        }
        sk.updateGlobalsFromLocals();
    }

    /// Local transform from IQM's translate[3], rotate[4] (x, y, z, w), scale[3].
    Eigen::Matrix4d compose(const float* f) const {
        for (int k = 0; k < 10; ++k)
            if (!std::isfinite(f[k])) fail("a joint or pose has a non-finite transform");
        Eigen::Quaterniond q(f[6], f[3], f[4], f[5]);
        if (q.norm() == 0) q.setIdentity();
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
        m.block<3, 3>(0, 0) = q.normalized().toRotationMatrix() * Eigen::Vector3d(f[7], f[8], f[9]).asDiagonal();
        m.block<3, 1>(0, 3) = Eigen::Vector3d(f[0], f[1], f[2]);
        return m;
    }

    struct Array {
        const char* data = nullptr;
        uint32_t size = 0;
    };

    Array vertexArray(uint32_t type, uint32_t format, uint32_t minSize) {
        const char* p = m_bytes.at(m_h.ofsVertexArrays, m_h.numVertexArrays, 20, "vertex arrays");
        for (uint32_t a = 0; a < m_h.numVertexArrays; ++a, p += 20) {
            if (m_bytes.get<uint32_t>(p) != type) continue;
            const uint32_t fmt = m_bytes.get<uint32_t>(p + 8), size = m_bytes.get<uint32_t>(p + 12);
            if (fmt != format || size < minSize || size > 16) {
                m_ch.warnings.push_back("IQM vertex array of type " + std::to_string(type) +
                                        " in an unexpected format was skipped");
                return {};
            }
            const uint64_t element = (format == kFloat ? 4 : 1) * uint64_t{size};
            return {m_bytes.at(m_bytes.get<uint32_t>(p + 16), m_h.numVertexes, element, "vertex data"), size};
        }
        return {};
    }

    Eigen::Vector3d float3(const Array& a, uint32_t v) const {
        float f[3];
        std::memcpy(f, a.data + 4ull * a.size * v, sizeof(f));
        return {f[0], f[1], f[2]};
    }

    void meshes() {
        const Array pos = vertexArray(kPosition, kFloat, 3), uv = vertexArray(kTexcoord, kFloat, 2),
                    nor = vertexArray(kNormal, kFloat, 3), bi = vertexArray(kBlendIndexes, kUByte, 4),
                    bw = vertexArray(kBlendWeights, kUByte, 4);
        if (!pos.data) fail("has no vertex positions");
        const char* tris = m_bytes.at(m_h.ofsTriangles, m_h.numTriangles, 12, "triangles");
        const char* p = m_bytes.at(m_h.ofsMeshes, m_h.numMeshes, 24, "meshes");
        const bool skinned = bi.data && bw.data && !m_ch.skeleton.isEmpty();
        for (uint32_t mi = 0; mi < m_h.numMeshes; ++mi, p += 24) {
            const uint32_t first = m_bytes.get<uint32_t>(p + 8), count = m_bytes.get<uint32_t>(p + 12),
                           firstTri = m_bytes.get<uint32_t>(p + 16), triCount = m_bytes.get<uint32_t>(p + 20);
            if (uint64_t{first} + count > m_h.numVertexes || uint64_t{firstTri} + triCount > m_h.numTriangles)
                fail("mesh " + std::to_string(mi) + " names vertices or triangles the file does not have");
            Mesh m;
            m.name = text(m_bytes.get<uint32_t>(p));
            if (m.name.empty()) m.name = "mesh" + std::to_string(mi);
            m.material = material(text(m_bytes.get<uint32_t>(p + 4)));
            m.V.resize(count, 3);
            if (nor.data) m.N.resize(count, 3);
            if (uv.data) m.UV.resize(count, 2);
            if (skinned) m.skin.weights.assign(count, {});
            for (uint32_t v = 0; v < count; ++v) {
                const Eigen::Vector3d x = float3(pos, first + v);
                if (!x.allFinite())
                    fail("mesh '" + m.name + "' vertex " + std::to_string(v) + " has a non-finite coordinate");
                m.V.row(v) = yUp(x).transpose();
                if (nor.data) {
                    Eigen::Vector3d n = yUp(float3(nor, first + v));
                    if (!n.allFinite() || n.norm() == 0)
                        n.setZero();
                    else
                        n.normalize();
                    m.N.row(v) = n.transpose();
                }
                if (uv.data) {
                    float t[2];
                    std::memcpy(t, uv.data + 4ull * uv.size * (first + v), sizeof(t));
                    m.UV.row(v) << t[0], 1.0 - t[1];  // IQM: origin top-left
                }
                if (skinned)
                    weights(m, v, bi.data + 1ull * bi.size * (first + v), bw.data + 1ull * bw.size * (first + v));
            }
            m.F.resize(triCount, 3);
            for (uint32_t f = 0; f < triCount; ++f) {
                uint32_t c[3];
                std::memcpy(c, tris + 12ull * (firstTri + f), sizeof(c));
                for (uint32_t& k : c) {
                    if (k < first || k >= first + count)
                        fail("mesh '" + m.name + "' triangle " + std::to_string(f) + " uses vertex " +
                             std::to_string(k) + ", outside the mesh");
                    k -= first;
                }
                m.F.row(f) << static_cast<int>(c[0]), static_cast<int>(c[2]),
                    static_cast<int>(c[1]);  // IQM winds clockwise
            }
            if (triCount == 0) continue;
            if (skinned) m.skin.limitInfluences(4);
            m_ch.meshes.push_back(std::move(m));
        }
    }

    void weights(Mesh& m, uint32_t v, const char* index, const char* weight) const {
        for (int k = 0; k < 4; ++k) {
            const auto j = static_cast<unsigned char>(index[k]);
            const double w = static_cast<unsigned char>(weight[k]) / 255.0;
            if (w <= 0) continue;
            if (j >= m_ch.skeleton.joints.size())
                fail("mesh '" + m.name + "' vertex " + std::to_string(v) + " is weighted to joint " +
                     std::to_string(j) + ", which the file does not have");
            m.skin.weights[v].push_back({static_cast<int>(j), w});
        }
    }

    int material(const std::string& name) {
        if (name.empty()) return -1;
        for (size_t i = 0; i < m_ch.materials.size(); ++i)
            if (m_ch.materials[i].name == name) return static_cast<int>(i);
        Material mat;
        mat.name = name;
        mat.baseColorTexture = name;  // IQM names a mesh's material by its texture file
        m_ch.materials.push_back(mat);
        return static_cast<int>(m_ch.materials.size()) - 1;
    }

    /// Each pose channel (translate xyz, rotate xyzw, scale xyz): offset + frame value × scale where the mask
    /// says the channel is animated.
    void animations() {
        if (m_h.numAnims == 0) return;
        if (m_h.numPoses != m_h.numJoints)
            fail("has " + std::to_string(m_h.numPoses) + " poses for " + std::to_string(m_h.numJoints) + " joints");
        const char* poses = m_bytes.at(m_h.ofsPoses, m_h.numPoses, 88, "poses");
        const char* frames = m_bytes.at(m_h.ofsFrames, uint64_t{m_h.numFrames} * m_h.numFrameChannels, 2, "frames");
        const char* anims = m_bytes.at(m_h.ofsAnims, m_h.numAnims, 20, "animations");
        for (uint32_t a = 0; a < m_h.numAnims; ++a, anims += 20) {
            Animation clip;
            clip.name = text(m_bytes.get<uint32_t>(anims));
            if (clip.name.empty()) clip.name = "clip" + std::to_string(a);
            const uint32_t first = m_bytes.get<uint32_t>(anims + 4), count = m_bytes.get<uint32_t>(anims + 8);
            const float rate = m_bytes.get<float>(anims + 12);
            clip.ticksPerSecond = std::isfinite(rate) && rate > 0 ? rate : 24.0;
            if (uint64_t{first} + count > m_h.numFrames)
                fail("animation '" + clip.name + "' runs past the file's frames");
            clip.duration = count > 1 ? (count - 1) / clip.ticksPerSecond : 0.0;
            clip.tracks.resize(m_h.numJoints);
            for (uint32_t j = 0; j < m_h.numJoints; ++j) clip.tracks[j].joint = static_cast<int>(j);
            for (uint32_t f = first; f < first + count; ++f) {
                const char* channel = frames + 2ull * m_h.numFrameChannels * f;
                const char* end = channel + 2ull * m_h.numFrameChannels;
                const double time = (f - first) / clip.ticksPerSecond;
                for (uint32_t j = 0; j < m_h.numJoints; ++j) {
                    const char* pose = poses + 88ull * j;
                    const uint32_t mask = m_bytes.get<uint32_t>(pose + 4);
                    float value[10];
                    for (int c = 0; c < 10; ++c) {
                        value[c] = m_bytes.get<float>(pose + 8 + 4 * c);
                        if (mask & (1u << c)) {
                            if (channel + 2 > end)
                                fail("animation '" + clip.name + "' has fewer frame channels than its poses use");
                            value[c] += m_bytes.get<uint16_t>(channel) * m_bytes.get<float>(pose + 48 + 4 * c);
                            channel += 2;
                        }
                    }
                    for (float v : value)
                        if (!std::isfinite(v)) fail("animation '" + clip.name + "' has a non-finite key");
                    JointTrack& track = clip.tracks[j];
                    track.translation.push_back({time, Eigen::Vector3d(value[0], value[1], value[2])});
                    track.rotation.push_back(
                        {time, Eigen::Quaterniond(value[6], value[3], value[4], value[5]).normalized()});
                    track.scale.push_back({time, Eigen::Vector3d(value[7], value[8], value[9])});
                }
            }
            m_ch.animations.push_back(std::move(clip));
        }
    }

    Bytes m_bytes;
    Header m_h{};
    const char* m_text = nullptr;
    Character m_ch;
};

}  // namespace

Character readIqm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot be opened for reading");
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return IqmReader(path, std::move(data)).read();
}

}  // namespace rt::detail
