#pragma once
#include <string>
#include <vector>

#include "core/mesh/character.h"

namespace rt {

struct RigEvaluationParams {
    std::string clip;          ///< evaluate only this reference clip (empty: all clips)
    double framesPerSecond = 30.0;
};

/// A transferred rig scored against an artist rig of the same mesh (the project's quality yardstick).
/// Percentages are of the reference's bounding-box diagonal.
struct RigEvaluation {
    double diagonal = 0;
    int matchedJoints = 0;
    double jointMean = 0, jointMax = 0;        ///< |joint position difference| (% of diagonal)
    /// The mean over the joints that carry weight in the reference only (their placement moves the mesh;
    /// a weightless helper or prop joint's does not). 0 when none matches.
    double jointMeanWeighted = 0;
    std::string worstJoint;
    /// Per matched joint (result's order): name and position error (% of diagonal).
    std::vector<std::pair<std::string, double>> jointErrors;
    int matchedVertices = 0;
    double maxVertexMismatch = 0;              ///< largest distance of a matched vertex pair (% of diagonal)
    double weightL1 = 0;                       ///< mean per-vertex sum |w_result - w_reference| (0..2)
    double weightL1Max = 0;
    /// Weight error by region: per reference joint, the sum of the L1 of the vertices it dominates (its
    /// largest reference weight) and how many they are. Sum / reference vertices = the region's share of
    /// weightL1.
    struct RegionError {
        std::string joint;
        double l1Sum = 0;
        int vertices = 0;
    };
    std::vector<RegionError> weightL1ByJoint;
    int clips = 0, frames = 0;
    double deformMean = 0, deformMax = 0;      ///< posed vertex distance over all frames (% of diagonal)
    /// Per reference vertex (stackedPositions order): its largest posed distance over all frames (% of diagonal),
    /// the clip where it was reached, and its matched result vertex: where the result goes wrong.
    struct VertexError {
        double deformMax = 0;
        std::string clip;
        int resultVertex = -1;
    };
    std::vector<VertexError> vertexErrors;
    std::vector<std::string> warnings;
};

/// Matches vertices by position and joints by name, then compares joint positions, weights and the meshes
/// posed by every frame of the reference clips: both rigs get the reference clip's local joint rotations
/// (joints matched by name) and keep their own bind translations (root translation left out).
/// \throws InputError if either character is not rigged or no joint names match.
RigEvaluation evaluateRig(const Character& result, const Character& reference, const RigEvaluationParams& params = {});

/// Every mesh's vertex positions and skin weights stacked in mesh order (the vertex order of
/// RigEvaluation::vertexErrors).
Eigen::MatrixX3d stackedPositions(const Character& character);
std::vector<std::vector<Influence>> stackedWeights(const Character& character);

/// Positions of every mesh of `character` posed by the given local rotations per joint name.
/// Helper of evaluateRig, exposed for tests.
std::vector<Eigen::MatrixX3d> poseByRotations(const Character& character, const std::vector<int>& jointOfRef,
                                               const std::vector<Eigen::Quaterniond>& refRotations);

}  // namespace rt
