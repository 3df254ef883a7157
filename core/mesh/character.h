#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/mesh/tri_mesh.h"

namespace rt {

/// One joint influence on a vertex.
struct Influence {
    int joint = -1;
    double weight = 0.0;
};

/// The joint in [0, jointCount) with the largest positive weight in `influences` (the first of equals); -1 if none.
inline int dominantJoint(const std::vector<Influence>& influences, int jointCount) {
    int best = -1;
    double w = 0;
    for (const Influence& inf : influences)
        if (inf.joint >= 0 && inf.joint < jointCount && inf.weight > w) best = inf.joint, w = inf.weight;
    return best;
}

/// Sparse per-vertex joint weights of one mesh (empty = mesh not skinned).
struct Skin {
    std::vector<std::vector<Influence>> weights;  ///< #V lists, each sorted by decreasing weight

    bool isEmpty() const { return weights.empty(); }
    /// Scales each vertex's weights to sum 1; vertices with no weight stay empty.
    void normalize();
    /// Merges repeated joints, keeps at most `maxInfluences` (largest) per vertex, drops weights
    /// <= `minWeight`, renormalises.
    void limitInfluences(int maxInfluences, double minWeight = 1e-6);
    int maxInfluenceCount() const;
    double meanInfluenceCount() const;
};

struct Material {
    std::string name;
    std::string baseColorTexture;  ///< path as written in the file (relative to it), may be empty
    Eigen::Vector4d baseColor = Eigen::Vector4d::Ones();
};

/// A renderable, possibly skinned mesh in character space.
struct Mesh {
    std::string name;
    Eigen::MatrixX3d V;   ///< #V×3 positions (character space, bind pose)
    Eigen::MatrixX3d N;   ///< #V×3 normals (may be empty)
    Eigen::MatrixX2d UV;  ///< #V×2 texture coordinates, glTF convention (origin top-left); may be empty
    Eigen::MatrixX3i F;   ///< #F×3 triangles
    int material = -1;
    Skin skin;

    int vertexCount() const { return static_cast<int>(V.rows()); }
    int faceCount() const { return static_cast<int>(F.rows()); }
};

struct Joint {
    std::string name;
    int parent = -1;                                          ///< index of the parent joint, always < own index
    Eigen::Matrix4d localBind = Eigen::Matrix4d::Identity();  ///< relative to the parent (or to Skeleton::rootParent)
    Eigen::Matrix4d globalBind = Eigen::Matrix4d::Identity();   ///< character space
    Eigen::Matrix4d inverseBind = Eigen::Matrix4d::Identity();  ///< inverse of globalBind
};

/// Joints in topological order (parents first).
struct Skeleton {
    std::vector<Joint> joints;
    Eigen::Matrix4d rootParent = Eigen::Matrix4d::Identity();  ///< transform above the root joints

    int jointCount() const { return static_cast<int>(joints.size()); }
    bool isEmpty() const { return joints.empty(); }
    /// Index of the joint called `name`, or -1.
    int find(const std::string& name) const;
    std::vector<int> children(int joint) const;
    /// Recomputes globalBind and inverseBind from localBind.
    void updateGlobalsFromLocals();
    /// Recomputes localBind and inverseBind from globalBind.
    void updateLocalsFromGlobals();
    /// Number of edges from the root to `joint`.
    int depth(int joint) const;
};

template <typename T>
struct Key {
    double time = 0.0;  ///< seconds
    T value;
};

struct JointTrack {
    int joint = -1;
    std::vector<Key<Eigen::Vector3d>> translation;
    std::vector<Key<Eigen::Quaterniond>> rotation;
    std::vector<Key<Eigen::Vector3d>> scale;
};

/// An animation clip: local joint transforms over time.
struct Animation {
    std::string name;
    double duration = 0.0;         ///< seconds
    double ticksPerSecond = 30.0;  ///< the file's time base, kept for export
    std::vector<JointTrack> tracks;

    int keyCount() const;
    const JointTrack* trackOf(int joint) const;
};

/// A character: meshes (optionally skinned to one skeleton), materials and animation clips.
struct Character {
    std::string sourcePath;
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    Skeleton skeleton;
    std::vector<Animation> animations;
    char upAxis = 'Y';        ///< as declared by the file (geometry is converted to Y-up on import)
    double unitScale = 1.0;   ///< metres per unit, as declared by the file (1 if unknown)
    std::vector<std::string> warnings;

    bool isRigged() const;
    int vertexCount() const;
    int faceCount() const;
    Eigen::AlignedBox3d bounds() const;
    int findAnimation(const std::string& name) const;
};

/// `character` without its rig: the same meshes (skins cleared), materials and path; no skeleton, no clips.
Character staticCharacter(const Character& character);

/// The static `target`'s meshes, materials, path and declared axes with `skeleton` and `clips` (the meshes'
/// skins are left for the caller to fill).
Character riggedCopy(const Character& target, const Skeleton& skeleton, const std::vector<Animation>& clips);

/// All meshes of a character as one surface for geometry processing, with split vertices (UV / normal
/// seams, meshes continuing one another) welded by position, and the maps between the two vertex sets.
/// Vertices are welded only inside a part (findMeshParts over all meshes, core/mesh/mesh_parts.h): where
/// separate parts touch (a sleeve end on an arm, the boxes of a box character), their coincident vertices
/// stay apart, so each keeps its own weights. A character whose parts touch nowhere welds purely by
/// position (as before parts existed: marker files of such characters keep their indices). In a rigged
/// character, coincident copies that carry different weights (kPartWeightDifference; in one mesh or in
/// several) join no faces, so where they cut the surface apart (a box character, a limb weighted as its own
/// piece) the pieces meet as parts and are not glued into one weight set; a seam that does not cut the surface
/// apart stays one part and welds as before. A rigged file used as a target welds by its own weights too.
struct WeldedSurface {
    TriMesh mesh;
    std::vector<int> meshOffset;  ///< first concatenated index of each character mesh
    std::vector<int> weldedOf;    ///< concatenated original vertex → welded vertex (-1: no face uses it)
    std::vector<int> originalOf;  ///< welded vertex → one concatenated original vertex (its first)
    std::vector<int> partOf;      ///< welded vertex → part (-1: no face uses it)
    std::vector<int> clusterOf;   ///< welded vertex → its position cluster (copies kept apart by part share one)
    int partCount = 0;            ///< parts of the character (MeshParts::count)
    int droppedFaces = 0;         ///< faces that became degenerate by welding (removed)
    int keptApart = 0;            ///< welded vertices more than a pure position weld gives (touching parts)

    /// Welded index of vertex `v` of character mesh `m`.
    int welded(int m, int v) const { return weldedOf[meshOffset[m] + v]; }
};

/// Coincident copies of a rigged character's vertex whose weights differ by more than this (L1 distance of
/// the weight lists, 0-2) belong to different parts: above the noise of 8-bit weights (2 × 4/255 for four
/// influences), below any deliberate difference (the samples' copies are equal to the last bit; a limb
/// weighted as its own piece differs by 2).
constexpr double kPartWeightDifference = 0.05;

/// L1 distance between two weight lists (Σ over joints of |a − b|, 0..2 for normalised lists).
double weightDistance(const std::vector<Influence>& a, const std::vector<Influence>& b);

/// Welds vertices closer than `relTolerance` × the median edge length that belong to the same part. Vertices
/// no face uses are left out before anything is measured (weldedOf -1), so neither the tolerance nor the
/// surface's bounds see them. On every sample only exact duplicates weld, as with the bounding-box tolerance
/// before (test_refusals.cpp: nearest distinct positions are >= 2e-3 median edges apart).
WeldedSurface weldSurface(const Character& character, double relTolerance = 1e-5);
/// Per welded vertex skin weights (taken from one original vertex of each welded vertex: the first that has weights;
/// all of them lie in one part, so touching parts keep their own).
std::vector<std::vector<Influence>> weldedWeights(const Character& character, const WeldedSurface& surface);

}  // namespace rt
