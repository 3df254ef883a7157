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
/// edge by position (`positionOf` equal at both ends) where they bound the same surface:
/// - exactly two faces use the edge (a seam; also the rim of a zero-thickness double-sided sheet, but not
///   one face lying on another with the same winding): they are joined;
/// - three or more (touching solids, a rim on a surface, coincident caps of touching boxes): sorted around
///   the edge, two neighbours are joined when the wedge between them is inside one solid by their winding
///   (each faces away from it). Coincident faces of opposite winding leave an empty wedge between them
///   (two boxes face to face stay apart, each keeping its own cap; a double-sided sheet's two sides pair
///   with their own sides across a seam). Coincident faces of the same winding (a layer lying on a
///   surface) cannot be told apart: that edge joins nothing, nor does one whose faces are slivers along it.
/// Faces sharing only a position (not an edge) are not joined; faces degenerate by position join by index
/// only. Scale-free: `positionOf` (a weld) decides what coincides; angles need no tolerance.
/// \pre F is #F×3 indices into 0..#positionOf-1; P is #positions×3, P.row(positionOf[v]) vertex v's position.
MeshParts findMeshParts(const Eigen::MatrixX3i& F, const std::vector<int>& positionOf, const Eigen::MatrixX3d& P);

}  // namespace rt
