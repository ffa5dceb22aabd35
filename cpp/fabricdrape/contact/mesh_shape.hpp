// A rigid triangle-mesh body (a mannequin, a dress form, a loaded file) as an obstacle
// shape: the signed distance field of the mesh, its gradient and its Hessian, evaluated
// through a TriangleMeshTree (CGAL AABB tree) built once, in the body's own frame.
//
// Two modes, chosen from check_mesh at construction:
//
// * Solid (the mesh is watertight and consistently oriented, MeshCheck::closed_and_oriented):
//   phi is the signed distance, |phi| = |p - c| with c the closest point of the mesh, the
//   sign from the angle-weighted pseudo-normal of the closest feature (Baerentzen & Aanaes,
//   IEEE TVCG 11(3), 2005, Theorem 1; exact for a closed, oriented, self-intersection-free
//   mesh). An inside-out closed mesh (signed volume < 0) is flipped with a warning, or
//   refused if MeshShapeOptions::flip_inside_out is false.
// * Shell (any other mesh: boundary edges, non-manifold or inconsistently oriented edges):
//   no inside is defined, so the mesh is a thin shell of half thickness band_m:
//   phi = |p - c| - band_m. The cloth is kept out of the band on both sides; a mesh with a
//   small hole (a scanned body with open soles) still holds the cloth, from outside.
//
// Derivatives (both modes), with d = p - c, u = d/|d| and c on a face, edge or vertex:
//   grad phi = n, n = s u (s = sign of phi in the solid mode, +1 in the shell mode);
//   Hess phi = s (P - u u^T)/|d| = (P - n n^T)/(s |d|),
// where P = d(p - c)/dp is the projector onto the directions in which c does NOT follow p:
// P = n_f n_f^T on a face interior (then P - u u^T = 0: the Hessian is 0), P = I - t t^T
// for an edge of unit direction t (c slides along the edge), P = I at a vertex (c fixed).
// This is the distance-to-a-point / -line / -plane Hessian of the analytic shapes
// (obstacle_shape.cpp, round_core). phi is C1 off the medial surface; the Hessian jumps
// across the boundaries of the features' Voronoi regions, and is indefinite near concave
// (saddle, reflex) features, which the contact barrier's PSD projection takes care of.
// On the surface itself (|d| <= 1e-14 x the bounding-box diagonal) the normal is the
// feature's pseudo-normal and the Hessian 0, so nothing is ever NaN for finite input.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "fabricdrape/collision/triangle_mesh_tree.hpp"
#include "fabricdrape/contact/feature_grid.hpp"
#include "fabricdrape/contact/sdf_sample.hpp"
#include "fabricdrape/io/mesh_check.hpp"

namespace fabricdrape {

/// Default half thickness of the shell an open mesh is treated as, m: 2 mm. Larger than the
/// cloth's default contact offset (0.5 mm) plus barrier support (1 mm), so a node resting on
/// one side never feels the other, and small against a body (a scan's hole is bridged by
/// nothing: the band only thickens the surface that is there).
inline constexpr double kDefaultShellBand_m = 2e-3;

/// Options of MeshShape.
struct MeshShapeOptions {
  /// Half thickness of the shell for a mesh that is not closed and oriented, m; finite, > 0.
  /// Ignored (but still validated) for a closed, oriented mesh.
  double band_m = kDefaultShellBand_m;
  /// A closed, oriented mesh with signed volume < 0 (faces wound clockwise seen from
  /// outside, normals inward): flip every face and record a warning (true), or throw
  /// InvalidInput (false).
  bool flip_inside_out = true;
};

/// A triangle-mesh obstacle shape in its own frame. Immutable; copies share the tree (cheap,
/// as PosedObstacle copies its shape per time). All queries are const and thread-safe.
class MeshShape {
 public:
  /// Builds the tree over V (#V x 3, m, shape frame) and F (#F x 3 vertex indices,
  /// counter-clockwise seen from outside). Throws InvalidInput (every violation at once) for
  /// an empty mesh, non-finite coordinates, indices out of range, a band_m that is not
  /// finite and > 0, or an inside-out closed mesh when flip_inside_out is false.
  /// Degenerate faces are accepted (they are reported in warnings()).
  MeshShape(Eigen::MatrixX3d V_m, Eigen::MatrixX3i F, MeshShapeOptions options = {});

  /// The tree over the mesh in use (faces flipped if flipped()).
  const TriangleMeshTree& tree() const;
  /// check_mesh of the mesh in use (after a flip: signed_volume > 0).
  const MeshCheck& check() const;
  const MeshShapeOptions& options() const;
  /// True in the solid mode (signed distance), false in the shell mode (see the file comment).
  bool solid() const;
  /// The band subtracted from the unsigned distance: options().band_m in the shell mode, 0 in
  /// the solid mode, m.
  double band_m() const;
  /// True if the faces were re-wound because the closed mesh was inside-out.
  bool flipped() const;
  /// Human-readable notes on the mesh: shell mode and why, flip, degenerate faces.
  const std::vector<std::string>& warnings() const;
  /// Grids of the mesh's vertices (tree().V()) and edges (tree().edges()) in the shape
  /// frame, built once here for the body-vertex and body-edge barriers' broad phases
  /// (feature_grid.hpp).
  const std::shared_ptr<const PointGrid>& vertex_grid() const;
  const std::shared_ptr<const SegmentGrid>& edge_grid() const;

  /// phi(p_S), m, at a point `p_S` (m) of the shape frame. NaN for a non-finite p_S (so that
  /// the contact barrier's value() sees an inadmissible state, as with the analytic shapes).
  double distance_m(const Eigen::Vector3d& p_S) const;
  /// phi, gradient and Hessian at `p_S` (shape frame), see the file comment. Throws
  /// InvalidInput for a non-finite p_S.
  SdfSample evaluate(const Eigen::Vector3d& p_S) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace fabricdrape
