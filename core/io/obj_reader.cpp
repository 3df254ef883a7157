#include "core/io/obj_reader.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <tuple>
#include <type_traits>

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

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
    while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
    while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
    return s;
}

/// The white-space separated words of one line, in order.
class Words {
public:
    explicit Words(std::string_view line) : m_line(line) {}
    bool next(std::string_view& word) {
        while (m_at < m_line.size() && isSpace(m_line[m_at])) ++m_at;
        if (m_at == m_line.size()) return false;
        const size_t start = m_at;
        while (m_at < m_line.size() && !isSpace(m_line[m_at])) ++m_at;
        word = m_line.substr(start, m_at - start);
        return true;
    }
    std::string_view rest() const { return trim(m_line.substr(m_at)); }

private:
    std::string_view m_line;
    size_t m_at = 0;
};

/// The whole word as a number (std::from_chars: locale-independent, and no string per word; what it does not
/// take, a '+' sign or a hexadecimal number, goes to strtod/strtol as before). False if any of it is left over.
template <typename Number>
bool parseNumber(std::string_view word, Number& out) {
    const char* last = word.data() + word.size();
    const auto [end, ec] = std::from_chars(word.data(), last, out);
    if (ec == std::errc() && end == last) return true;
    const std::string copy(word);
    char* rest = nullptr;
    if constexpr (std::is_floating_point_v<Number>) out = std::strtod(copy.c_str(), &rest);
    else out = std::strtol(copy.c_str(), &rest, 10);
    return *rest == '\0';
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
            m.name = trim(std::string_view(line).substr(line.find("newmtl") + 6));
            byName[m.name] = current = static_cast<int>(ch.materials.size());
            ch.materials.push_back(m);
        } else if (current >= 0 && key == "Kd") {
            double r = 1, g = 1, b = 1;
            ss >> r >> g >> b;
            ch.materials[current].baseColor = Eigen::Vector4d(r, g, b, 1);
        } else if (current >= 0 && key == "map_Kd") {
            const std::string rest(trim(std::string_view(line).substr(line.find("map_Kd") + 6)));
            const auto space = rest.find_last_of(" \t");  // options (-s, -o ...) precede the file name
            ch.materials[current].baseColorTexture = space == std::string::npos ? rest : rest.substr(space + 1);
        }
    }
}

/// An OBJ file read line by line: positions, normals, UVs, and the triangles by object and material (runs).
class ObjParser {
public:
    ObjParser(const std::string& path, Character& ch) : m_path(path), m_ch(ch) {}
    /// The lines of `in` (split at '\n' as std::getline does), read in blocks.
    void parse(std::istream& in);

    std::vector<Eigen::Vector3d> positions, normals;
    std::vector<Eigen::Vector2d> uvs;
    std::vector<FaceRun> runs;
    int pointsOrLines = 0;

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(m_path, "line " + std::to_string(m_lineNo) + ": " + what);
    }
    FaceRun& run() {
        if (!m_runCurrent && (runs.empty() || runs.back().object != m_object || runs.back().material != m_material))
            runs.push_back({m_object, m_material, {}});
        m_runCurrent = true;
        return runs.back();
    }
    int index(std::string_view word, size_t count, const char* what) const {
        if (word.empty()) return -1;
        long i = 0;
        if (!parseNumber(word, i) || i == 0) fail(std::string("bad ") + what + " index '" + std::string(word) + "'");
        const long resolved = i > 0 ? i - 1 : static_cast<long>(count) + i;
        if (resolved < 0 || resolved >= static_cast<long>(count))
            fail(std::string(what) + " index " + std::string(word) + " is out of range (" + std::to_string(count) +
                 " defined so far)");
        return static_cast<int>(resolved);
    }
    void line(std::string_view text);
    void vertexLine(std::string_view key, Words& words);
    void faceLine(Words& words);
    void useMaterial(const std::string& name);

    const std::string& m_path;
    Character& m_ch;
    std::map<std::string, int> m_materialByName;
    std::string m_object = "mesh";
    int m_material = -1, m_lineNo = 0;
    bool m_runCurrent = false;  // no o, g or usemtl line since runs.back() was last asked for
    std::vector<Corner> m_polygon;
};

void ObjParser::vertexLine(std::string_view key, Words& words) {
    double a[3] = {0, 0, 0};
    const int need = key == "vt" ? 2 : 3;
    for (int k = 0; k < need; ++k) {
        std::string_view word;
        if (!words.next(word)) {
            if (key == "vt" && k == 1) break;  // 1D texture coordinate
            fail("'" + std::string(key) + "' needs " + std::to_string(need) + " numbers");
        }
        if (!parseNumber(word, a[k])) fail("'" + std::string(word) + "' is not a number");
    }
    if (key == "v") {
        const Eigen::Vector3d p(a[0], a[1], a[2]);
        if (!p.allFinite())
            throw InputError(m_path, "vertex " + std::to_string(positions.size()) + " (line " + std::to_string(m_lineNo) +
                                         ") has a non-finite (NaN or infinite) coordinate");
        positions.push_back(p);
    } else if (key == "vn") {
        normals.emplace_back(a[0], a[1], a[2]);
    } else {
        uvs.emplace_back(a[0], a[1]);
    }
}

void ObjParser::faceLine(Words& words) {
    std::vector<Corner>& poly = m_polygon;
    poly.clear();
    std::string_view word;
    while (words.next(word)) {
        Corner c;
        const auto s1 = word.find('/');
        c.v = index(word.substr(0, s1), positions.size(), "vertex");
        if (s1 != std::string_view::npos) {
            const auto s2 = word.find('/', s1 + 1);
            c.t = index(word.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1), uvs.size(),
                        "texture");
            if (s2 != std::string_view::npos) c.n = index(word.substr(s2 + 1), normals.size(), "normal");
        }
        if (c.v < 0) fail("face corner '" + std::string(word) + "' has no vertex");
        poly.push_back(c);
    }
    if (poly.size() < 3) {
        ++pointsOrLines;
        return;
    }
    FaceRun& r = run();
    for (size_t k = 1; k + 1 < poly.size(); ++k) r.triangles.push_back({poly[0], poly[k], poly[k + 1]});
}

void ObjParser::useMaterial(const std::string& name) {
    auto it = m_materialByName.find(name);
    if (it == m_materialByName.end()) {
        Material m;
        m.name = name;
        it = m_materialByName.emplace(name, static_cast<int>(m_ch.materials.size())).first;
        m_ch.materials.push_back(m);
    }
    m_material = it->second;
    m_runCurrent = false;
}

void ObjParser::line(std::string_view text) {
    ++m_lineNo;
    if (const auto hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    Words words(text);
    std::string_view key;
    if (!words.next(key)) return;
    if (key == "v" || key == "vn" || key == "vt") {
        vertexLine(key, words);
    } else if (key == "f") {
        faceLine(words);
    } else if (key == "p" || key == "l") {
        ++pointsOrLines;
    } else if (key == "o" || key == "g") {  // objects and groups: one mesh each (a group of its own file's parts)
        std::string object(words.rest());
        if (object.empty()) object = "mesh";
        m_object = std::move(object);
        m_runCurrent = false;
    } else if (key == "usemtl") {
        useMaterial(std::string(words.rest()));
    } else if (key == "mtllib") {
        const std::string lib(words.rest());
        readMtl(std::filesystem::path(m_path).parent_path() / lib, m_ch, m_materialByName);
    }  // s, vp, ...: no geometry of ours
}

void ObjParser::parse(std::istream& in) {
    // Blocks of 4 MiB, not one string per line through a stream per line (a 250 MB file took 6 s); a line
    // that runs over a block's end is carried into the next.
    std::vector<char> block(std::size_t(4) << 20);
    std::string carry;
    while (in.read(block.data(), static_cast<std::streamsize>(block.size())) || in.gcount() > 0) {
        const std::string_view chunk(block.data(), static_cast<size_t>(in.gcount()));
        size_t start = 0;
        for (size_t end; (end = chunk.find('\n', start)) != std::string_view::npos; start = end + 1) {
            if (carry.empty()) {
                line(chunk.substr(start, end - start));
            } else {
                carry.append(chunk.substr(start, end - start));
                line(carry);
                carry.clear();
            }
        }
        carry.append(chunk.substr(start));
    }
    if (!carry.empty()) line(carry);
}

/// One run as a mesh: in direct mode (one index for v, vt and vn) the file's vertices as they are, else a
/// vertex per distinct (v, vt, vn) corner.
Mesh meshOfRun(const FaceRun& r, const ObjParser& obj, bool direct) {
    const auto& positions = obj.positions;
    const auto& normals = obj.normals;
    const auto& uvs = obj.uvs;
    Mesh m;
    m.name = r.object;
    m.material = r.material;
    std::vector<Corner> verts;
    std::map<std::tuple<int, int, int>, int> idOf;
    m.F.resize(static_cast<Eigen::Index>(r.triangles.size()), 3);
    bool hasT = true, hasN = true;
    if (direct)
        for (int v = 0; v < static_cast<int>(positions.size()); ++v)
            verts.push_back({v, v < static_cast<int>(uvs.size()) ? v : -1, v < static_cast<int>(normals.size()) ? v : -1});
    for (size_t f = 0; f < r.triangles.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const Corner& c = r.triangles[f][k];
            hasT = hasT && c.t >= 0;
            hasN = hasN && c.n >= 0;
            if (direct) {
                m.F(f, k) = c.v;
                continue;
            }
            auto [it, inserted] = idOf.emplace(std::make_tuple(c.v, c.t, c.n), static_cast<int>(verts.size()));
            if (inserted) verts.push_back(c);
            m.F(f, k) = it->second;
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
    return m;
}

}  // namespace

Character readObj(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot be opened for reading");
    Character ch;
    ch.sourcePath = path;
    ObjParser obj(path, ch);
    obj.parse(in);
    if (obj.runs.empty()) {
        if (obj.pointsOrLines > 0) throw InputError(path, "contains only points or lines, not a triangle mesh");
        throw InputError(path, obj.positions.empty() ? "contains no geometry" : "has no faces (only vertices)");
    }
    if (obj.pointsOrLines) ch.warnings.push_back(std::to_string(obj.pointsOrLines) + " point/line primitives dropped");

    // Direct mode: one mesh whose corners all use one index for v, vt and vn.
    bool direct = obj.runs.size() == 1;
    for (const auto& r : obj.runs)
        for (const auto& tri : r.triangles)
            for (const Corner& c : tri)
                direct = direct && (c.t < 0 || c.t == c.v) && (c.n < 0 || c.n == c.v);
    for (const FaceRun& r : obj.runs) ch.meshes.push_back(meshOfRun(r, obj, direct));
    return ch;
}

}  // namespace rt::detail
