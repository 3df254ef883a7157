// Assimp → rt::Character. Everything is brought into character space (the scene root's frame):
// mesh vertices are transformed by their node's global transform, joint bind matrices come from the
// bones' offset matrices (globalBind = meshNodeGlobal × offset⁻¹), so bind-pose skinning reproduces
// the rest positions exactly.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/io/assimp_convert.h"
#include "core/io/character_io.h"
#include "core/io/iqm_reader.h"
#include "core/io/obj_reader.h"
#include "core/io/scene_repairs.h"

namespace rt {

using detail::checkSceneIntegrity;
using detail::cleanValidationMessage;
using detail::dropEmptyMeshes;
using detail::droppedRigMessage;
using detail::linkParents;
using detail::toEigen;
using detail::useColladaNames;

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

std::string cleanAssimpMessage(std::string msg) {
    while (!msg.empty() && std::isspace(static_cast<unsigned char>(msg.back()))) msg.pop_back();
    if (msg.empty()) return "the file could not be parsed (corrupt or empty content)";
    if (msg.find("mNumFaces") != std::string::npos) return "a mesh has no faces (" + msg + ")";
    if (msg.find("No suitable reader") != std::string::npos)
        return "content is corrupt, truncated or not of the format its extension says (" + msg + ")";
    if (msg.find("Unable to open file") != std::string::npos) return "cannot be opened (" + msg + ")";
    return "corrupt or unsupported content: " + msg;
}

std::string seconds(double t) {
    std::ostringstream s;
    s << t << " s";
    return s.str();
}

struct NodeInfo {
    Eigen::Matrix4d global;
    const aiNode* parent = nullptr;
};

void collectNodes(const aiNode* node, const Eigen::Matrix4d& parentGlobal, std::map<const aiNode*, NodeInfo>& out) {
    NodeInfo info;
    info.global = parentGlobal * toEigen(node->mTransformation);
    info.parent = node->mParent;
    out[node] = info;
    for (unsigned i = 0; i < node->mNumChildren; ++i) collectNodes(node->mChildren[i], info.global, out);
}

bool isAncestorOrSelf(const aiNode* a, const aiNode* n) {
    for (; n; n = n->mParent)
        if (n == a) return true;
    return false;
}

bool subtreeHasMeshes(const aiNode* node, const aiNode* except) {
    if (node == except) return false;
    if (node->mNumMeshes > 0) return true;
    for (unsigned i = 0; i < node->mNumChildren; ++i)
        if (subtreeHasMeshes(node->mChildren[i], except)) return true;
    return false;
}

class SceneConverter {
public:
    SceneConverter(const std::string& path, const aiScene* scene, const ImportOptions& options)
        : m_path(path), m_scene(scene), m_options(options) {}

    Character convert() {
        m_character.sourcePath = m_path;
        readMetadata();
        collectNodes(m_scene->mRootNode, m_axisFix, m_nodes);
        readMaterials();
        findBones();
        buildSkeleton();
        addOrphanJoints();
        readMeshes(m_scene->mRootNode);
        if (m_character.meshes.empty()) {
            if (m_pointOrLineMeshes > 0)
                throw InputError(m_path, "contains only points or lines, not a triangle mesh");
            throw InputError(m_path, "contains no triangle meshes");
        }
        dropUnusedMaterials();
        readAnimations();
        return std::move(m_character);
    }

private:
    void readMetadata() {
        m_axisFix.setIdentity();
        const aiMetadata* meta = m_scene->mMetaData;
        if (!meta) return;
        int up = 1, upSign = 1;
        double unit = 0;
        float unitF = 0;
        int32_t tmp = 0;
        if (meta->Get("UpAxis", tmp)) up = tmp;
        if (meta->Get("UpAxisSign", tmp)) upSign = tmp;
        if (meta->Get("UnitScaleFactor", unit) || (meta->Get("UnitScaleFactor", unitF) && (unit = unitF) != 0))
            m_character.unitScale = unit * 0.01;  // FBX: centimetres per unit
        if (up == 2) {
            m_character.upAxis = 'Z';
            if (m_options.convertToYUp) {
                // (x, y, z) → (x, z, -y): Z-up right-handed to Y-up right-handed.
                Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
                r.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, upSign, 0, -upSign, 0;
                m_axisFix = r;
            }
        } else if (up == 0) {
            m_character.upAxis = 'X';
        }
    }

    void readMaterials() {
        for (unsigned i = 0; i < m_scene->mNumMaterials; ++i) {
            const aiMaterial* mat = m_scene->mMaterials[i];
            Material m;
            aiString name;
            if (mat->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) m.name = name.C_Str();
            aiString tex;
            if (mat->GetTexture(aiTextureType_BASE_COLOR, 0, &tex) == AI_SUCCESS ||
                mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS)
                m.baseColorTexture = tex.C_Str();
            aiColor4D c;
            if (mat->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || mat->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
                m.baseColor = Eigen::Vector4d(c.r, c.g, c.b, c.a);
            m_character.materials.push_back(m);
        }
    }

    /// Materials no mesh uses go (Assimp's glTF reader appends a "DefaultMaterial" to every scene, which
    /// then came back in every export as an unused material).
    void dropUnusedMaterials() {
        std::vector<int> newIndex(m_character.materials.size(), -1);
        for (const Mesh& m : m_character.meshes)
            if (m.material >= 0) newIndex[m.material] = 0;
        std::vector<Material> kept;
        for (size_t i = 0; i < newIndex.size(); ++i)
            if (newIndex[i] == 0) {
                newIndex[i] = static_cast<int>(kept.size());
                kept.push_back(m_character.materials[i]);
            }
        for (Mesh& m : m_character.meshes)
            if (m.material >= 0) m.material = newIndex[m.material];
        m_character.materials = std::move(kept);
    }

    /// Every node some mesh is skinned to, with the mesh node and offset it was first seen with.
    void findBones() {
        std::map<unsigned, const aiNode*> meshNode;
        std::vector<const aiNode*> stack{m_scene->mRootNode};
        while (!stack.empty()) {
            const aiNode* n = stack.back();
            stack.pop_back();
            for (unsigned i = 0; i < n->mNumMeshes; ++i) meshNode.emplace(n->mMeshes[i], n);
            for (unsigned i = 0; i < n->mNumChildren; ++i) stack.push_back(n->mChildren[i]);
        }
        for (unsigned mi = 0; mi < m_scene->mNumMeshes; ++mi) {
            const aiMesh* mesh = m_scene->mMeshes[mi];
            auto it = meshNode.find(mi);
            const Eigen::Matrix4d nodeGlobal = it != meshNode.end() ? m_nodes[it->second].global : m_axisFix;
            for (unsigned b = 0; b < mesh->mNumBones; ++b) {
                const aiBone* bone = mesh->mBones[b];
                for (unsigned w = 0; w < bone->mNumWeights; ++w)
                    if (bone->mWeights[w].mVertexId >= mesh->mNumVertices)
                        throw InputError(m_path, "joint '" + std::string(bone->mName.C_Str()) +
                                                     "' has a weight on vertex " +
                                                     std::to_string(bone->mWeights[w].mVertexId) + " of mesh '" +
                                                     mesh->mName.C_Str() + "', which does not exist");
                const Eigen::Matrix4d bind = nodeGlobal * toEigen(bone->mOffsetMatrix).inverse();
                if (!bind.allFinite())
                    throw InputError(m_path, "joint '" + std::string(bone->mName.C_Str()) +
                                                 "' has a singular or non-finite bind (offset) matrix");
                const aiNode* node = m_scene->mRootNode->FindNode(bone->mName);
                if (!node) {
                    // A skin joint the hierarchy lacks (Assimp's anim_test.x): added under the root joint.
                    const std::string name = bone->mName.C_Str();
                    if (std::none_of(m_orphans.begin(), m_orphans.end(),
                                     [&](const auto& o) { return o.first == name; }))
                        m_orphans.emplace_back(name, bind);
                    continue;
                }
                if (!m_boneBind.count(node)) m_boneBind[node] = bind;
            }
        }
    }

    bool hasBoneInSubtree(const aiNode* node) {
        auto it = m_boneSubtree.find(node);
        if (it != m_boneSubtree.end()) return it->second;
        bool has = m_boneBind.count(node) > 0;
        for (unsigned i = 0; i < node->mNumChildren; ++i) has = hasBoneInSubtree(node->mChildren[i]) || has;
        m_boneSubtree[node] = has;
        return has;
    }

    void buildSkeleton() {
        if (m_boneBind.empty()) return;
        // Lowest common ancestor of all bones.
        const aiNode* lca = m_boneBind.begin()->first;
        for (const auto& [node, bind] : m_boneBind)
            while (!isAncestorOrSelf(lca, node)) lca = lca->mParent;
        // Climb over mesh-free ancestors (unweighted root joints such as a horse's "root"), but stop
        // below the scene's top level: a top-level non-bone node is the armature object, not a joint.
        while (lca->mParent && lca->mParent != m_scene->mRootNode && lca->mParent->mParent != m_scene->mRootNode &&
               lca->mParent->mParent && !subtreeHasMeshes(lca->mParent, lca))
            lca = lca->mParent;
        if (lca->mParent && lca->mParent->mParent == m_scene->mRootNode && !m_boneBind.count(lca->mParent) &&
            onlyJointsAndMeshNodes(lca->mParent))
            lca = lca->mParent;  // the armature object: all of its children are root joints
        if (lca->mParent == m_scene->mRootNode && !m_boneBind.count(lca) && lca->mNumChildren > 0 &&
            onlyJointsAndMeshNodes(lca)) {
            // The LCA is the armature object itself: its children are the root joints.
            Skeleton& sk = m_character.skeleton;
            hasBoneInSubtree(m_scene->mRootNode);
            sk.rootParent = m_nodes[lca].global;
            for (unsigned i = 0; i < lca->mNumChildren; ++i) addJoints(lca->mChildren[i], -1);
            sk.updateLocalsFromGlobals();
            return;
        }
        hasBoneInSubtree(m_scene->mRootNode);
        Skeleton& sk = m_character.skeleton;
        if (lca == m_scene->mRootNode && !m_boneBind.count(lca)) {
            sk.rootParent = m_nodes[lca].global;
            for (unsigned i = 0; i < lca->mNumChildren; ++i) addJoints(lca->mChildren[i], -1);
        } else {
            sk.rootParent = lca->mParent ? m_nodes[lca->mParent].global : m_axisFix;
            addJoints(lca, -1);
        }
        sk.updateLocalsFromGlobals();
    }

    /// Skin joints missing from the node hierarchy become children of the first root joint (or roots),
    /// at the bind their offset matrix gives; reported as a repair.
    void addOrphanJoints() {
        if (m_orphans.empty()) return;
        Skeleton& sk = m_character.skeleton;
        if (sk.isEmpty()) sk.rootParent = m_axisFix;
        const int root = sk.isEmpty() ? -1 : 0;
        std::string names;
        for (const auto& [name, bind] : m_orphans) {
            Joint j;
            j.name = name;
            j.parent = root;
            j.globalBind = bind;
            sk.joints.push_back(j);
            names += (names.empty() ? "'" : ", '") + name + "'";
        }
        sk.updateLocalsFromGlobals();
        m_character.warnings.push_back(
            "repaired: " + std::to_string(m_orphans.size()) + " skin joint(s) missing from the node hierarchy (" +
            names + ") added under " +
            (root >= 0 ? "the root joint '" + sk.joints[root].name + "'" : std::string("the root")));
    }

    /// True when each child of `node` is either mesh-free (joints) or a mesh node without bones below it:
    /// an armature object, which Blender's Collada export also makes the parent of the skinned meshes.
    bool onlyJointsAndMeshNodes(const aiNode* node) {
        for (unsigned i = 0; i < node->mNumChildren; ++i) {
            const aiNode* c = node->mChildren[i];
            if (subtreeHasMeshes(c, nullptr) && (hasBoneInSubtree(c) || m_boneBind.count(c))) return false;
        }
        return true;
    }

    void addJoints(const aiNode* node, int parent) {
        const bool isBone = m_boneBind.count(node) > 0;
        if (!isBone && !hasBoneInSubtree(node) && node->mNumMeshes > 0) return;  // a mesh node, not a joint
        Skeleton& sk = m_character.skeleton;
        Joint j;
        j.name = node->mName.C_Str();
        j.parent = parent;
        if (isBone) {
            j.globalBind = m_boneBind[node];
        } else {
            const Eigen::Matrix4d parentGlobal = parent >= 0 ? sk.joints[parent].globalBind : sk.rootParent;
            j.globalBind = parentGlobal * toEigen(node->mTransformation);
        }
        if (sk.find(j.name) >= 0) m_character.warnings.push_back("duplicate joint name '" + j.name + "'");
        const int index = sk.jointCount();
        sk.joints.push_back(j);
        for (unsigned i = 0; i < node->mNumChildren; ++i) addJoints(node->mChildren[i], index);
    }

    void readMeshes(const aiNode* node) {
        for (unsigned i = 0; i < node->mNumMeshes; ++i) readMesh(m_scene->mMeshes[node->mMeshes[i]], node);
        for (unsigned i = 0; i < node->mNumChildren; ++i) readMeshes(node->mChildren[i]);
    }

    void readMesh(const aiMesh* src, const aiNode* node) {
        const std::string name = src->mName.length ? src->mName.C_Str() : "mesh" + std::to_string(m_character.meshes.size());
        if (!(src->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON))) {
            ++m_pointOrLineMeshes;
            m_character.warnings.push_back("mesh '" + name + "' has only points or lines and was skipped");
            return;
        }
        if (src->mNumVertices == 0) throw InputError(m_path, "mesh '" + name + "' has no vertices");
        const Eigen::Matrix4d G = m_nodes[node].global;
        const Eigen::Matrix3d normalMatrix = G.block<3, 3>(0, 0).inverse().transpose();
        Mesh m;
        m.name = name;
        m.material = static_cast<int>(src->mMaterialIndex) < static_cast<int>(m_character.materials.size())
                         ? static_cast<int>(src->mMaterialIndex)
                         : -1;
        m.V.resize(src->mNumVertices, 3);
        for (unsigned v = 0; v < src->mNumVertices; ++v) {
            const Eigen::Vector3d p = toEigen(src->mVertices[v]);
            if (!p.allFinite())
                throw InputError(m_path, "mesh '" + name + "' vertex " + std::to_string(v) +
                                             " has a non-finite (NaN or infinite) coordinate");
            m.V.row(v) = (G.block<3, 3>(0, 0) * p + G.block<3, 1>(0, 3)).transpose();
        }
        if (src->HasNormals()) {
            m.N.resize(src->mNumVertices, 3);
            for (unsigned v = 0; v < src->mNumVertices; ++v) {
                Eigen::Vector3d n = normalMatrix * toEigen(src->mNormals[v]);
                if (!n.allFinite()) n.setZero();
                if (n.norm() > 0) n.normalize();
                m.N.row(v) = n.transpose();
            }
        }
        if (src->HasTextureCoords(0)) {
            m.UV.resize(src->mNumVertices, 2);
            for (unsigned v = 0; v < src->mNumVertices; ++v)
                m.UV.row(v) << src->mTextureCoords[0][v].x, src->mTextureCoords[0][v].y;
        }
        std::vector<Eigen::Vector3i> tris;
        int skipped = 0;
        for (unsigned f = 0; f < src->mNumFaces; ++f) {
            const aiFace& face = src->mFaces[f];
            if (face.mNumIndices < 3) {
                ++skipped;
                continue;
            }
            for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)  // fan, for polygons left by the importer
                tris.emplace_back(face.mIndices[0], face.mIndices[k], face.mIndices[k + 1]);
        }
        if (skipped) m_character.warnings.push_back("mesh '" + name + "': " + std::to_string(skipped) + " point/line primitives dropped");
        if (tris.empty()) throw InputError(m_path, "mesh '" + name + "' has no faces");
        m.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
        for (size_t f = 0; f < tris.size(); ++f) m.F.row(f) = tris[f].transpose();

        if (src->mNumBones > 0 && !m_character.skeleton.isEmpty()) {
            m.skin.weights.assign(src->mNumVertices, {});
            for (unsigned b = 0; b < src->mNumBones; ++b) {
                const aiBone* bone = src->mBones[b];
                const int joint = m_character.skeleton.find(bone->mName.C_Str());
                if (joint < 0)
                    throw InputError(m_path, "mesh '" + name + "' is skinned to joint '" + bone->mName.C_Str() +
                                                 "', which is not part of the skeleton");
                for (unsigned w = 0; w < bone->mNumWeights; ++w) {
                    const aiVertexWeight& vw = bone->mWeights[w];
                    if (!(vw.mWeight > 0)) continue;  // also drops NaN
                    m.skin.weights[vw.mVertexId].push_back({joint, vw.mWeight});
                }
            }
            int unweighted = 0;
            for (const auto& list : m.skin.weights) unweighted += list.empty();
            if (unweighted)
                m_character.warnings.push_back("mesh '" + name + "': " + std::to_string(unweighted) +
                                               " vertices have no joint weights (they stay in place when animated)");
            m.skin.limitInfluences(m_options.maxInfluences);
        }
        m_character.meshes.push_back(std::move(m));
    }

    /// The channel's keys in seconds, in time order (a file read without validation may have them out of
    /// order); non-finite times or values are refused.
    void readKeys(const aiNodeAnim* ch, double tps, const std::string& clip, JointTrack& t) const {
        for (unsigned k = 0; k < ch->mNumPositionKeys; ++k)
            t.translation.push_back({ch->mPositionKeys[k].mTime / tps, toEigen(ch->mPositionKeys[k].mValue)});
        for (unsigned k = 0; k < ch->mNumRotationKeys; ++k)
            t.rotation.push_back({ch->mRotationKeys[k].mTime / tps, toEigen(ch->mRotationKeys[k].mValue).normalized()});
        for (unsigned k = 0; k < ch->mNumScalingKeys; ++k)
            t.scale.push_back({ch->mScalingKeys[k].mTime / tps, toEigen(ch->mScalingKeys[k].mValue)});
        auto finite = [](const auto& keys, auto valueFinite) {
            return std::all_of(keys.begin(), keys.end(),
                               [&](const auto& k) { return std::isfinite(k.time) && valueFinite(k.value); });
        };
        auto vectorFinite = [](const Eigen::Vector3d& v) { return v.allFinite(); };
        if (!finite(t.translation, vectorFinite) || !finite(t.scale, vectorFinite) ||
            !finite(t.rotation, [](const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }))
            throw InputError(m_path, "animation '" + clip + "' has a non-finite key");
        auto byTime = [](const auto& a, const auto& b) { return a.time < b.time; };
        std::stable_sort(t.translation.begin(), t.translation.end(), byTime);
        std::stable_sort(t.rotation.begin(), t.rotation.end(), byTime);
        std::stable_sort(t.scale.begin(), t.scale.end(), byTime);
    }

    void readAnimations() {
        std::set<std::string> warned;
        for (unsigned a = 0; a < m_scene->mNumAnimations; ++a) {
            const aiAnimation* src = m_scene->mAnimations[a];
            Animation anim;
            anim.name = src->mName.length ? src->mName.C_Str() : "clip" + std::to_string(a);
            anim.ticksPerSecond = src->mTicksPerSecond > 0 ? src->mTicksPerSecond : 25.0;
            const double tps = anim.ticksPerSecond;
            anim.duration = src->mDuration / tps;
            for (unsigned c = 0; c < src->mNumChannels; ++c) {
                const aiNodeAnim* ch = src->mChannels[c];
                JointTrack t;
                t.joint = m_character.skeleton.find(ch->mNodeName.C_Str());
                if (t.joint < 0) {
                    if (warned.insert(ch->mNodeName.C_Str()).second)
                        m_character.warnings.push_back("animation of node '" + std::string(ch->mNodeName.C_Str()) +
                                                       "', which is not a joint, was ignored");
                    continue;
                }
                readKeys(ch, tps, anim.name, t);
                anim.tracks.push_back(std::move(t));
            }
            double last = 0;
            for (const auto& t : anim.tracks) {
                if (!t.translation.empty()) last = std::max(last, t.translation.back().time);
                if (!t.rotation.empty()) last = std::max(last, t.rotation.back().time);
                if (!t.scale.empty()) last = std::max(last, t.scale.back().time);
            }
            if (!(anim.duration > 0)) {
                anim.duration = last;
            } else if (last > anim.duration * (1 + 1e-6)) {
                // Minetest's .b3d players: keys one frame past the clip's declared end.
                m_character.warnings.push_back("repaired: clip '" + anim.name + "' has keys up to " + seconds(last) +
                                               ", past its declared end at " + seconds(anim.duration) +
                                               "; the clip was extended to its last key");
                anim.duration = last;
            }
            m_character.animations.push_back(std::move(anim));
        }
        // Assimp's Collada reader names clips "<first animation>_<clip>": give them back their names.
        auto& clips = m_character.animations;
        if (!clips.empty() && lowerExtension(m_path) == ".dae") {
            const std::string& n0 = clips[0].name;
            const size_t half = n0.size() / 2;
            if (n0.size() % 2 == 1 && n0[half] == '_' && n0.compare(0, half, n0, half + 1, half) == 0) {
                const std::string prefix = n0.substr(0, half + 1);
                bool all = true;
                for (const auto& c : clips) all = all && c.name.size() > prefix.size() && c.name.rfind(prefix, 0) == 0;
                if (all)
                    for (auto& c : clips) c.name = c.name.substr(prefix.size());
            }
        }
    }

    std::string m_path;
    const aiScene* m_scene;
    ImportOptions m_options;
    Character m_character;
    Eigen::Matrix4d m_axisFix = Eigen::Matrix4d::Identity();
    std::map<const aiNode*, NodeInfo> m_nodes;
    std::map<const aiNode*, Eigen::Matrix4d> m_boneBind;
    std::map<const aiNode*, bool> m_boneSubtree;
    std::vector<std::pair<std::string, Eigen::Matrix4d>> m_orphans;  ///< skin joints without a node
    int m_pointOrLineMeshes = 0;
};

}  // namespace

/// Text formats that declare their element counts up front (OFF) can claim billions of vertices in a
/// few bytes; Assimp then tries to allocate them all. Refuse counts the file cannot possibly hold.
void checkDeclaredCounts(const std::string& path, const std::string& ext) {
    if (ext != ".off") return;
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> words;
    while (std::getline(in, line) && words.size() < 4) {
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::istringstream ss(line);
        std::string w;
        while (ss >> w) words.push_back(w);
    }
    if (words.size() < 3) return;
    const size_t first = (words[0].find("OFF") != std::string::npos) ? 1 : 0;
    if (words.size() < first + 2) return;
    try {
        const double vertices = std::stod(words[first]), faces = std::stod(words[first + 1]);
        const double size = static_cast<double>(std::filesystem::file_size(path));
        if (vertices < 0 || faces < 0 || vertices * 6 + faces * 8 > size + 64)
            throw InputError(path, "declares " + words[first] + " vertices and " + words[first + 1] +
                                       " faces, more than a file of " + std::to_string(static_cast<long long>(size)) +
                                       " bytes can hold (corrupt header)");
    } catch (const std::invalid_argument&) {
    } catch (const std::out_of_range&) {
    }
}

std::vector<std::string> supportedImportExtensions() {
    Assimp::Importer importer;
    std::string list;
    importer.GetExtensionList(list);  // "*.3ds;*.obj;..."
    std::vector<std::string> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ';'))
        if (item.size() > 1 && item[0] == '*') out.push_back(item.substr(1));
    return out;
}

Character loadCharacter(const std::string& path, const ImportOptions& options) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (path.empty()) throw InputError("<input>", "no file name given");
    if (!fs::exists(path, ec)) throw InputError(path, "file not found");
    if (fs::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(path, "cannot be opened for reading (permission denied?)");
        char c;
        if (!probe.get(c)) throw InputError(path, "file is empty");
    }
    const std::string ext = lowerExtension(path);
    if (ext == ".obj") return detail::readObj(path);  // keeps the file's vertices and their order
    if (ext == ".iqm") return detail::readIqm(path);  // Assimp 5.2 drops IQM's joints, weights and clips
    checkDeclaredCounts(path, ext);
    const bool colladaNames = ext == ".dae" && useColladaNames(path);
    auto makeImporter = [&] {
        auto importer = std::make_unique<Assimp::Importer>();
        importer->SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
        // Assimp names Collada nodes by their ids; the name attributes hold the joints' real names (with
        // dots, spaces, colons): read those when they are unique.
        if (colladaNames) importer->SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES, true);
        importer->SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, std::max(1, options.maxInfluences));
        return importer;
    };
    std::unique_ptr<Assimp::Importer> importer = makeImporter();
    if (ext.empty() || !importer->IsExtensionSupported(ext))
        throw InputError(path, "unsupported file format '" + (ext.empty() ? std::string("(no extension)") : ext) +
                                   "' (try .gltf, .glb, .dae, .fbx, .obj)");
    const aiScene* scene = nullptr;
    std::vector<std::string> repairs;
    try {
        scene = importer->ReadFile(path, aiProcess_ValidateDataStructure);
        if (!scene) {
            // Assimp's validation refuses recoverable defects (keys past a clip's end, ...): read again
            // without it, check what could crash us ourselves, and report the repair.
            const std::string why = importer->GetErrorString();
            if (why.find("Validation failed") == std::string::npos) throw InputError(path, cleanAssimpMessage(why));
            importer = makeImporter();  // a fresh one: some readers (OpenGEX) do not survive a second read
            scene = importer->ReadFile(path, 0);
            if (!scene) throw InputError(path, cleanAssimpMessage(importer->GetErrorString()));
            checkSceneIntegrity(path, scene);
            // The importer owns a mutable scene; ReadFile only hands it out as const.
            const int dropped = dropEmptyMeshes(const_cast<aiScene*>(scene));
            if (why.find("larger than aiAnimation::mDuration") == std::string::npos)
                repairs.push_back(
                    "repaired: Assimp's validation failed (" + cleanValidationMessage(why) +
                    "); the file was read without it and checked for out-of-range indices" +
                    (dropped ? ", " + std::to_string(dropped) + " empty mesh(es) dropped" : std::string()));
        }
        if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode || scene->mNumMeshes == 0)
            throw InputError(path, "contains no meshes (empty or incomplete file)");
        // Assimp 5.2's Half-Life MDL reader lists the bones flat under one node while their mParent links
        // name the bone hierarchy; the children lists are what transforms follow: make the links agree.
        linkParents(const_cast<aiScene*>(scene)->mRootNode, nullptr);
        unsigned steps = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_LimitBoneWeights;
        // Formats without shared vertices (OBJ, STL, ...) arrive as one vertex per face corner: weld
        // identical corners so counts and topology are the file's. Indexed formats are kept as they are.
        if (ext != ".gltf" && ext != ".glb") steps |= aiProcess_JoinIdenticalVertices;
        scene = importer->ApplyPostProcessing(steps);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path, cleanAssimpMessage(e.what()));
    }
    if (!scene) throw InputError(path, cleanAssimpMessage(importer->GetErrorString()));
    Character character = SceneConverter(path, scene, options).convert();
    character.warnings.insert(character.warnings.begin(), repairs.begin(), repairs.end());
    if (const std::string dropped = droppedRigMessage(scene); !dropped.empty() && !character.isRigged())
        character.warnings.push_back(dropped);
    return character;
}

}  // namespace rt
