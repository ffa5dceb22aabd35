// Static equilibrium by projected Newton with line search and load stepping (see .hpp).
#include "fabricdrape/sim/static_solver.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The ramped problem at one load factor, on full-size vectors.
class RampedEnergy {
 public:
  RampedEnergy(const StaticProblem& p, double lambda) : p_(p), lambda_(lambda) {}

  // Total energy, J; +inf where a term refuses the state (e.g. a collapsed triangle), so
  // that the line search backs off instead of failing.
  double value(const Eigen::VectorXd& x) const {
    double e = 0.0;
    try {
      for (const EnergyTerm* t : p_.internal) e += t->value(x);
      for (const EnergyTerm* t : p_.loads) e += lambda_ * t->value(x);
    } catch (const SimulationError&) {
      return kInf;
    }
    if (p_.external_force_N.size() > 0) e -= lambda_ * p_.external_force_N.dot(x);
    return std::isfinite(e) ? e : kInf;
  }

  // dE/dx (3 #V, N). `load_grad` receives the ramped load-term part alone (for the scale).
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::VectorXd& load_grad) const {
    g.setZero(x.size());
    load_grad.setZero(x.size());
    for (const EnergyTerm* t : p_.internal) t->add_gradient(x, g);
    for (const EnergyTerm* t : p_.loads) t->add_gradient(x, load_grad);
    load_grad *= lambda_;
    g += load_grad;
    if (p_.external_force_N.size() > 0) g -= lambda_ * p_.external_force_N;
  }

  void hessian(const Eigen::VectorXd& x, Triplets& h, bool project) const {
    h.clear();
    for (const EnergyTerm* t : p_.internal) t->add_hessian(x, h, project);
    const std::size_t n_int = h.size();
    for (const EnergyTerm* t : p_.loads) t->add_hessian(x, h, project);
    for (std::size_t k = n_int; k < h.size(); ++k)
      h[k] = Eigen::Triplet<double>(h[k].row(), h[k].col(), lambda_ * h[k].value());
  }

  double lambda() const { return lambda_; }

 private:
  const StaticProblem& p_;
  double lambda_;
};

void check_inputs(const StaticProblem& p, const Eigen::VectorXd& x0,
                  const StaticSolverOptions& o) {
  ViolationList v("static equilibrium problem");
  const Eigen::Index n = x0.size();
  if (n == 0 || n % 3 != 0)
    v.add("x0", std::to_string(n) + " values", "must be 3 * #V > 0 positions");
  if (!x0.allFinite()) v.add("x0", "non-finite value", "must be finite, m");
  if (p.internal.empty() && p.loads.empty())
    v.add("internal/loads", "no terms", "need at least one energy term");
  for (std::size_t k = 0; k < p.internal.size(); ++k)
    if (!p.internal[k]) v.add("internal[" + std::to_string(k) + "]", "null", "must be a term");
  for (std::size_t k = 0; k < p.loads.size(); ++k)
    if (!p.loads[k]) v.add("loads[" + std::to_string(k) + "]", "null", "must be a term");
  if (p.external_force_N.size() != 0 && p.external_force_N.size() != n)
    v.add("external_force_N", std::to_string(p.external_force_N.size()) + " values",
          "must be empty or " + std::to_string(n) + " values (3 * #V), N");
  else if (!p.external_force_N.allFinite())
    v.add("external_force_N", "non-finite value", "must be finite, N");
  if (static_cast<Eigen::Index>(p.prescribed_dofs.size()) != p.prescribed_values_m.size())
    v.add("prescribed_values_m", std::to_string(p.prescribed_values_m.size()) + " values",
          "must have one value per prescribed dof (" +
              std::to_string(p.prescribed_dofs.size()) + ")");
  if (!p.prescribed_values_m.allFinite())
    v.add("prescribed_values_m", "non-finite value", "must be finite, m");
  std::vector<char> seen(static_cast<std::size_t>(std::max<Eigen::Index>(n, 0)), 0);
  int bad = 0;
  for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k) {
    const int d = p.prescribed_dofs[k];
    if (d < 0 || d >= n) {
      if (bad++ < 10)
        v.add("prescribed_dofs[" + std::to_string(k) + "]", std::to_string(d),
              "must be in [0, " + std::to_string(n) + ")");
    } else if (seen[d]++) {
      if (bad++ < 10)
        v.add("prescribed_dofs[" + std::to_string(k) + "]", std::to_string(d),
              "must not repeat a dof");
    }
  }
  if (o.load_steps < 1) v.add("load_steps", std::to_string(o.load_steps), "must be >= 1");
  if (o.max_iterations < 1)
    v.add("max_iterations", std::to_string(o.max_iterations), "must be >= 1");
  if (!(o.relative_tolerance > 0.0) || !std::isfinite(o.relative_tolerance))
    v.add("relative_tolerance", format_number(o.relative_tolerance), "must be finite and > 0");
  v.require_non_negative("force_scale_N", o.force_scale_N, "N");
  if (o.max_line_search < 1)
    v.add("max_line_search", std::to_string(o.max_line_search), "must be >= 1");
  v.throw_if_any();
}

}  // namespace

StaticResult solve_static(const StaticProblem& p, const Eigen::VectorXd& x0,
                          const StaticSolverOptions& o) {
  check_inputs(p, x0, o);
  const Eigen::Index n = x0.size();
  // Free-dof numbering: free_index[d] = position among the free dofs, or -1 if prescribed.
  std::vector<int> free_index(static_cast<std::size_t>(n), 0);
  for (int d : p.prescribed_dofs) free_index[d] = -1;
  std::vector<int> free_dofs;
  free_dofs.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index d = 0; d < n; ++d)
    if (free_index[d] >= 0) {
      free_index[d] = static_cast<int>(free_dofs.size());
      free_dofs.push_back(static_cast<int>(d));
    }
  const int nf = static_cast<int>(free_dofs.size());
  const int np = static_cast<int>(p.prescribed_dofs.size());
  Eigen::VectorXd start(np);
  for (int k = 0; k < np; ++k) start(k) = x0(p.prescribed_dofs[k]);

  StaticResult r;
  r.x = x0;
  Eigen::VectorXd g(n), load_grad(n), x_prev_step = x0, x_trial(n);
  Eigen::VectorXd gf(nf), step(nf);
  Triplets trip;
  Eigen::SparseMatrix<double> K(nf, nf);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  bool analysed = false;
  double diag_max_last = 0.0;  // largest Newton-matrix diagonal seen so far, N/m

  auto free_force_max = [&](const Eigen::VectorXd& grad) {
    double m = 0.0;
    for (int i = 0; i < nf; ++i) m = std::max(m, std::abs(grad(free_dofs[i])));
    return m;
  };

  for (int s = 1; s <= o.load_steps; ++s) {
    const double lambda = static_cast<double>(s) / o.load_steps;
    const RampedEnergy E(p, lambda);
    // Secant predictor from the last two equilibria (free dofs), kept only if it does not
    // raise the energy; then the prescribed values of this step.
    Eigen::VectorXd x = r.x;
    for (int k = 0; k < np; ++k)
      x(p.prescribed_dofs[k]) = start(k) + lambda * (p.prescribed_values_m(k) - start(k));
    if (s >= 3) {
      Eigen::VectorXd pred = x;
      for (int d : free_dofs) pred(d) += r.x(d) - x_prev_step(d);
      if (E.value(pred) <= E.value(x)) x = pred;
    }
    x_prev_step = r.x;

    double energy = E.value(x);
    if (!std::isfinite(energy))
      throw SimulationError("static solver: load step " + std::to_string(s) +
                            " starts from a state the energy refuses (collapsed element or "
                            "non-finite energy)");
    double initial_free = -1.0;
    bool step_converged = false;
    double scale = 0.0, fmax = 0.0;
    for (int it = 0;; ++it) {
      E.gradient(x, g, load_grad);
      fmax = free_force_max(g);
      if (initial_free < 0.0) initial_free = fmax;
      double reaction_max = 0.0;
      for (int d : p.prescribed_dofs) reaction_max = std::max(reaction_max, std::abs(g(d)));
      scale = std::max({o.force_scale_N, load_grad.lpNorm<Eigen::Infinity>(), reaction_max,
                        p.external_force_N.size() > 0
                            ? lambda * p.external_force_N.lpNorm<Eigen::Infinity>()
                            : 0.0});
      if (scale == 0.0) scale = initial_free;
      // Rounding floor: positions are known to ~eps |x|, so forces to ~eps |x| K_max (times
      // the rounding growth of summing many element forces, measured up to ~200); no
      // iteration can go below that (e.g. membrane forces in a bending test).
      const double floor = 1000.0 * std::numeric_limits<double>::epsilon() *
                           x.lpNorm<Eigen::Infinity>() * diag_max_last;
      if (fmax <= std::max(o.relative_tolerance * scale, floor)) {
        step_converged = true;
        break;
      }
      if (it >= o.max_iterations) break;
      ++r.iterations;

      // Newton step on the free dofs. The exact Hessian is tried first (quadratic
      // convergence near a stable equilibrium, where it is positive definite); if its LDL^T
      // shows a non-positive pivot or the step is not a descent direction, the element-wise
      // PSD-projected Hessian is used, with a growing diagonal shift (a multiple of the
      // largest diagonal entry, Levenberg style) should even that factorisation fail.
      for (int i = 0; i < nf; ++i) gf(i) = g(free_dofs[i]);
      bool factored = false;
      for (int pass = o.exact_hessian_first ? 0 : 1; pass < 2 && !factored; ++pass) {
        const bool project = pass == 1 && o.project_psd;
        E.hessian(x, trip, project);
        Triplets ff;
        ff.reserve(trip.size());
        for (const auto& t : trip) {
          const int i = free_index[t.row()], j = free_index[t.col()];
          if (i >= 0 && j >= 0) ff.emplace_back(i, j, t.value());
        }
        K.setFromTriplets(ff.begin(), ff.end());
        double diag_max = 0.0;
        for (int i = 0; i < nf; ++i) diag_max = std::max(diag_max, std::abs(K.coeff(i, i)));
        if (diag_max == 0.0) diag_max = 1.0;
        diag_max_last = std::max(diag_max_last, diag_max);
        const double max_shift = pass == 0 ? 0.0 : 1e2 * diag_max;
        for (double shift = 0.0; shift <= max_shift;
             shift = shift == 0.0 ? 1e-12 * diag_max : shift * 100.0) {
          Eigen::SparseMatrix<double> Ks = K;
          if (shift > 0.0)
            for (int i = 0; i < nf; ++i) Ks.coeffRef(i, i) += shift;
          if (!analysed) {
            ldlt.analyzePattern(Ks);
            analysed = true;
          }
          ldlt.factorize(Ks);
          if (ldlt.info() != Eigen::Success) continue;
          if ((ldlt.vectorD().array() <= 0.0).any()) continue;
          step = -ldlt.solve(gf);
          if (step.allFinite() && step.dot(gf) < 0.0) {
            factored = true;
            break;
          }
        }
      }
      if (!factored) step = -gf;  // steepest descent as a last resort (scaled by search)

      // Backtracking line search on the energy (Armijo, c = 1e-4). Near convergence the
      // energy change drops below its rounding error (|E| * 1e-15); a step is then accepted
      // if it reduces the max free force instead.
      const double slope = step.dot(gf);
      double alpha = 1.0;
      bool accepted = false;
      double e_trial = kInf;
      for (int ls = 0; ls < o.max_line_search; ++ls, alpha *= 0.5) {
        x_trial = x;
        for (int i = 0; i < nf; ++i) x_trial(free_dofs[i]) += alpha * step(i);
        e_trial = E.value(x_trial);
        if (!std::isfinite(e_trial)) continue;
        if (e_trial <= energy + 1e-4 * alpha * slope) {
          accepted = true;
          break;
        }
        const double noise = 1e-14 * (std::abs(energy) + std::abs(e_trial));
        if (e_trial <= energy + noise) {
          Eigen::VectorXd gt(n), lt(n);
          E.gradient(x_trial, gt, lt);
          if (free_force_max(gt) < fmax) {
            accepted = true;
            break;
          }
        }
      }
      if (!accepted) break;  // no progress possible: reported as not converged below
      x = x_trial;
      energy = e_trial;
    }
    r.x = x;
    r.max_free_force_N = fmax;
    r.force_scale_N = scale;
    r.residual = scale > 0.0 ? fmax / scale : 0.0;
    r.energy_J = energy;
    if (!step_converged) {
      r.converged = false;
      if (o.throw_on_failure)
        throw SimulationError(
            "static solver: load step " + std::to_string(s) + " of " +
            std::to_string(o.load_steps) + " (load factor " + format_number(lambda, 4) +
            ") did not converge after " + std::to_string(r.iterations) +
            " Newton iterations in total: max free force " + format_number(fmax, 4) +
            " N = " + format_number(r.residual, 4) + " x force scale " +
            format_number(scale, 4) + " N (tolerance " + format_number(o.relative_tolerance, 3) +
            "); try more load_steps or max_iterations");
      break;
    }
    r.load_steps = s;
    r.converged = true;
  }
  r.reaction_N.resize(np);
  for (int k = 0; k < np; ++k) r.reaction_N(k) = g(p.prescribed_dofs[k]);
  return r;
}

}  // namespace fabricdrape
