#pragma once
#include <string>
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/mesh/character.h"
#include "core/progress.h"

namespace rt {

struct SkinTransferParams {
    double maxDistance = 0.02;      ///< a match is trusted within this distance (× target bbox diagonal)
    double maxNormalAngle = 45.0;   ///< ... and when the normals differ by at most this (degrees)
    bool inpaint = true;            ///< false: every target vertex copies its match (the closest-point baseline)
    /// Pull of an untrusted vertex towards its own (closest) match's weights in the inpainting, relative to
    /// its Laplacian degree, scaled by the normal agreement max(0, cos)^2 of the match (0: pure inpainting).
    double matchPull = 1.0;
    bool cotangent = true;          ///< cotangent Laplacian (clamped non-negative) or uniform (graph) Laplacian
    int smoothingIterations = 16;   ///< averaging passes over the inpainted vertices afterwards (0 = none)
    double smoothingStrength = 0.5; ///< blend factor of one averaging pass
    /// After the averaging, inpainted weights are raised to this power and renormalised (1 = off; loose
    /// clothing follows one bone more than a smooth blend) ...
    double sharpenPower = 2.5;
    /// ... fully where the match is at least 2 × this far from the source (× diagonal), not at all closer
    /// than this, linearly between (0: everywhere)
    double sharpenDistance = 0.0025;
    int maxInfluences = 4;          ///< kept per vertex (1..8), renormalised
};

struct SkinTransferResult {
    std::vector<std::vector<Influence>> weights;  ///< #target welded V, sorted by decreasing weight, sum 1
    std::vector<double> reliability;              ///< #target welded V: 1 trusted match, 0 inpainted
    int matched = 0;                              ///< trusted vertices (weights interpolated)
    int inpainted = 0;                            ///< vertices solved by the Laplacian
    int unreached = 0;                            ///< vertices in components without a trusted match (copied)
    std::vector<std::string> warnings;
};

/// Per target vertex: 1 if its match is trusted (distance and normal-angle thresholds), else 0.
/// The match distance is `corr.targetResidual` (bbox-diagonal units); the normal of the matched source face
/// is taken on the aligned source and on the source moved onto the target (`sourceOnTarget`); either agreeing
/// is enough.
std::vector<double> matchReliability(const TriMesh& source, const TriMesh& target, const CorrespondenceResult& corr,
                                     const SkinTransferParams& params = {});

/// Source weights interpolated barycentrically at every target vertex's match.
std::vector<std::vector<Influence>> interpolateWeights(const TriMesh& source,
                                                       const std::vector<std::vector<Influence>>& sourceWeights,
                                                       const std::vector<SurfacePoint>& points);

/// Skin weights for the target's welded surface (method step 4): trusted matches interpolate the source
/// weights, the rest are inpainted (minimal Laplacian energy with the trusted vertices as Dirichlet
/// constraints, plus a soft pull towards the untrusted match weighted by its normal agreement, per joint,
/// one sparse Cholesky factorisation); components no trusted match reaches copy
/// their (untrusted) matches. Then optional smoothing and sharpening, normalisation and the influence limit.
SkinTransferResult transferSkin(const TriMesh& source, const std::vector<std::vector<Influence>>& sourceWeights,
                                const TriMesh& target, const CorrespondenceResult& corr,
                                const SkinTransferParams& params = {}, const Progress& progress = {});

/// Writes welded-surface weights onto the character's meshes (every original vertex takes the weights of
/// its welded vertex).
void applyWeldedWeights(Character& character, const WeldedSurface& surface,
                        const std::vector<std::vector<Influence>>& weights);

}  // namespace rt
