// Pure-bending strip test on the engine's energies (see bending.hpp).
#include "fabricdrape/lab/bending.hpp"

#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"

namespace fabricdrape {

BendingTestResult bending_test(const Fabric& fabric, double grain_angle_rad,
                               const BendingTestOptions& o) {
  ViolationList v("bending test");
  v.require_finite("angle", grain_angle_rad, "rad");
  v.require_positive("length_m", o.length_m, "m");
  v.require_positive("width_m", o.width_m, "m");
  if (o.nx < 7) v.add("nx", std::to_string(o.nx), "must be >= 7 nodes");
  if (o.ny < 3) v.add("ny", std::to_string(o.ny), "must be >= 3 nodes");
  if (!(o.rotation > 0.0 && o.rotation <= 0.1))
    v.add("rotation", format_number(o.rotation), "must be in (0, 0.1] rad");
  v.throw_if_any();

  const Specimen sp(fabric, o.length_m, o.width_m, o.nx, o.ny, grain_angle_rad,
                   o.alternating_diagonals);
  const int nx = o.nx, ny = o.ny, im = nx / 2, jm = ny / 2;
  const double h = sp.dx_m();
  const double M = fabric.C_bending()(0, 0) * o.rotation / o.length_m;  // N*m/m

  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.external_force_N = Eigen::VectorXd::Zero(3 * sp.mesh().num_nodes());
  for (int j = 0; j < ny; ++j) {
    // Couple M * w_j per row: +f at the outer row, -f at the next one, f = M w_j / h.
    const double f = M * sp.width_weight_m(j) / h;
    p.external_force_N(3 * sp.node(0, j) + 1) += f;
    p.external_force_N(3 * sp.node(1, j) + 1) -= f;
    p.external_force_N(3 * sp.node(nx - 1, j) + 1) += f;
    p.external_force_N(3 * sp.node(nx - 2, j) + 1) -= f;
  }
  const int a = sp.node(im, jm), b = sp.node(std::min(im + nx / 4, nx - 3), jm),
            c = sp.node(im, 0);
  p.prescribed_dofs = {3 * a, 3 * a + 1, 3 * a + 2, 3 * b + 1, 3 * b + 2, 3 * c + 1};
  const Eigen::VectorXd& X = sp.rest_positions_m();
  p.prescribed_values_m.resize(6);
  for (int k = 0; k < 6; ++k) p.prescribed_values_m(k) = X(p.prescribed_dofs[k]);
  StaticSolverOptions so;
  so.relative_tolerance = 1e-9;
  const StaticResult r = solve_static(p, X, so);

  // Heights of the nodes in the middle third against their rest pattern coordinates.
  std::vector<double> us, vs, zs;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = sp.px(i);
      if (x < o.length_m / 3.0 - 1e-12 || x > 2.0 * o.length_m / 3.0 + 1e-12) continue;
      us.push_back(x);
      vs.push_back(sp.py(j));
      zs.push_back(r.x(3 * sp.node(i, j) + 1));
    }
  const auto coef = fit_quadratic(Eigen::Map<Eigen::VectorXd>(us.data(), us.size()),
                                  Eigen::Map<Eigen::VectorXd>(vs.data(), vs.size()),
                                  Eigen::Map<Eigen::VectorXd>(zs.data(), zs.size()));
  BendingTestResult res;
  res.moment_N = M;
  res.curvature_1_m = 2.0 * coef(3);
  res.twist_1_m = coef(4);
  res.lateral_curvature_1_m = 2.0 * coef(5);
  if (!(std::abs(res.curvature_1_m) > 0.0))
    throw SimulationError("bending test: the strip did not bend (zero curvature in the middle)");
  res.H_Nm = M / res.curvature_1_m;
  res.newton_iterations = r.iterations;
  res.residual = r.residual;
  return res;
}

}  // namespace fabricdrape
