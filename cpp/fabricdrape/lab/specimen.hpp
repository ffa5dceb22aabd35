// A test specimen of the virtual textile lab: a flat rectangle of one fabric cut at a grain
// angle, with the engine's own energy terms (membrane, bending, gravity) built on it.
//
// World frame: the rest specimen lies in the horizontal plane Y = 0 (world +Y up), pattern
// (px, py) -> world (px, 0, -py), so its triangles face +Y. The specimen's length runs along
// pattern x = world X, its width along pattern y (= world -Z). Node (i, j), i along the
// length (0..nx-1), j across (0..ny-1), has index j * nx + i (make_rectangle's numbering).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/energy/bending.hpp"
#include "fabricdrape/energy/gravity.hpp"
#include "fabricdrape/energy/membrane.hpp"
#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// An immutable flat specimen with its energy terms.
class Specimen {
 public:
  /// `length_m` x `width_m` rectangle with nx x ny nodes; the warp makes `grain_angle_rad`
  /// with the specimen's length (make_rectangle). Throws InvalidInput on bad sizes.
  /// `alternating_diagonals`: make_rectangle's mesh (true, the default mesh of every drape)
  /// or the same rectangle with every quad split along the same diagonal (false).
  Specimen(const Fabric& fabric, double length_m, double width_m, int nx, int ny,
           double grain_angle_rad, bool alternating_diagonals = true);

  const ClothMesh& mesh() const { return mesh_; }
  const MembraneEnergy& membrane() const { return *membrane_; }
  const BendingEnergy& bending() const { return *bending_; }
  const GravityEnergy& gravity() const { return *gravity_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double length_m() const { return length_; }
  double width_m() const { return width_; }
  double dx_m() const { return length_ / (nx_ - 1); }  ///< node spacing along the length
  double dy_m() const { return width_ / (ny_ - 1); }   ///< node spacing across
  /// Node index of node (i, j).
  int node(int i, int j) const { return j * nx_ + i; }
  /// Flat rest positions, packed 3 * #V, m.
  const Eigen::VectorXd& rest_positions_m() const { return x_rest_; }
  /// Pattern coordinate along the length of node (i, j), m (= rest world X).
  double px(int i) const { return i * dx_m(); }
  /// Pattern coordinate across of node row j, m (rest world Z = -py).
  double py(int j) const { return j * dy_m(); }
  /// Weight of node row j in a uniform line load across the width (trapezoidal rule, the
  /// weights sum to width_m), m.
  double width_weight_m(int j) const {
    return (j == 0 || j == ny_ - 1) ? 0.5 * dy_m() : dy_m();
  }

 private:
  double length_, width_;
  int nx_, ny_;
  ClothMesh mesh_;
  std::unique_ptr<MembraneEnergy> membrane_;
  std::unique_ptr<BendingEnergy> bending_;
  std::unique_ptr<GravityEnergy> gravity_;
  Eigen::VectorXd x_rest_;
};

/// Least-squares fit z = a0 + a1 u + a2 v + a3 u^2 + a4 u v + a5 v^2 to samples (u, v, z);
/// returns a0..a5, with (u, v) measured from the samples' centroid (a3..a5 do not depend
/// on the origin). The lab reads curvatures from the node positions with it (d2z/du2 = 2 a3,
/// d2z/dudv = a4, d2z/dv2 = 2 a5), independently of the bending term's curvature operator.
Eigen::Matrix<double, 6, 1> fit_quadratic(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                                          const Eigen::VectorXd& z);

}  // namespace fabricdrape
