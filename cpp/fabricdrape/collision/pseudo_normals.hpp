// Angle-weighted pseudo-normals of a triangle mesh: one per face, edge and vertex, such
// that for a closed, consistently oriented mesh the sign of (p - c) . n_feature, where c is
// the closest point to p and n_feature the pseudo-normal of the feature holding c, tells
// outside (> 0) from inside (< 0) (Baerentzen & Aanaes, "Signed distance computation using
// the angle weighted pseudonormal", IEEE TVCG 11(3), 2005, Theorem 1).
#pragma once

#include <Eigen/Core>

namespace fabricdrape {

/// Unit pseudo-normals and the edge topology they need. Built once from V, F.
struct PseudoNormals {
  Eigen::MatrixX3d face;    ///< #F x 3 unit face normals, (b - a) x (c - a) / |.|; 0 if degenerate
  /// #E x 2 undirected edges, e(0) < e(1), sorted lexicographically.
  Eigen::MatrixX2i edges;
  /// #E x 3 unit edge pseudo-normals: the normalized sum of the normals of the faces using
  /// the edge (Baerentzen & Aanaes 2005, sec. 3: each face weighted by the angle pi).
  Eigen::MatrixX3d edge;
  /// #F x 3: edge index of the edge opposite corner k of face f.
  Eigen::MatrixX3i triangle_edges;
  /// #V x 3 unit vertex pseudo-normals: normalized sum over incident faces of
  /// alpha_i n_i, alpha_i the face's interior angle at the vertex (Baerentzen & Aanaes 2005,
  /// eq. 2; Thuermer & Wuethrich 1998). 0 for unused vertices.
  Eigen::MatrixX3d vertex;
};

/// Computes the pseudo-normals of V (#V x 3) and F (#F x 3, indices already validated).
/// Degenerate faces get a zero normal and add nothing to their edges and vertices.
PseudoNormals compute_pseudo_normals(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace fabricdrape
