#pragma once
// Weight inpainting (method step 4, the untrusted part): the weights of target vertices whose match is not
// trusted are solved from the trusted ones (minimal Laplacian energy, a soft pull towards the untrusted
// match), then averaged, symmetrised and sharpened. transferSkin (skin_transfer.h) decides which vertices
// are trusted and calls these in order; each works on the dense working weights `Wd` (#target welded V ×
// joints present, column c is joint `jointOf[c]`) and changes only the rows of the `unknown` vertices.
#include <map>
#include <vector>

#include <Eigen/SparseCore>

#include "core/rig/skin_transfer.h"

namespace rt {

/// The inpainting's unknowns: `unknown` lists the vertices to solve (increasing), `slot[v]` is v's index
/// in it (-1 for a fixed vertex); `fixed[v]` is 1 for every vertex whose row of Wd is given.
struct InpaintingUnknowns {
    std::vector<char> fixed;   ///< #V
    std::vector<int> unknown;  ///< the vertices with fixed 0
    std::vector<int> slot;     ///< #V
};

/// Off-diagonal Laplacian weights (symmetric, non-negative), #V×#V: cotangent weights clamped to at least
/// 1e-3 × their mean (obtuse triangles would break the maximum principle), or 1 per edge (`cotangent` false).
Eigen::SparseMatrix<double> adjacencyWeights(const TriMesh& mesh, bool cotangent);

/// Solves the unknown rows of `Wd`: minimal energy of the Laplacian `adjacencyWeights` (plus edges across
/// contacts, see weldContacts) with the fixed rows as Dirichlet constraints, plus a pull of each unknown vertex
/// towards `matchedWeights` (its own, untrusted match) of params.matchPull × its normal agreement
/// max(0, cos)^2, relative to its degree and capped per unit area. One sparse LDLT factorisation for all
/// joints; reports progress 0.4 (system built) and 0.8 (solved). \throws SolverError.
void solveInpainting(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr,
                     const std::vector<std::vector<Influence>>& matchedWeights, const std::map<int, int>& column,
                     const InpaintingUnknowns& u, const SkinTransferParams& params, const Progress& progress,
                     Eigen::MatrixXd& Wd);

/// params.smoothingIterations averaging passes over the unknown rows (each moves params.smoothingStrength
/// of the way to the mean of its neighbours, coincident copies at contacts included).
void smoothInpainted(const TriMesh& target, const InpaintingUnknowns& u, const SkinTransferParams& params,
                     Eigen::MatrixXd& Wd);

/// Each vertex of `rows` with a mirror vertex takes the mean of its weights and its mirror's mirrored weights
/// (joint j ↔ symmetry.jointMirror[j]; all rows computed from the unmirrored ones).
void symmetriseRows(const WeightSymmetry& symmetry, const std::vector<int>& jointOf, const std::map<int, int>& column,
                    const std::vector<int>& rows, Eigen::MatrixXd& Wd);

/// symmetriseRows on the unknown vertices.
void symmetriseInpainted(const WeightSymmetry& symmetry, const std::vector<int>& jointOf,
                         const std::map<int, int>& column, const InpaintingUnknowns& u, Eigen::MatrixXd& Wd);

/// Unknown rows raised to the power g = 1 + (params.sharpenPower − 1) × clamp(d/params.sharpenDistance − 1,
/// 0, 1) (d: corr.targetResidual, the match's distance) and renormalised; nothing when sharpenPower is 1.
void sharpenInpainted(const CorrespondenceResult& corr, const InpaintingUnknowns& u, const SkinTransferParams& params,
                      Eigen::MatrixXd& Wd);

}  // namespace rt
