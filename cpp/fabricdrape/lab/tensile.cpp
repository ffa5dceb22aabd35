// Strip tensile test on the engine's membrane and bending energies (see tensile.hpp).
#include "fabricdrape/lab/tensile.hpp"

#include <algorithm>
#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"

namespace fabricdrape {

TensileResult tensile_test(const Fabric& fabric, double grain_angle_rad,
                           const TensileOptions& o) {
  ViolationList v("tensile test");
  v.require_finite("angle", grain_angle_rad, "rad");
  v.require_positive("length_m", o.length_m, "m");
  v.require_positive("width_m", o.width_m, "m");
  if (o.nx < 3) v.add("nx", std::to_string(o.nx), "must be >= 3 nodes");
  if (o.ny < 3) v.add("ny", std::to_string(o.ny), "must be >= 3 nodes");
  if (!(o.strain > 0.0 && o.strain <= 0.05))
    v.add("strain", format_number(o.strain), "must be in (0, 0.05]");
  v.throw_if_any();

  const Specimen sp(fabric, o.length_m, o.width_m, o.nx, o.ny, grain_angle_rad);
  const double L = o.length_m, W = o.width_m;
  const int jm = o.ny / 2, im = o.nx / 2;
  TensileResult res;
  double N[2], lat[2], slide[2];
  for (int side = 0; side < 2; ++side) {
    const double e = side == 0 ? o.strain : -o.strain;
    StaticProblem p;
    p.internal = {&sp.membrane(), &sp.bending()};
    std::vector<double> values;
    for (int j = 0; j < o.ny; ++j)
      for (int i = 0; i < o.nx; ++i) {
        const int n = sp.node(i, j);
        p.prescribed_dofs.push_back(3 * n + 1);  // out of plane locked
        values.push_back(0.0);
        if (i == 0 || i == o.nx - 1) {
          p.prescribed_dofs.push_back(3 * n);  // axial only
          values.push_back(i == 0 ? 0.0 : L * (1.0 + e));
        }
        if (i == 0 && j == jm) {
          p.prescribed_dofs.push_back(3 * n + 2);  // lateral rigid translation
          values.push_back(sp.rest_positions_m()(3 * n + 2));
        }
      }
    p.prescribed_values_m = Eigen::Map<Eigen::VectorXd>(values.data(), values.size());
    // Start from the affine stretch (X scaled), which is close to the answer.
    Eigen::VectorXd x0 = sp.rest_positions_m();
    for (int n = 0; n < sp.mesh().num_nodes(); ++n) x0(3 * n) *= 1.0 + e;
    StaticSolverOptions so;
    so.relative_tolerance = 1e-10;
    const StaticResult r = solve_static(p, x0, so);
    res.newton_iterations += r.iterations;
    res.residual = std::max(res.residual, r.residual);
    double force = 0.0;  // X reaction at the pulled end: the force the grip exerts
    for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k) {
      const int d = p.prescribed_dofs[k];
      if (d % 3 == 0 && (d / 3) % o.nx == o.nx - 1) force += r.reaction_N(k);
    }
    N[side] = force / W;
    // Width at mid-length from the two edge nodes (world Z = -py).
    const double w = r.x(3 * sp.node(im, 0) + 2) - r.x(3 * sp.node(im, o.ny - 1) + 2);
    lat[side] = w / W - 1.0;
    // Lateral slide of the pulled end's middle node over the length: the shear of the axis.
    slide[side] = (r.x(3 * sp.node(o.nx - 1, jm) + 2) - r.x(3 * sp.node(0, jm) + 2)) / L;
  }
  res.D_N_per_m = (N[0] - N[1]) / (2.0 * o.strain);
  res.nu = -(lat[0] - lat[1]) / (2.0 * o.strain);
  res.shear_coupling = (slide[0] - slide[1]) / (2.0 * o.strain);
  return res;
}

}  // namespace fabricdrape
