// rt::Character → file. glTF, Collada and FBX go through RigTransfer's own writers (exact vertex order,
// every joint in the skin, one clip per animation); OBJ (static) through Assimp's exporter into memory, then checked writes.
#include <assimp/Exporter.hpp>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <sys/types.h>
#include <unistd.h>

#include "core/error.h"
#include "core/io/assimp_convert.h"
#include "core/io/character_io.h"
#include "core/io/collada_writer.h"
#include "core/io/fbx_writer.h"
#include "core/io/gltf_writer.h"

namespace rt {

using detail::toAssimp;

namespace {

/// A static aiScene (meshes + materials, no rig) for Assimp's OBJ exporter.
std::unique_ptr<aiScene> buildStaticScene(const Character& ch, const std::string& outputDir) {
    auto scene = std::make_unique<aiScene>();
    const unsigned materialCount = std::max<unsigned>(1, static_cast<unsigned>(ch.materials.size()));
    scene->mNumMaterials = materialCount;
    scene->mMaterials = new aiMaterial*[materialCount];
    for (unsigned i = 0; i < materialCount; ++i) {
        auto* mat = new aiMaterial();
        const Material src = i < ch.materials.size() ? ch.materials[i] : Material{"default", {}, Eigen::Vector4d::Ones()};
        aiString name(src.name.empty() ? "material" + std::to_string(i) : src.name);
        mat->AddProperty(&name, AI_MATKEY_NAME);
        aiColor4D color(static_cast<ai_real>(src.baseColor[0]), static_cast<ai_real>(src.baseColor[1]),
                        static_cast<ai_real>(src.baseColor[2]), static_cast<ai_real>(src.baseColor[3]));
        mat->AddProperty(&color, 1, AI_MATKEY_COLOR_DIFFUSE);
        const std::string uri = detail::textureUriFor(ch, src.baseColorTexture, outputDir);
        if (!uri.empty()) {
            aiString tex(uri);
            mat->AddProperty(&tex, AI_MATKEY_TEXTURE(aiTextureType_DIFFUSE, 0));
        }
        scene->mMaterials[i] = mat;
    }
    scene->mNumMeshes = static_cast<unsigned>(ch.meshes.size());
    scene->mMeshes = new aiMesh*[scene->mNumMeshes];
    auto* root = new aiNode("RigTransfer");
    root->mNumChildren = scene->mNumMeshes;
    root->mChildren = new aiNode*[root->mNumChildren];
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
        const Mesh& src = ch.meshes[i];
        auto* m = new aiMesh();
        m->mName = src.name;
        m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
        m->mMaterialIndex = src.material >= 0 && src.material < static_cast<int>(materialCount) ? src.material : 0;
        m->mNumVertices = static_cast<unsigned>(src.vertexCount());
        m->mVertices = new aiVector3D[m->mNumVertices];
        for (unsigned v = 0; v < m->mNumVertices; ++v) m->mVertices[v] = toAssimp(Eigen::Vector3d(src.V.row(v).transpose()));
        if (src.N.rows() == src.V.rows()) {
            m->mNormals = new aiVector3D[m->mNumVertices];
            for (unsigned v = 0; v < m->mNumVertices; ++v) m->mNormals[v] = toAssimp(Eigen::Vector3d(src.N.row(v).transpose()));
        }
        if (src.UV.rows() == src.V.rows()) {
            m->mTextureCoords[0] = new aiVector3D[m->mNumVertices];
            m->mNumUVComponents[0] = 2;
            for (unsigned v = 0; v < m->mNumVertices; ++v)
                m->mTextureCoords[0][v] = aiVector3D(static_cast<ai_real>(src.UV(v, 0)), static_cast<ai_real>(src.UV(v, 1)), 0);
        }
        m->mNumFaces = static_cast<unsigned>(src.faceCount());
        m->mFaces = new aiFace[m->mNumFaces];
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            m->mFaces[f].mNumIndices = 3;
            m->mFaces[f].mIndices = new unsigned[3];
            for (int k = 0; k < 3; ++k) m->mFaces[f].mIndices[k] = static_cast<unsigned>(src.F(f, k));
        }
        scene->mMeshes[i] = m;
        auto* node = new aiNode(src.name.empty() ? "mesh" + std::to_string(i) : src.name);
        node->mParent = root;
        node->mNumMeshes = 1;
        node->mMeshes = new unsigned[1]{i};
        root->mChildren[i] = node;
    }
    scene->mRootNode = root;
    return scene;
}

/// Assimp's exporters write through an IOSystem whose default ignores failed writes (a full disk gave a
/// cut `.obj`, an empty `.mtl` and success). This one collects every file in memory; writeChecked then
/// writes them and reports the failure.
class MemoryIOSystem : public Assimp::IOSystem {
public:
    explicit MemoryIOSystem(std::map<std::string, std::string>& files) : m_files(files) {}
    bool Exists(const char* file) const override { return m_files.count(file) > 0; }
    char getOsSeparator() const override { return '/'; }
    Assimp::IOStream* Open(const char* file, const char* mode) override {
        if (!mode || (mode[0] != 'w' && mode[0] != 'a')) return nullptr;  // an exporter only writes
        return new Stream(m_files[file]);
    }
    void Close(Assimp::IOStream* stream) override { delete stream; }

private:
    class Stream : public Assimp::IOStream {
    public:
        explicit Stream(std::string& bytes) : m_bytes(bytes) { m_bytes.clear(); }
        size_t Read(void*, size_t, size_t) override { return 0; }
        size_t Write(const void* data, size_t size, size_t count) override {
            m_bytes.append(static_cast<const char*>(data), size * count);
            return count;
        }
        aiReturn Seek(size_t, aiOrigin) override { return aiReturn_FAILURE; }
        size_t Tell() const override { return m_bytes.size(); }
        size_t FileSize() const override { return m_bytes.size(); }
        void Flush() override {}

    private:
        std::string& m_bytes;
    };
    std::map<std::string, std::string>& m_files;
};

/// Writes `bytes` to `file` (in the staging folder); a short write, a failed flush or close (full disk,
/// file size limit) throws naming `path`, the file the user asked for.
void writeChecked(const std::filesystem::path& file, const std::string& bytes, const std::string& path) {
    std::FILE* out = std::fopen(file.c_str(), "wb");
    if (!out) throw InputError(path, std::string("cannot be opened for writing: ") + std::strerror(errno));
    errno = 0;
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size() && std::fflush(out) == 0;
    const int writeErrno = errno;
    const bool closed = std::fclose(out) == 0;
    if (!written || !closed)
        throw InputError(path, "write failed (disk full?) while writing " + file.filename().string() + ": " +
                                   std::strerror(written ? errno : writeErrno));
}

/// The static `.obj` (and its `.mtl`) through Assimp's exporter into memory, then written into `staged`'s folder.
void writeObj(const Character& character, const std::filesystem::path& staged, const std::string& outputDir,
              const std::string& path) {
    std::unique_ptr<aiScene> scene = buildStaticScene(character, outputDir);
    std::map<std::string, std::string> files;
    Assimp::Exporter exporter;
    exporter.SetIOHandler(new MemoryIOSystem(files));  // the exporter owns it
    if (exporter.Export(scene.get(), "obj", staged.string()) != aiReturn_SUCCESS)
        throw InputError(path, std::string("export failed: ") + exporter.GetErrorString());
    if (!files.count(staged.string())) throw InputError(path, "export failed: the OBJ exporter wrote nothing");
    for (const auto& [file, bytes] : files) {
        const std::filesystem::path f(file);
        if (f.parent_path() != staged.parent_path()) throw InputError(path, "export failed: unexpected file " + file);
        writeChecked(f, bytes, path);
    }
}

}  // namespace

void saveCharacter(const Character& character, const std::string& path, const ExportOptions& options) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    std::string ext = target.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".glb" && ext != ".gltf" && ext != ".dae" && ext != ".fbx" && ext != ".obj")
        throw InputError(path, "unsupported export format '" + ext + "' (use .glb, .gltf, .dae, .fbx or .obj)");
    if (character.meshes.empty()) throw InputError(path, "nothing to export: the character has no meshes");

    std::error_code ec;
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) throw InputError(path, "folder '" + dir.string() + "' does not exist");
    // Export into a private folder beside the target, then rename every file into place, so a failed
    // or interrupted export never leaves a half-written file under the final name.
    // Named .rt-export-PID-RANDOM: a later export into the folder removes those whose process is gone.
    removeStaleStagingFolders(dir.string());
    std::random_device rd;
    const fs::path staging = dir / (std::string(kStagingPrefix) + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    if (!fs::create_directory(staging, ec)) throw InputError(path, "cannot write to folder '" + dir.string() + "'");
    const fs::path staged = staging / target.filename();
    try {
        if (ext == ".glb" || ext == ".gltf") {
            detail::writeGltf(character, staged.string(), dir.string(), ext == ".glb", options);
        } else if (ext == ".dae") {
            detail::writeCollada(character, staged.string(), dir.string(), options);
        } else if (ext == ".fbx") {
            detail::writeFbx(character, staged.string(), dir.string(), options);
        } else {
            writeObj(character, staged, dir.string(), path);
        }
        for (const auto& entry : fs::directory_iterator(staging)) {
            fs::rename(entry.path(), dir / entry.path().filename(), ec);
            if (ec) throw InputError(path, "cannot move the exported file into place: " + ec.message());
        }
    } catch (const InputError& e) {
        fs::remove_all(staging, ec);
        // A writer names the file it wrote (the staged copy): name the file the user asked for instead.
        const std::string stagedPrefix = staging.string() + "/";
        if (e.path().rfind(stagedPrefix, 0) == 0)
            throw InputError((dir / e.path().substr(stagedPrefix.size())).string(), e.problem());
        throw;
    } catch (const fs::filesystem_error& e) {
        fs::remove_all(staging, ec);
        throw InputError(path, std::string("cannot write: ") + e.code().message());
    } catch (...) {
        fs::remove_all(staging, ec);
        throw;
    }
    fs::remove_all(staging, ec);
}

int removeStaleStagingFolders(const std::string& folder) {
    namespace fs = std::filesystem;
    std::error_code ec;
    int removed = 0;
    std::vector<fs::path> stale;
    for (fs::directory_iterator it(folder, ec), last; !ec && it != last; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(kStagingPrefix, 0) != 0 || !it->is_directory(ec)) continue;
        const std::string rest = name.substr(std::string(kStagingPrefix).size());
        const size_t dash = rest.find('-');
        if (dash == std::string::npos) {
            // Named before the PID was part of the name: stale once it is an hour old.
            const auto age = fs::file_time_type::clock::now() - fs::last_write_time(it->path(), ec);
            if (!ec && age > std::chrono::hours(1)) stale.push_back(it->path());
            continue;
        }
        char* end = nullptr;
        const long pid = std::strtol(rest.c_str(), &end, 10);
        if (end != rest.c_str() + dash || pid <= 0) continue;
        // kill(pid, 0) fails with ESRCH when no such process exists (EPERM: it exists, another user's).
        if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(it->path());
    }
    for (const auto& p : stale) {
        fs::remove_all(p, ec);
        removed += !ec;
    }
    return removed;
}

}  // namespace rt
