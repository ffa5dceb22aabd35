// The cloth's rest geometry and topology: an immutable triangle mesh that can hold several
// panels sewn together.
//
// Nodes are shared 3D points; the rest shape is stored per triangle corner, in the material
// frame of the triangle's panel (axis 1 = warp, axis 2 = weft), so a node on a seam can have
// different pattern coordinates in the two panels it joins, and no energy term ever needs the
// grain angle: it is applied once, when pattern coordinates become material coordinates.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace fabricdrape {

/// A pattern piece: its name and the direction of its warp (grainline) in the pattern plane.
struct Panel {
  std::string name;
  double grain_angle_rad = 0.0;  ///< warp direction, counter-clockwise from the pattern x axis
};

class ClothMesh {
 public:
  using Corners = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

  /// `triangles`: #F x 3 node indices, counter-clockwise in the material frame.
  /// `rest_material_m`: #F x 6, rest (warp, weft) coordinates of the three corners, m:
  ///   [u0 v0 u1 v1 u2 v2].
  /// `triangle_panel`: #F panel indices into `panels`.
  /// `pattern_uv_m`: #V x 2 pattern-plane coordinates for output (texture), m; may be empty.
  /// Throws InvalidInput (every violation at once) on out-of-range indices, repeated
  /// corners, rest triangles with area <= 1e-14 m^2 or clockwise, non-manifold edges
  /// (shared by more than two triangles), or nodes used by no triangle.
  ClothMesh(int num_nodes, Eigen::MatrixX3i triangles, Corners rest_material_m,
            std::vector<int> triangle_panel, std::vector<Panel> panels,
            Eigen::MatrixX2d pattern_uv_m = {});

  int num_nodes() const { return num_nodes_; }
  int num_triangles() const { return static_cast<int>(triangles_.rows()); }
  int num_edges() const { return static_cast<int>(edges_.rows()); }

  const Eigen::MatrixX3i& triangles() const { return triangles_; }       ///< #F x 3
  const Corners& rest_material_m() const { return rest_; }               ///< #F x 6, m
  const std::vector<int>& triangle_panel() const { return tri_panel_; }  ///< #F
  const std::vector<Panel>& panels() const { return panels_; }
  const Eigen::MatrixX2d& pattern_uv_m() const { return pattern_uv_; }    ///< #V x 2 or empty

  /// Rest area of each triangle, m^2 (#F).
  const Eigen::VectorXd& rest_area_m2() const { return area_; }
  /// Unique edges, #E x 2 node indices with e(0) < e(1).
  const Eigen::MatrixX2i& edges() const { return edges_; }
  /// The one or two triangles of each edge, #E x 2; -1 in column 1 on a boundary edge.
  const Eigen::MatrixX2i& edge_triangles() const { return edge_tris_; }
  /// Edge index of the edge opposite corner i of triangle f, #F x 3.
  const Eigen::MatrixX3i& triangle_edges() const { return tri_edges_; }
  /// Triangle across the edge opposite corner i of triangle f, or -1 on a boundary, #F x 3.
  const Eigen::MatrixX3i& triangle_neighbors() const { return tri_nbrs_; }
  /// True for nodes on a boundary edge (#V).
  const std::vector<bool>& boundary_node() const { return boundary_node_; }

  /// Rest length of each edge (#E, m), from the rest corners of (one of) its triangles.
  Eigen::VectorXd rest_edge_lengths_m() const;

  /// Lumped node masses, kg (#V): each triangle gives rho * area / 3 to each corner.
  /// `rho_kg_m2_per_panel` has one areal density per panel.
  Eigen::VectorXd lumped_masses_kg(const std::vector<double>& rho_kg_m2_per_panel) const;

 private:
  int num_nodes_;
  Eigen::MatrixX3i triangles_;
  Corners rest_;
  std::vector<int> tri_panel_;
  std::vector<Panel> panels_;
  Eigen::MatrixX2d pattern_uv_;
  Eigen::VectorXd area_;
  Eigen::MatrixX2i edges_;
  Eigen::MatrixX2i edge_tris_;
  Eigen::MatrixX3i tri_edges_;
  Eigen::MatrixX3i tri_nbrs_;
  std::vector<bool> boundary_node_;
};

/// A rectangular single-panel cloth of nx x ny nodes on a size_x_m x size_y_m pattern, its
/// warp at `grain_angle_rad` from the pattern x axis. With `alternating_diagonals` (the
/// default) the quads' diagonals alternate so no direction is favoured; otherwise every quad
/// is split along the same diagonal (used by the lab to compare meshes). Throws InvalidInput
/// for sizes <= 0 or fewer than 2 nodes per side.
ClothMesh make_rectangle(double size_x_m, double size_y_m, int nx, int ny,
                         double grain_angle_rad = 0.0, bool alternating_diagonals = true);

/// Places pattern coordinates in 3D as a horizontal sheet (world +Y up) at `height_m`,
/// centred on the origin: pattern (px, py) -> world (px - cx, height_m, cy - py), so
/// triangles counter-clockwise in the pattern face +Y. Returns #V x 3, m.
Eigen::MatrixX3d horizontal_sheet(const Eigen::MatrixX2d& pattern_uv_m, double height_m);

}  // namespace fabricdrape
