// Uniform grids over the contact features of a rigid body (its points, its segments), in the
// body's own frame, for the broad phases of body_vertex_contact.hpp and body_edge_contact.hpp.
//
// Why a grid of the body, not of the cloth: the body is rigid, so in its own frame its
// features never move and the grid is built once per shape (MeshShape builds its grids at
// construction), while the cloth's few hundred to few thousand triangles and edges are
// looked up in it at every evaluation after being carried into the body's frame. Rebuilding
// a grid of a mannequin's 45,800 edges at every evaluation was measured at 29 % of a shawl
// drape's time (perf, 0.6 s simulated).
//
// Cells are cubes of edge h: at least `min_cell_m`, at least the mean segment length (so a
// segment meets few cells), at least the edge of a cube holding one feature on average in
// the features' box, then enlarged until there are at most 2 n + 8 cells. Any h gives the
// same query answers; h only sets the cost.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace fabricdrape {

/// The layout shared by the two grids: cell (i, j, k) spans lo + [i, i+1) h etc.
struct GridLayout {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  double h = 1.0;
  std::array<int, 3> dims{{0, 0, 0}};

  /// The layout for features spanning [lo, hi] (m), n of them (> 0), mean length mean_m.
  static GridLayout fit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double n,
                        double mean_m, double min_cell_m);
  size_t num_cells() const { return static_cast<size_t>(dims[0]) * dims[1] * dims[2]; }
  int cell(int i, int j, int k) const { return (k * dims[1] + j) * dims[0] + i; }
  /// The index range [i0, i1] per axis of the cells meeting [blo, bhi]; false if the box
  /// misses the grid.
  bool range(const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi, int (&i0)[3], int (&i1)[3]) const {
    for (int a = 0; a < 3; ++a) {
      const double l = std::floor((blo[a] - lo[a]) / h), u = std::floor((bhi[a] - lo[a]) / h);
      if (u < 0 || l > dims[a] - 1) return false;
      i0[a] = static_cast<int>(std::max(l, 0.0));
      i1[a] = static_cast<int>(std::min(u, static_cast<double>(dims[a] - 1)));
    }
    return true;
  }
  /// Calls f(cell index) for every cell meeting [blo, bhi].
  template <class Fn>
  void for_each_cell(const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi, Fn&& f) const {
    int i0[3], i1[3];
    if (!range(blo, bhi, i0, i1)) return;
    for (int kz = i0[2]; kz <= i1[2]; ++kz)
      for (int ky = i0[1]; ky <= i1[1]; ++ky)
        for (int kx = i0[0]; kx <= i1[0]; ++kx) f(cell(kx, ky, kz));
  }
};

/// A grid of points (P x 3, m). Immutable.
class PointGrid {
 public:
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  PointGrid() = default;  ///< no points
  /// Points must be finite (checked by the callers that build grids from user input).
  PointGrid(const Points& P, double min_cell_m);

  int num_points() const { return static_cast<int>(cell_point_.size()); }
  /// Calls f(point index) for every point inside the closed box [blo, bhi] (grid frame).
  template <class Fn>
  void for_each_in_box(const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi, Fn&& f) const {
    if (cell_point_.empty()) return;
    layout_.for_each_cell(blo, bhi, [&](int c) {
      for (int at = cell_start_[c]; at < cell_start_[c + 1]; ++at) {
        const double* p = &cell_xyz_[3 * static_cast<size_t>(at)];
        if (p[0] >= blo[0] && p[0] <= bhi[0] && p[1] >= blo[1] && p[1] <= bhi[1] &&
            p[2] >= blo[2] && p[2] <= bhi[2])
          f(cell_point_[at]);
      }
    });
  }

 private:
  GridLayout layout_;
  std::vector<int> cell_start_;   // points of cell c: cell_point_[cell_start_[c] ...)
  std::vector<int> cell_point_;
  std::vector<double> cell_xyz_;  // their coordinates in cell order (locality)
};

/// A grid of the segments P(E(q, 0)) - P(E(q, 1)) (P x 3, m; E x 2 row indices, in range),
/// each entered in every cell its box meets; zero-length segments are left out. Immutable.
class SegmentGrid {
 public:
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  SegmentGrid() = default;  ///< no segments
  SegmentGrid(const Points& P, const Eigen::MatrixX2i& E, double min_cell_m);

  int num_segments() const { return static_cast<int>(box_lo_.rows()); }
  /// Calls f(segment index) once for every segment whose box meets the closed box
  /// [blo, bhi] (grid frame). `seen` (one int per segment, none equal to `stamp` before the
  /// call) marks the segments reported; pass a new stamp per query.
  template <class Fn>
  void for_each_in_box(const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi,
                       std::vector<int>& seen, int stamp, Fn&& f) const {
    if (cell_seg_.empty()) return;
    layout_.for_each_cell(blo, bhi, [&](int c) {
      for (int at = cell_start_[c]; at < cell_start_[c + 1]; ++at) {
        const int q = cell_seg_[static_cast<size_t>(at)];
        if (seen[static_cast<size_t>(q)] == stamp) continue;
        if (box_lo_(q, 0) <= bhi[0] && box_hi_(q, 0) >= blo[0] && box_lo_(q, 1) <= bhi[1] &&
            box_hi_(q, 1) >= blo[1] && box_lo_(q, 2) <= bhi[2] && box_hi_(q, 2) >= blo[2]) {
          seen[static_cast<size_t>(q)] = stamp;
          f(q);
        }
      }
    });
  }

 private:
  GridLayout layout_;
  std::vector<int> cell_start_;  // segments of cell c: cell_seg_[cell_start_[c] ...)
  std::vector<int> cell_seg_;
  Points box_lo_, box_hi_;       // each segment's box (#E x 3)
};

}  // namespace fabricdrape
