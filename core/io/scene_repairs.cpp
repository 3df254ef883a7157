#include "core/io/scene_repairs.h"

#include <assimp/scene.h>

#include <cctype>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "core/error.h"

namespace rt::detail {

std::string cleanValidationMessage(std::string msg) {
    while (!msg.empty() && std::isspace(static_cast<unsigned char>(msg.back()))) msg.pop_back();
    const std::string prefix = "Validation failed: ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    return msg;
}

void checkSceneIntegrity(const std::string& path, const aiScene* scene) {
    if (!scene->mRootNode) throw InputError(path, "has no node hierarchy");
    for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
        const aiMesh* mesh = scene->mMeshes[mi];
        if (!mesh) throw InputError(path, "mesh " + std::to_string(mi) + " is missing");
        const std::string name = "mesh '" + std::string(mesh->mName.C_Str()) + "'";
        if (mesh->mNumVertices > 0 && !mesh->mVertices) throw InputError(path, name + " has no vertex positions");
        if (mesh->mNumFaces > 0 && !mesh->mFaces) throw InputError(path, name + " has no face list");
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices == 0 || !face.mIndices)
                throw InputError(path, name + " face " + std::to_string(f) + " has no indices");
            for (unsigned k = 0; k < face.mNumIndices; ++k)
                if (face.mIndices[k] >= mesh->mNumVertices)
                    throw InputError(path, name + " face " + std::to_string(f) + " uses vertex " +
                                               std::to_string(face.mIndices[k]) + " of " +
                                               std::to_string(mesh->mNumVertices));
        }
        if (mesh->mNumBones > 0 && !mesh->mBones) throw InputError(path, name + " has no bone list");
        for (unsigned b = 0; b < mesh->mNumBones; ++b) {
            const aiBone* bone = mesh->mBones[b];
            if (!bone || (bone->mNumWeights > 0 && !bone->mWeights))
                throw InputError(path, name + " bone " + std::to_string(b) + " is missing");
            for (unsigned w = 0; w < bone->mNumWeights; ++w)
                if (bone->mWeights[w].mVertexId >= mesh->mNumVertices)
                    throw InputError(path, "joint '" + std::string(bone->mName.C_Str()) + "' has a weight on vertex " +
                                               std::to_string(bone->mWeights[w].mVertexId) + " of " + name +
                                               ", which does not exist");
        }
    }
    std::vector<const aiNode*> stack{scene->mRootNode};
    while (!stack.empty()) {
        const aiNode* n = stack.back();
        stack.pop_back();
        for (unsigned i = 0; i < n->mNumMeshes; ++i)
            if (n->mMeshes[i] >= scene->mNumMeshes)
                throw InputError(path, "node '" + std::string(n->mName.C_Str()) + "' names mesh " +
                                           std::to_string(n->mMeshes[i]) + " of " + std::to_string(scene->mNumMeshes));
        for (unsigned i = 0; i < n->mNumChildren; ++i) {
            if (!n->mChildren[i])
                throw InputError(path, "node '" + std::string(n->mName.C_Str()) + "' has a missing child");
            stack.push_back(n->mChildren[i]);
        }
    }
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
        const aiAnimation* anim = scene->mAnimations[a];
        if (!anim || (anim->mNumChannels > 0 && !anim->mChannels))
            throw InputError(path, "animation " + std::to_string(a) + " is missing");
        for (unsigned c = 0; c < anim->mNumChannels; ++c) {
            const aiNodeAnim* ch = anim->mChannels[c];
            if (!ch || (ch->mNumPositionKeys && !ch->mPositionKeys) || (ch->mNumRotationKeys && !ch->mRotationKeys) ||
                (ch->mNumScalingKeys && !ch->mScalingKeys))
                throw InputError(
                    path, "animation " + std::to_string(a) + " channel " + std::to_string(c) + " is missing its keys");
        }
    }
}

bool useColladaNames(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("<authoring_tool>RigTransfer") != std::string::npos) return true;
    std::set<std::string> names;
    int nodes = 0;
    for (size_t at = text.find("<node"); at != std::string::npos; at = text.find("<node", at + 5)) {
        const char next = at + 5 < text.size() ? text[at + 5] : '>';
        if (next != ' ' && next != '>' && next != '\t' && next != '\n' && next != '\r') continue;  // <nodeX
        const size_t end = text.find('>', at);
        if (end == std::string::npos) return false;
        const std::string tag = text.substr(at, end - at);
        size_t name = tag.find(" name=\"");
        if (name == std::string::npos) name = tag.find("\tname=\"");
        if (name == std::string::npos) return false;
        const size_t close = tag.find('"', name + 7);
        if (close == std::string::npos || close == name + 7) return false;
        ++nodes;
        if (!names.insert(tag.substr(name + 7, close - name - 7)).second) return false;
    }
    return nodes > 0;
}

void linkParents(aiNode* node, aiNode* parent) {
    node->mParent = parent;
    for (unsigned i = 0; i < node->mNumChildren; ++i) linkParents(node->mChildren[i], node);
}

int dropEmptyMeshes(aiScene* scene) {
    std::vector<int> newIndex(scene->mNumMeshes, -1);
    unsigned kept = 0;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
        aiMesh* m = scene->mMeshes[i];
        if (m->mNumVertices == 0 || m->mNumFaces == 0) {
            delete m;
            continue;
        }
        newIndex[i] = static_cast<int>(kept);
        scene->mMeshes[kept++] = m;
    }
    const int dropped = static_cast<int>(scene->mNumMeshes - kept);
    scene->mNumMeshes = kept;
    std::vector<aiNode*> stack{scene->mRootNode};
    while (!stack.empty()) {
        aiNode* n = stack.back();
        stack.pop_back();
        unsigned k = 0;
        for (unsigned i = 0; i < n->mNumMeshes; ++i)
            if (newIndex[n->mMeshes[i]] >= 0) n->mMeshes[k++] = static_cast<unsigned>(newIndex[n->mMeshes[i]]);
        n->mNumMeshes = k;
        for (unsigned i = 0; i < n->mNumChildren; ++i) stack.push_back(n->mChildren[i]);
    }
    return dropped;
}

std::string droppedRigMessage(const aiScene* scene) {
    unsigned channels = 0;
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) channels += scene->mAnimations[a]->mNumChannels;
    if (channels > 0)
        return "the file has " + std::to_string(scene->mNumAnimations) +
               " animation clip(s) but no skin weights arrived: loaded as a static mesh (no skeleton)";
    return {};
}

}  // namespace rt::detail
