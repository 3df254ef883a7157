#pragma once
#include <string>
#include <vector>

#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"
#include "core/progress.h"

namespace rt {

enum class Solver { Cholesky, LBFGS, ConjugateGradient, LevenbergMarquardt };

struct CorrespondenceParams {
    Solver solver = Solver::Cholesky;
    int fairingRounds = 30;     ///< outer fair-and-fit rounds
    double markerWeight = 1e3;  ///< pull of marker pairs against the fairing energy
};

struct CorrespondenceResult {
    std::vector<SurfacePoint> targetToSource;  ///< #target.V: source face + barycentrics
    std::vector<double> targetResidual;        ///< #target.V: distance to the source in the common shape (bbox-diag units)
    std::vector<Eigen::Vector3d> sourceOnTarget;  ///< #source.V: position of each source vertex on the target
    Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();  ///< similarity taking the source onto the target
    std::vector<double> markerResidual;        ///< per marker pair after fitting
    int rounds = 0;
    double finalEnergy = 0.0;
    std::vector<std::string> warnings;
};

/// Dense target→source correspondence from marker pairs (fair, fit, read back: method step 2).
/// \pre triangle meshes; markers.size() >= 3.  \throws InputError, SolverError, Cancelled.
CorrespondenceResult computeCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                           const CorrespondenceParams& params = {}, const Progress& progress = {});

}  // namespace rt
