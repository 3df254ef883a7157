#pragma once
// Internal to core/io: the checks and repairs loadCharacter applies to an Assimp scene (issue 14's tolerant
// import). Include only from .cpp files.
#include <string>

struct aiNode;
struct aiScene;

namespace rt::detail {

/// Assimp's "Validation failed: ..." without its prefix and trailing space.
std::string cleanValidationMessage(std::string msg);

/// What the converter and Assimp's post-processing index without checking, checked on a scene that
/// skipped Assimp's validation: node meshes, face indices, bone vertex ids, key arrays.
/// \throws InputError naming `path` and the first index out of range.
void checkSceneIntegrity(const std::string& path, const aiScene* scene);

/// Removes meshes without vertices or faces (Assimp's post-processing refuses them), renumbering the
/// nodes' mesh lists. Returns how many went.
int dropEmptyMeshes(aiScene* scene);

/// Sets every node's mParent to the node whose children list holds it (Assimp 5.2's Half-Life MDL reader
/// lists the bones flat while their mParent links name the bone hierarchy).
void linkParents(aiNode* node, aiNode* parent);

/// Whether Assimp may name a Collada file's nodes by their name attributes instead of their ids: for a file
/// RigTransfer wrote (its authoring_tool; the ids are sanitised names), or when every <node> has a name and
/// no two share one (Blender writes id "Armature_upper_arm_L_01", name "upper_arm.L.01").
bool useColladaNames(const std::string& path);

/// When a file has animation channels but no skin weights arrived (the importer dropped the rig, or the
/// file animates rigid nodes), a message saying it loaded as a static mesh; else empty.
std::string droppedRigMessage(const aiScene* scene);

}  // namespace rt::detail
