#pragma once
#include <string>
#include <vector>

#include "core/markers/marker_set.h"
#include "core/mesh/tri_mesh.h"
#include "core/progress.h"

namespace rt {

enum class Solver { Cholesky, LBFGS, ConjugateGradient, LevenbergMarquardt };

/// The one table of the solvers' names, as project files, the CLI, the app and the benchmarks write them:
/// "cholesky", "lbfgs", "cg", "lm" (in the enum's order).
const std::vector<std::string>& solverNames();
const char* solverName(Solver solver);
/// Inverse of solverName. \throws InputError("<input>", ...) listing the names, for any other name.
Solver solverFromName(const std::string& name);

struct CorrespondenceParams {
    Solver solver = Solver::Cholesky;
    int fairingRounds = 20;     ///< outer fair-and-fit rounds
    double markerWeight = 1e3;  ///< pull of marker pairs against the fairing energy
    // Added (all lengths are fractions of the target's bounding-box diagonal):
    double fairingLength = 0.03;    ///< smoothing length of the implicit fairing (detail removed below it)
    double stiffnessStart = 1.0;    ///< membrane stiffness of the first fitting round ...
    double stiffnessEnd = 1e-3;     ///< ... decreasing geometrically to this in the last round
    double maxDistance = 0.1;       ///< closest-point pairs farther apart are rejected
    double maxNormalAngle = 60.0;   ///< degrees; pairs whose normals disagree more are rejected
    int maxNodes = 5000;            ///< sources up to this many vertices deform per vertex (sparse, exact) ...
    int reducedNodes = 600;         ///< ... larger ones through this many geodesic P-center nodes (smooth blend)
    int maxSamples = 2500;          ///< source vertices used as closest-point data terms per round
    double coverageWeight = 1.0;    ///< target→source term (target samples pull the nearest source sample); 0 = off
    int coverageSamples = 1000;     ///< target vertices used by the coverage term per round
};

struct CorrespondenceResult {
    std::vector<SurfacePoint> targetToSource;  ///< #target.V: source face + barycentrics
    std::vector<double> targetResidual;        ///< #target.V: distance to the source in the common shape (bbox-diag units)
    std::vector<Eigen::Vector3d> sourceOnTarget;  ///< #source.V: position of each source vertex on the target
    Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();  ///< similarity taking the source onto the target
    std::vector<double> markerResidual;        ///< per marker pair after fitting (bbox-diag units)
    std::vector<double> alignmentResidual;     ///< per marker pair after the similarity alignment (bbox-diag units)
    std::vector<Eigen::Vector3d> fittedSource; ///< #source.V: the fitted source vertex positions (target space)
    int nodes = 0;                             ///< deformation nodes used
    int rounds = 0;
    double finalEnergy = 0.0;
    std::vector<std::string> warnings;
};

/// Least-squares similarity (scale, rotation, translation; Umeyama) taking the marker positions on the
/// source onto those on the target (a pair whose vertex index is out of range uses its stored position).
/// \throws InputError with fewer than 3 pairs or nearly collinear / coincident markers (kMinMarkerSpread);
///         SolverError if non-finite.
Eigen::Matrix4d markerSimilarity(const TriMesh& source, const TriMesh& target, const MarkerSet& markers);

/// Method (ElastiFace-style, Zell & Botsch 2013): (1) similarity from the marker pairs (Umeyama, with
/// scale); (2) both meshes faired (implicit graph-Laplacian smoothing, length `fairingLength`) with the
/// marker vertices pulled to the pairs' midpoints, so the smooth shapes agree at the markers; (3) the faired
/// source fitted onto the faired target in rounds of closest points (CGAL AABB tree; pairs rejected by
/// distance and normal angle) + point-to-plane/point-to-point + marker + coverage terms, with a membrane
/// regulariser whose stiffness decreases geometrically; (4) the same node displacements applied to the
/// original source and refined against the original target (detail back); (5) read-off by closest points.
/// The linearised energy of each round is minimised by `params.solver`.
/// Stages report through `progress` with the step names "alignment", "fairing", "fitting" and
/// "correspondence" (in that order); cancellation is checked throughout.
/// A warning lists the worst marker pairs when some look inconsistent.
/// Dense target→source correspondence from marker pairs (fair, fit, read back: method step 2).
/// \pre triangle meshes; markers.size() >= 3.  \throws InputError, SolverError, Cancelled.
CorrespondenceResult computeCorrespondence(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                           const CorrespondenceParams& params = {}, const Progress& progress = {});

/// computeCorrespondence once per entry of `stiffnessEnds` (each overriding `params.stiffnessEnd`), sharing the
/// alignment, fairing, deformation model, samples and target trees; the fits run in parallel (one per thread).
/// Results in the order of `stiffnessEnds`, each as computeCorrespondence would give it.
std::vector<CorrespondenceResult> computeCorrespondences(const TriMesh& source, const TriMesh& target, const MarkerSet& markers,
                                                         const CorrespondenceParams& params,
                                                         const std::vector<double>& stiffnessEnds, const Progress& progress = {});

}  // namespace rt
