// Topology and orientation diagnostics of a triangle mesh, so that a mannequin can be
// checked before it is trusted for signed distances (which need a closed, consistently
// oriented surface) and a broken file can be explained in numbers.
#pragma once

#include <Eigen/Core>

namespace fabricdrape {

/// Counts describing a triangle mesh. An edge is an unordered vertex pair used by at least
/// one face; faces with a repeated index contribute no edge between the repeated vertex.
struct MeshCheck {
  int num_vertices = 0;            ///< #V
  int num_faces = 0;               ///< #F
  int num_edges = 0;               ///< distinct undirected edges
  int boundary_edges = 0;          ///< edges used by exactly one face
  int non_manifold_edges = 0;      ///< edges used by three or more faces
  /// Edges used by exactly two faces that traverse them in the same direction (one of the
  /// two faces is flipped relative to the other).
  int inconsistent_edges = 0;
  /// Faces with a repeated index or an area <= 1e-12 x (longest edge)^2 (zero area up to
  /// rounding).
  int degenerate_faces = 0;
  int unreferenced_vertices = 0;   ///< vertices used by no face
  /// Connected components of the faces, two faces being connected when they share a vertex.
  int connected_components = 0;
  /// Every edge is shared by exactly two faces (no boundary, no non-manifold edge).
  bool watertight = false;
  /// Watertight and no inconsistent edge: the precondition of the sign of
  /// TriangleMeshTree::signed_distance.
  bool closed_and_oriented = false;
  double area = 0.0;               ///< total surface area, (units of V)^2
  /// Signed enclosed volume, sum over faces of det(v0, v1, v2) / 6 (divergence theorem),
  /// (units of V)^3; > 0 for a closed mesh oriented with outward normals (counter-clockwise
  /// seen from outside). Meaningless unless closed_and_oriented.
  double signed_volume = 0.0;
};

/// Computes the MeshCheck of V (#V x 3) and F (#F x 3). Throws InvalidInput for indices out
/// of range, non-finite coordinates or an empty mesh. O(#F log #F), no geometry library.
MeshCheck check_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace fabricdrape
