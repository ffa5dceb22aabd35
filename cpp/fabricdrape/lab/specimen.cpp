// Specimen construction and the quadratic surface fit (see specimen.hpp).
#include "fabricdrape/lab/specimen.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace fabricdrape {

Specimen::Specimen(const Fabric& fabric, double length_m, double width_m, int nx, int ny,
                   double grain_angle_rad, bool alternating_diagonals)
    : length_(length_m),
      width_(width_m),
      nx_(nx),
      ny_(ny),
      mesh_(make_rectangle(length_m, width_m, nx, ny, grain_angle_rad, alternating_diagonals)) {
  membrane_ = std::make_unique<MembraneEnergy>(mesh_, std::vector<Eigen::Matrix3d>{
                                                          fabric.C_membrane()});
  bending_ = std::make_unique<BendingEnergy>(mesh_, std::vector<Eigen::Matrix3d>{
                                                        fabric.C_bending()});
  gravity_ = std::make_unique<GravityEnergy>(mesh_.lumped_masses_kg({fabric.moduli().rho}));
  x_rest_.resize(3 * mesh_.num_nodes());
  const Eigen::MatrixX2d& uv = mesh_.pattern_uv_m();
  for (int v = 0; v < mesh_.num_nodes(); ++v) x_rest_.segment<3>(3 * v) << uv(v, 0), 0.0, -uv(v, 1);
}

Eigen::Matrix<double, 6, 1> fit_quadratic(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                                          const Eigen::VectorXd& z) {
  // Centred coordinates for conditioning; the second-order coefficients do not depend on
  // the origin.
  const double uc = u.mean(), vc = v.mean();
  Eigen::MatrixXd A(u.size(), 6);
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    const double a = u(k) - uc, b = v(k) - vc;
    A.row(k) << 1.0, a, b, a * a, a * b, b * b;
  }
  return A.colPivHouseholderQr().solve(z);
}

}  // namespace fabricdrape
