#pragma once
// Each original vertex reads its own part's weights (issue 12, point 4): a source made of parts that meet
// along a seam (a limb as its own mesh, layered pieces sharing an edge) is welded into one surface for the
// correspondence, but its seam's copies may carry different weights, one set per part. Where a target
// vertex's match touches such a seam, each of its own copies reads the weights of the source mesh that its
// own mesh corresponds to.
#include <vector>

#include "core/correspondence/correspondence.h"
#include "core/mesh/character.h"

namespace rt {

/// The share of a target mesh's matches that must lie on one source mesh for the target mesh to be taken as
/// that mesh's counterpart piece (readOwnPartWeights). A single mesh over a source of two pieces has 57-62 %
/// on the larger one (m_pants, f_dress onto m_naked split at the hips); the pieces of another character cut
/// at the hips have 97-100 % on their counterparts.
constexpr double kOwnMeshShare = 0.9;

/// The vertices of `mesh` marked in `none` take their neighbours' weights, edge by edge inwards from the others
/// (fillFromOutside, weight_touchup.h), over the welded surface (`weldedOf`: per vertex of `mesh` its welded
/// vertex, or -1): the copies of one position, split in the mesh by a UV or normal seam, are one vertex with the
/// neighbours of all, and all take what it takes, limited to `maxInfluences`. A vertex the others do not reach,
/// or reaches only from vertices without weights, keeps its weights. Returns how many took weights.
int fillAcrossCopies(Mesh& mesh, const std::vector<int>& weldedOf, const std::vector<char>& none, int maxInfluences);

/// `target` (rigged already: its weights from the welded target surface) is changed where a trusted target
/// vertex (`reliability` > 0, per welded target vertex) is matched (`corr`, onto the welded source surface)
/// to a face with a corner whose source copies differ in weight between meshes: each original copy of it in
/// target mesh m then interpolates the weights of the copies in source mesh s(m) (the source mesh most of m's
/// matches lie on; a corner with no copy there keeps its welded weights), limited to `maxInfluences`.
/// Then a target mesh whose matches lie on s(m) for at least kOwnMeshShare of them (a piece of its own, as the
/// source's pieces are) keeps only the joints that weigh on s(m), renormalised: a piece cut elsewhere than the
/// source's does not take the neighbouring piece's joints where its matches cross the seam; a vertex left with none
/// of them (the piece cut above the source's seam) takes its own piece's neighbours' weights, from those that kept
/// some inwards, the copies of one position alike.
/// Nothing changes when no source seam has differing copies. Returns the number of vertices changed.
int readOwnPartWeights(Character& target, const WeldedSurface& targetSurface, const Character& source,
                       const WeldedSurface& sourceSurface, const CorrespondenceResult& corr,
                       const std::vector<double>& reliability, int maxInfluences);

}  // namespace rt
