// Simple-shear test of a square patch on the engine's membrane energy (see shear.hpp).
#include "fabricdrape/lab/shear.hpp"

#include <algorithm>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"

namespace fabricdrape {

ShearResult shear_test(const Fabric& fabric, const ShearOptions& o) {
  ViolationList v("shear test");
  v.require_positive("size_m", o.size_m, "m");
  if (o.n < 3) v.add("n", std::to_string(o.n), "must be >= 3 nodes");
  if (!(o.gamma > 0.0 && o.gamma <= 0.05))
    v.add("gamma", format_number(o.gamma), "must be in (0, 0.05] rad");
  v.throw_if_any();

  const Specimen sp(fabric, o.size_m, o.size_m, o.n, o.n, 0.0);
  const double A = o.size_m * o.size_m;
  ShearResult res;
  double energy[2], top_force[2];
  for (int side = 0; side < 2; ++side) {
    const double g = side == 0 ? o.gamma : -o.gamma;
    StaticProblem p;
    p.internal = {&sp.membrane(), &sp.bending()};
    std::vector<double> values;
    Eigen::VectorXd x0 = sp.rest_positions_m();
    for (int j = 0; j < o.n; ++j)
      for (int i = 0; i < o.n; ++i) {
        const int nd = sp.node(i, j);
        const double shifted = sp.px(i) + g * sp.py(j);
        x0(3 * nd) = shifted;  // the affine guess is the answer; the solver confirms it
        p.prescribed_dofs.push_back(3 * nd + 1);
        values.push_back(0.0);
        if (i == 0 || j == 0 || i == o.n - 1 || j == o.n - 1) {
          p.prescribed_dofs.push_back(3 * nd);
          values.push_back(shifted);
          p.prescribed_dofs.push_back(3 * nd + 2);
          values.push_back(-sp.py(j));
        }
      }
    // Perturb the interior so that the solve has something to do.
    for (int j = 1; j + 1 < o.n; ++j)
      for (int i = 1; i + 1 < o.n; ++i) x0(3 * sp.node(i, j)) += 0.3 * g * sp.dx_m();
    p.prescribed_values_m = Eigen::Map<Eigen::VectorXd>(values.data(), values.size());
    StaticSolverOptions so;
    so.relative_tolerance = 1e-10;
    const StaticResult r = solve_static(p, x0, so);
    res.newton_iterations += r.iterations;
    res.residual = std::max(res.residual, r.residual);
    energy[side] = r.energy_J;
    double f = 0.0;  // X force of the grips on the top edge (j = n-1), corners included
    for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k) {
      const int d = p.prescribed_dofs[k];
      if (d % 3 == 0 && (d / 3) / o.n == o.n - 1) f += r.reaction_N(k);
    }
    top_force[side] = f;
  }
  res.Ds_N_per_m = (energy[0] + energy[1]) / (A * o.gamma * o.gamma);
  // The top row's X reaction is the force carried by the strip of triangles below it, whose
  // stress is uniform: N12 times its width L (N11 = 0 in simple shear), so N12 = f / L.
  res.Ds_reaction_N_per_m = (top_force[0] - top_force[1]) / (2.0 * o.gamma * o.size_m);
  return res;
}

}  // namespace fabricdrape
