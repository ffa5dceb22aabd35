// Self-weight cantilever on the engine's energies (see cantilever.hpp).
#include "fabricdrape/lab/cantilever.hpp"

#include <algorithm>
#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/energy/gravity.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"

namespace fabricdrape {

CantileverResult cantilever_test(const Fabric& fabric, double overhang_m,
                                 double grain_angle_rad, const CantileverOptions& o) {
  ViolationList v("cantilever test");
  v.require_positive("overhang_m", overhang_m, "m");
  v.require_finite("angle", grain_angle_rad, "rad");
  v.require_non_negative("width_m", o.width_m, "m");
  if (o.n_length < 4) v.add("n_length", std::to_string(o.n_length), "must be >= 4 elements");
  if (o.n_width < 2) v.add("n_width", std::to_string(o.n_width), "must be >= 2 elements");
  if (o.load_steps < 0) v.add("load_steps", std::to_string(o.load_steps), "must be >= 0");
  v.require_positive("g_m_s2", o.g_m_s2, "m/s^2");
  v.throw_if_any();

  // A clamp made of fixed node rows acts, on this rotation-free mesh, as if it held the
  // strip half a node spacing behind its last fixed row (the last flat segment is the one
  // between the last two fixed rows): measured, the tip drop of a clamp at the last fixed row
  // is too large by 2 / n_length, as for an overhang longer by h / 2. So the last fixed row
  // is placed h / 2 beyond the clamp line, and n_length elements of h = L / (n_length + 1/2)
  // span the rest of the overhang.
  const double h = overhang_m / (o.n_length + 0.5);
  const double width = o.width_m > 0.0 ? o.width_m : overhang_m / 5.0;
  const int nx = o.n_length + 3, ny = o.n_width + 1;
  const Specimen sp(fabric, (nx - 1) * h, width, nx, ny, grain_angle_rad,
                   o.alternating_diagonals);
  const GravityEnergy gravity(sp.mesh().lumped_masses_kg({fabric.moduli().rho}),
                              Eigen::Vector3d(0.0, -o.g_m_s2, 0.0));
  const double x_clamp = 1.5 * h;  // rest X of the clamp line (rows 0, 1, 2 are fixed)

  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.loads = {&gravity};
  const Eigen::VectorXd& X = sp.rest_positions_m();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= 2; ++i)
      for (int d = 0; d < 3; ++d) p.prescribed_dofs.push_back(3 * sp.node(i, j) + d);
  p.prescribed_values_m.resize(p.prescribed_dofs.size());
  for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k)
    p.prescribed_values_m(k) = X(p.prescribed_dofs[k]);

  int steps = o.load_steps;
  const Eigen::Matrix3d CB = fabric.C_bending();
  if (steps == 0) {
    const double w = fabric.moduli().rho * o.g_m_s2 * std::pow(overhang_m, 3) /
                     std::min(CB(0, 0), CB(1, 1));
    steps = std::clamp(static_cast<int>(std::ceil(w / 4.0)), 1, 40);
  }
  StaticSolverOptions so;
  // The clamp reactions (the root moment as a couple over one element) set the force scale;
  // 1e-8 of it is far below one node's weight at the tested resolutions.
  so.relative_tolerance = 1e-8;
  StaticResult r;
  for (int attempt = 0;; ++attempt) {
    so.load_steps = steps;
    try {
      r = solve_static(p, X, so);
      break;
    } catch (const SimulationError&) {
      if (o.load_steps != 0 || attempt >= 3) throw;
      steps *= 2;
    }
  }
  double y = 0.0, x = 0.0;
  for (int j = 0; j < ny; ++j) {
    y += r.x(3 * sp.node(nx - 1, j) + 1);
    x += r.x(3 * sp.node(nx - 1, j));
  }
  CantileverResult res;
  res.tip_drop_m = -y / ny;
  res.tip_reach_m = x / ny - x_clamp;
  res.chord_angle_rad = std::atan2(res.tip_drop_m, res.tip_reach_m);
  res.newton_iterations = r.iterations;
  res.load_steps = steps;
  res.residual = r.residual;
  return res;
}

}  // namespace fabricdrape
