// Corner-force twisting test on the engine's energies (see twisting.hpp).
#include "fabricdrape/lab/twisting.hpp"

#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"

namespace fabricdrape {

TwistingResult twisting_test(const Fabric& fabric, const TwistingOptions& o) {
  ViolationList v("twisting test");
  v.require_positive("size_m", o.size_m, "m");
  if (o.n < 5 || o.n % 2 == 0) v.add("n", std::to_string(o.n), "must be odd and >= 5 nodes");
  if (!(o.twist > 0.0 && o.twist <= 0.1))
    v.add("twist", format_number(o.twist), "must be in (0, 0.1] rad");
  v.throw_if_any();

  const Specimen sp(fabric, o.size_m, o.size_m, o.n, o.n, 0.0);
  const int n = o.n, m = n / 2;
  const double a = o.size_m;
  const double k0 = o.twist / a;                      // 1/m
  const double P = 4.0 * fabric.C_bending()(0, 0) * k0;  // N (load scale)

  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.external_force_N = Eigen::VectorXd::Zero(3 * sp.mesh().num_nodes());
  p.external_force_N(3 * sp.node(0, 0) + 1) = P;
  p.external_force_N(3 * sp.node(n - 1, n - 1) + 1) = P;
  p.external_force_N(3 * sp.node(n - 1, 0) + 1) = -P;
  p.external_force_N(3 * sp.node(0, n - 1) + 1) = -P;
  const int c = sp.node(m, m), ex = sp.node(n - 1, m), ey = sp.node(m, n - 1);
  p.prescribed_dofs = {3 * c, 3 * c + 1, 3 * c + 2, 3 * ex + 1, 3 * ex + 2, 3 * ey + 1};
  const Eigen::VectorXd& X = sp.rest_positions_m();
  p.prescribed_values_m.resize(6);
  for (int k = 0; k < 6; ++k) p.prescribed_values_m(k) = X(p.prescribed_dofs[k]);
  StaticSolverOptions so;
  so.relative_tolerance = 1e-9;
  const StaticResult r = solve_static(p, X, so);

  std::vector<double> us, vs, zs;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (std::abs(i - m) > n / 4 || std::abs(j - m) > n / 4) continue;
      us.push_back(sp.px(i));
      vs.push_back(sp.py(j));
      zs.push_back(r.x(3 * sp.node(i, j) + 1));
    }
  const auto coef = fit_quadratic(Eigen::Map<Eigen::VectorXd>(us.data(), us.size()),
                                  Eigen::Map<Eigen::VectorXd>(vs.data(), vs.size()),
                                  Eigen::Map<Eigen::VectorXd>(zs.data(), zs.size()));
  TwistingResult res;
  res.corner_force_N = P;
  res.twist_1_m = coef(4);
  if (!(std::abs(res.twist_1_m) > 0.0))
    throw SimulationError("twisting test: the patch did not twist (zero twist in the middle)");
  res.Hs_Nm = P / (4.0 * std::abs(res.twist_1_m));
  res.newton_iterations = r.iterations;
  res.residual = r.residual;
  return res;
}

}  // namespace fabricdrape
