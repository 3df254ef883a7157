#pragma once
// Weight touch-up on a transferred skin (the app's step 6 tools): smooth, normalise, mirror and paint the
// weights of a welded surface. Weights are per welded vertex (weldedWeights), each list any order.
#include <vector>

#include "core/mesh/character.h"

namespace rt {

using VertexWeights = std::vector<std::vector<Influence>>;  ///< #V lists of (joint, weight)

/// Scales each listed vertex's weights to sum 1 (all vertices when `vertices` is empty); drops weights <= 0.
void normalizeWeights(VertexWeights& W, const std::vector<int>& vertices = {});

/// One averaging pass: each vertex v moves `amount[v]` (0..1) of the way to its neighbours' mean weights;
/// `joint` >= 0 smooths only that joint's weight (the others rescaled to keep the sum). Then normalised.
/// `neighbours`: vertexAdjacency (core/mesh/tri_mesh.h). \pre amount.size() == W.size() == neighbours.size().
void smoothWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const std::vector<double>& amount,
                   int joint = -1);

/// Paints `joint`: its weight at v changes by `amount[v] × delta` (delta > 0 adds, < 0 subtracts), clamped
/// to [0, 1]; the other joints share the rest in their old proportions (all of it to `joint` if there are none).
void paintWeight(VertexWeights& W, const std::vector<double>& amount, int joint, double delta);

/// Mirrors: each vertex with `receive[v]` takes the weights of `mirrorOf[v]` with every joint j replaced by
/// `jointMirror[j]` (findJointSymmetry's mirror; itself on the plane). Vertices with mirrorOf -1 keep theirs.
void mirrorWeights(VertexWeights& W, const std::vector<int>& mirrorOf, const std::vector<int>& jointMirror,
                   const std::vector<char>& receive);

/// Stray vertices: a vertex whose largest weight is on a joint at least `minHops` bones away in the skeleton's
/// tree from the largest-weight joint of every one of its neighbours (a fingertip weighted to the thigh it
/// touches) takes the mean of its neighbours' weights. Weights change gradually over a surface: artist rigs
/// have no such vertex at 3 hops (the samples and the test set's references), while an isolated wrong match can.
/// So does a patch of them: the vertices joined across edges whose two largest-weight joints lie fewer than
/// `minHops` bones apart, or one above the other (a horse's tail tip folded onto its root is weighted so), is
/// stray when it meets the rest only across larger jumps between branches and has fewer than a tenth of the
/// vertices of the patches it meets (a hand's fingers weighted to the thigh they touch); its vertices take
/// their neighbours' weights from the patch's edge inwards. Within two edges of a replaced patch of two or more,
/// a share on a joint one of its vertices had, far from the vertex's own joint and from every neighbour's, is
/// then dropped (the thigh's share of a finger blended with the patch). Returns how many vertices took their
/// neighbours' weights (not those whose share was dropped). `minHops` <= 0: none.
int replaceStrayWeights(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const Skeleton& skeleton,
                        int minHops);

/// The vertices marked `unsettled` take their neighbours' mean weights, from the settled ones inwards: layer
/// by layer in edges from the nearest settled vertex, each layer from the ones before it. A vertex no settled
/// vertex reaches keeps its weights. Returns how many took weights.
int fillFromOutside(VertexWeights& W, const std::vector<std::vector<int>>& neighbours, const std::vector<char>& unsettled);

/// A brush's strength per vertex: (1 − (d/radius)²)² within `radius` of `center`, 0 outside. #V values.
std::vector<double> brushFalloff(const TriMesh& mesh, const Eigen::Vector3d& center, double radius);

}  // namespace rt
