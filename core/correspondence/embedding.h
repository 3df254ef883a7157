#pragma once
#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "core/mesh/tri_mesh.h"
#include "core/progress.h"

namespace rt {

/// The deformation model of the correspondence fit: source vertex positions = rest + Σ weight·U[node], every
/// vertex its own node (small meshes) or a blend of up to 4 nearby geodesic P-center nodes (large meshes;
/// the deformation is smooth anyway). U holds the node displacements, xyz interleaved (3·nodes).
struct Embedding {
    int nodes = 0;
    std::vector<std::array<int, 4>> node;       ///< #V: the vertex's nodes (the first `count` entries used)
    std::vector<std::array<double, 4>> weight;  ///< #V: their weights, summing to 1
    std::vector<int> count;                     ///< #V: nodes per vertex (1..4)
    std::vector<std::pair<int, int>> edges;     ///< node graph: the mesh's edges between different nodes
};

/// The embedding of `mesh`: per vertex when it has at most `maxNodes` vertices, else through
/// min(reducedNodes, maxNodes) geodesic P-center nodes (computeCandidates, seed 1).
Embedding buildEmbedding(const TriMesh& mesh, int maxNodes, int reducedNodes, const Progress& progress);

/// The vertex positions `rest` (#V×3) displaced by the node displacements `U` (3·nodes) through `e`.
Eigen::MatrixX3d deformed(const Eigen::MatrixX3d& rest, const Embedding& e, const Eigen::VectorXd& U);

}  // namespace rt
