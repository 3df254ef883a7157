#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/correspondence/closest_point.h"
#include "core/correspondence/correspondence.h"
#include "core/correspondence/embedding.h"
#include "core/markers/marker_set.h"
#include "core/progress.h"

namespace rt {

/// A surface the correspondence fit pulls the source onto: the mesh, its vertex normals, its closest-point
/// tree and the goal of each marker pair (its target vertex).
struct FitTarget {
    TriMesh mesh;
    Eigen::MatrixX3d normals;
    ClosestPointTree tree;
    std::vector<Eigen::Vector3d> markerGoal;  ///< #markers.pairs
};

/// The fit target of the surface (V #V×3, F #F×3) for `markers` (pair targets index V).
FitTarget makeTarget(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const MarkerSet& markers);

/// One stage of the fit: its rounds and the membrane stiffness of its first and last round.
struct StageSettings {
    int rounds = 10;
    double stiffnessStart = 1, stiffnessEnd = 1e-3;
};

/// Method step 3 (and 4) of computeCorrespondence: rounds of closest points on `target` for the source
/// samples (pairs rejected by params.maxDistance and params.maxNormalAngle; point-to-plane + point-to-point),
/// coverage terms (target samples pulling the nearest source sample), marker terms and the membrane
/// regulariser, each round's linearised energy minimised by params.solver; the stiffness decreases
/// geometrically over the rounds. The source is `rest` (#V×3, faces `sourceF`) deformed by `emb` and the node
/// displacements `U` (3·emb.nodes), which are read and updated. A solver that stops before convergence adds
/// one warning to `warnings`. Returns the last round's energy. \throws SolverError, Cancelled.
double runStage(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3i& sourceF, const Embedding& emb,
                const std::vector<int>& samples, const std::vector<int>& targetSamples, const FitTarget& target,
                const MarkerSet& markers, const CorrespondenceParams& params, const StageSettings& stage,
                Eigen::VectorXd& U, std::vector<std::string>& warnings, const Progress& progress);

}  // namespace rt
