#pragma once
#include <vector>

#include "core/mesh/tri_mesh.h"
#include "core/progress.h"

namespace rt {

struct CandidateParams {
    int count = 25;         ///< number of cluster heads (the source gets 2k, the target k)
    bool geodesic = true;   ///< geodesic (along the surface) or Euclidean distance
    unsigned seed = 1;      ///< picks the first head (reproducible)
};

struct CandidateResult {
    std::vector<int> heads;      ///< vertex index of each cluster head, in the order chosen
    std::vector<int> clusterOf;  ///< #V: index into `heads` of the cluster of each vertex
    double coverageRadius = 0;   ///< largest distance of a vertex from its head
};

/// P-center (Gonzalez farthest-point) clustering: marker candidates (method step 1).
CandidateResult computeCandidates(const TriMesh& mesh, const CandidateParams& params = {},
                                  const Progress& progress = {});

}  // namespace rt
