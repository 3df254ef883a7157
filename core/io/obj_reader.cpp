#include "core/io/obj_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "core/error.h"

namespace rt::detail {

namespace {

struct Corner {
    int v = -1, t = -1, n = -1;
};

struct FaceRun {
    std::string object;
    int material = -1;
    std::vector<std::array<Corner, 3>> triangles;
};

std::string trim(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    size_t i = 0;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    return s.substr(i);
}

void readMtl(const std::filesystem::path& file, Character& ch, std::map<std::string, int>& byName) {
    std::ifstream in(file);
    if (!in) {
        ch.warnings.push_back("material library '" + file.filename().string() + "' not found");
        return;
    }
    std::string line;
    int current = -1;
    while (std::getline(in, line)) {
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key) || key[0] == '#') continue;
        if (key == "newmtl") {
            Material m;
            m.name = trim(line.substr(line.find("newmtl") + 6));
            byName[m.name] = current = static_cast<int>(ch.materials.size());
            ch.materials.push_back(m);
        } else if (current >= 0 && key == "Kd") {
            double r = 1, g = 1, b = 1;
            ss >> r >> g >> b;
            ch.materials[current].baseColor = Eigen::Vector4d(r, g, b, 1);
        } else if (current >= 0 && key == "map_Kd") {
            std::string rest = trim(line.substr(line.find("map_Kd") + 6));
            const auto space = rest.find_last_of(" \t");  // options (-s, -o ...) precede the file name
            ch.materials[current].baseColorTexture = space == std::string::npos ? rest : rest.substr(space + 1);
        }
    }
}

/// Whitespace-separated tokens of one line, as `std::istringstream >>` splits them (without a stream per line).
class Tokens {
public:
    explicit Tokens(const std::string& line) : m_s(line) {}
    bool next(std::string& out) {
        while (m_i < m_s.size() && std::isspace(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
        if (m_i >= m_s.size()) return false;
        const size_t start = m_i;
        while (m_i < m_s.size() && !std::isspace(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
        out.assign(m_s, start, m_i - start);
        return true;
    }

private:
    const std::string& m_s;
    size_t m_i = 0;
};

}  // namespace

Character readObj(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot be opened for reading");
    Character ch;
    ch.sourcePath = path;
    std::vector<Eigen::Vector3d> positions, normals;
    std::vector<Eigen::Vector2d> uvs;
    std::vector<FaceRun> runs;
    std::map<std::string, int> materialByName;
    std::string object = "mesh", line, key, tok;
    std::vector<Corner> poly;
    int material = -1, lineNo = 0, pointsOrLines = 0;
    auto fail = [&](const std::string& what) { throw InputError(path, "line " + std::to_string(lineNo) + ": " + what); };
    auto run = [&]() -> FaceRun& {
        if (runs.empty() || runs.back().object != object || runs.back().material != material)
            runs.push_back({object, material, {}});
        return runs.back();
    };
    auto index = [&](const std::string& tok, size_t count, const char* what) {
        if (tok.empty()) return -1;
        char* end = nullptr;
        const long i = std::strtol(tok.c_str(), &end, 10);
        if (*end || i == 0) fail(std::string("bad ") + what + " index '" + tok + "'");
        const long resolved = i > 0 ? i - 1 : static_cast<long>(count) + i;
        if (resolved < 0 || resolved >= static_cast<long>(count))
            fail(std::string(what) + " index " + tok + " is out of range (" + std::to_string(count) + " defined so far)");
        return static_cast<int>(resolved);
    };
    while (std::getline(in, line)) {
        ++lineNo;
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        Tokens ss(line);
        if (!ss.next(key)) continue;
        if (key == "v" || key == "vn" || key == "vt") {
            double a[3] = {0, 0, 0};
            const int need = key == "vt" ? 2 : 3;
            for (int k = 0; k < need; ++k) {
                if (!ss.next(tok)) {
                    if (key == "vt" && k == 1) break;  // 1D texture coordinate
                    fail("'" + key + "' needs " + std::to_string(need) + " numbers");
                }
                char* end = nullptr;
                a[k] = std::strtod(tok.c_str(), &end);
                if (*end) fail("'" + tok + "' is not a number");
            }
            if (key == "v") {
                const Eigen::Vector3d p(a[0], a[1], a[2]);
                if (!p.allFinite())
                    throw InputError(path, "vertex " + std::to_string(positions.size()) + " (line " + std::to_string(lineNo) +
                                               ") has a non-finite (NaN or infinite) coordinate");
                positions.push_back(p);
            } else if (key == "vn") {
                normals.emplace_back(a[0], a[1], a[2]);
            } else {
                uvs.emplace_back(a[0], a[1]);
            }
        } else if (key == "f") {
            poly.clear();
            while (ss.next(tok)) {
                Corner c;
                const auto s1 = tok.find('/');
                c.v = index(tok.substr(0, s1), positions.size(), "vertex");
                if (s1 != std::string::npos) {
                    const auto s2 = tok.find('/', s1 + 1);
                    c.t = index(tok.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1), uvs.size(), "texture");
                    if (s2 != std::string::npos) c.n = index(tok.substr(s2 + 1), normals.size(), "normal");
                }
                if (c.v < 0) fail("face corner '" + tok + "' has no vertex");
                poly.push_back(c);
            }
            if (poly.size() < 3) {
                ++pointsOrLines;
                continue;
            }
            for (size_t k = 1; k + 1 < poly.size(); ++k) run().triangles.push_back({poly[0], poly[k], poly[k + 1]});
        } else if (key == "p" || key == "l") {
            ++pointsOrLines;
        } else if (key == "o" || key == "g") {  // objects and groups: one mesh each (a group of its own file's parts)
            object = trim(line.substr(line.find(key) + key.size()));
            if (object.empty()) object = "mesh";
        } else if (key == "usemtl") {
            const std::string name = trim(line.substr(line.find("usemtl") + 6));
            auto it = materialByName.find(name);
            if (it == materialByName.end()) {
                Material m;
                m.name = name;
                it = materialByName.emplace(name, static_cast<int>(ch.materials.size())).first;
                ch.materials.push_back(m);
            }
            material = it->second;
        } else if (key == "mtllib") {
            const std::string lib = trim(line.substr(line.find("mtllib") + 6));
            readMtl(std::filesystem::path(path).parent_path() / lib, ch, materialByName);
        }  // s, vp, ...: no geometry of ours
    }
    if (runs.empty()) {
        if (pointsOrLines > 0) throw InputError(path, "contains only points or lines, not a triangle mesh");
        throw InputError(path, positions.empty() ? "contains no geometry" : "has no faces (only vertices)");
    }
    if (pointsOrLines) ch.warnings.push_back(std::to_string(pointsOrLines) + " point/line primitives dropped");

    // Direct mode: one mesh whose corners all use one index for v, vt and vn.
    bool direct = runs.size() == 1;
    for (const auto& r : runs)
        for (const auto& tri : r.triangles)
            for (const Corner& c : tri)
                direct = direct && (c.t < 0 || c.t == c.v) && (c.n < 0 || c.n == c.v);
    for (const FaceRun& r : runs) {
        Mesh m;
        m.name = r.object;
        m.material = r.material;
        std::vector<Corner> verts;
        std::map<std::tuple<int, int, int>, int> idOf;
        m.F.resize(static_cast<Eigen::Index>(r.triangles.size()), 3);
        bool hasT = true, hasN = true;
        if (direct) {
            for (int v = 0; v < static_cast<int>(positions.size()); ++v) {
                verts.push_back({v, v < static_cast<int>(uvs.size()) ? v : -1, v < static_cast<int>(normals.size()) ? v : -1});
            }
            for (size_t f = 0; f < r.triangles.size(); ++f)
                for (int k = 0; k < 3; ++k) {
                    const Corner& c = r.triangles[f][k];
                    m.F(f, k) = c.v;
                    hasT = hasT && c.t >= 0;
                    hasN = hasN && c.n >= 0;
                }
        } else {
            for (size_t f = 0; f < r.triangles.size(); ++f)
                for (int k = 0; k < 3; ++k) {
                    const Corner& c = r.triangles[f][k];
                    hasT = hasT && c.t >= 0;
                    hasN = hasN && c.n >= 0;
                    auto [it, inserted] = idOf.emplace(std::make_tuple(c.v, c.t, c.n), static_cast<int>(verts.size()));
                    if (inserted) verts.push_back(c);
                    m.F(f, k) = it->second;
                }
        }
        const int n = static_cast<int>(verts.size());
        m.V.resize(n, 3);
        if (hasN) m.N.resize(n, 3);
        if (hasT) m.UV.resize(n, 2);
        for (int i = 0; i < n; ++i) {
            m.V.row(i) = positions[verts[i].v].transpose();
            if (hasN) {
                Eigen::Vector3d nv = verts[i].n >= 0 ? normals[verts[i].n] : Eigen::Vector3d::Zero();
                if (!nv.allFinite()) nv.setZero();
                if (nv.norm() > 0) nv.normalize();
                m.N.row(i) = nv.transpose();
            }
            if (hasT) m.UV.row(i) = (verts[i].t >= 0 ? uvs[verts[i].t] : Eigen::Vector2d::Zero()).transpose();
        }
        ch.meshes.push_back(std::move(m));
    }
    return ch;
}

}  // namespace rt::detail
