#pragma once
#include <Eigen/Core>
#include <vector>

namespace rt {

/// The parts of a triangle soup: pieces that are one surface (joined across UV / normal seams) but stay
/// apart where they only touch (a sleeve end on an arm, boxes of a box character, a layer lying on a body).
struct MeshParts {
    std::vector<int> partOfFace;    ///< #F: part of each face
    std::vector<int> partOfVertex;  ///< #V: part of each vertex (-1: no face uses it)
    int count = 0;                  ///< parts, numbered in order of their first face
};

/// Two faces are in one part when they share a vertex index (one vertex has one weight set), or share an
/// edge by position (`positionOf` equal at both ends) that is manifold by position: exactly two faces use
/// it (a seam; also the rim of a zero-thickness double-sided sheet, but not one face lying on another with
/// the same winding). Coincident duplicate faces (same three
/// positions) count once: an edge used by exactly two such classes joins the faces of one with the faces of
/// the other that run along it the opposite way, when that pairs every face with exactly one other (the two
/// sides of a double-sided sheet across a seam; not two coincident caps of touching boxes, whose windings
/// are opposite). An edge with three or more classes (a rim touching a surface), or faces sharing only a
/// position vertex, join nothing. Faces degenerate by position join by index only. Scale-free: only
/// `positionOf` (a weld) decides what coincides.
/// \pre F is #F×3 indices into 0..#positionOf-1.
MeshParts findMeshParts(const Eigen::MatrixX3i& F, const std::vector<int>& positionOf);

}  // namespace rt
