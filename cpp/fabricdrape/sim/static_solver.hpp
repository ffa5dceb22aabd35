// Static equilibrium of the cloth: the minimiser of a sum of EnergyTerms minus the work of a
// constant external force, with some degrees of freedom prescribed.
//
// Newton's method on the free dofs with the exact Hessian where it is positive definite and
// otherwise the element-wise PSD-projected Hessian (positive semi-definite, so the step is a
// descent direction; projection alone converges only linearly, measured: a sagging strip
// stalled after hundreds of iterations), a sparse
// LDL^T factorisation (Eigen SimplicialLDLT) with a growing diagonal shift when it fails,
// and a backtracking (Armijo) line search on the total energy. Large deformations are
// reached by load stepping: the "load" terms, the external force and the prescribed values
// are ramped in equal increments of a load factor lambda = k / N, each step starting from the
// previous equilibrium.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// The equilibrium problem. Positions are packed, 3 * #V, m (see energy_term.hpp).
/// Terms are borrowed: they must outlive the solve.
struct StaticProblem {
  /// Terms that are not ramped (membrane, bending): E_int(x), J.
  std::vector<const EnergyTerm*> internal;
  /// Terms scaled by the load factor lambda (gravity): lambda * E_load(x), J.
  std::vector<const EnergyTerm*> loads;
  /// Constant external force (3 * #V, N), scaled by lambda; empty means none. Its potential
  /// is -lambda f . x.
  Eigen::VectorXd external_force_N;
  /// Indices into x of the prescribed dofs (each once).
  std::vector<int> prescribed_dofs;
  /// Final values of the prescribed dofs (same length as prescribed_dofs), m. The values at
  /// lambda = 0 are those of the initial positions x0; they move linearly with lambda.
  Eigen::VectorXd prescribed_values_m;
};

/// Options of solve_static. Defaults suit cloth problems in SI units.
struct StaticSolverOptions {
  /// Number of equal load increments (>= 1).
  int load_steps = 1;
  /// Newton iterations allowed per load step (>= 1).
  int max_iterations = 100;
  /// Convergence: max |free-dof force| <= relative_tolerance * force scale, where the force
  /// scale is the largest of (a) force_scale_N, (b) max |lambda f_ext|, (c) max |lambda
  /// dE_load/dx| (the heaviest node weight under gravity), (d) max |reaction| on the
  /// prescribed dofs at the current iterate (the force that drives a displacement-controlled
  /// test). If all four are 0, the max free force at the start of the step is used, so the
  /// criterion is then a relative decrease. A step also counts as converged when the max
  /// free force is below the rounding floor 1000 eps |x|_max K_max (eps the machine epsilon,
  /// K_max the largest diagonal of the Newton matrices so far): forces cannot be resolved
  /// more finely than positions are (membrane forces in a small-load bending test).
  double relative_tolerance = 1e-9;
  /// Lower bound of the force scale, N (>= 0).
  double force_scale_N = 0.0;
  /// Backtracking halvings allowed per Newton step (>= 1).
  int max_line_search = 40;
  /// Try the exact Hessian first in every iteration (quadratic convergence near a stable
  /// equilibrium); fall back to the projected one when it is not positive definite.
  bool exact_hessian_first = true;
  /// Project element Hessians to PSD in the fallback (recommended: without it Newton may go
  /// uphill far from equilibrium).
  bool project_psd = true;
  /// Throw SimulationError when a load step does not converge (else return converged=false).
  bool throw_on_failure = true;
};

/// Outcome of solve_static.
struct StaticResult {
  Eigen::VectorXd x;  ///< 3 * #V, m: equilibrium (or last iterate)
  bool converged = false;
  int iterations = 0;        ///< Newton iterations summed over all load steps
  int load_steps = 0;        ///< load steps completed
  double residual = 0.0;     ///< max |free force| / force scale at the end (dimensionless)
  double max_free_force_N = 0.0;  ///< max |free-dof force| at the end, N
  double force_scale_N = 0.0;     ///< the force scale of the convergence test at the end, N
  double energy_J = 0.0;          ///< total energy E_int + E_load - f_ext . x at the end, J
  /// Force the supports exert on the cloth at each prescribed dof (prescribed_dofs order),
  /// N: dE/dx - f_ext, so that internal + external + support forces balance.
  Eigen::VectorXd reaction_N;
};

/// Finds the equilibrium from initial positions `x0` (3 * #V, m). Throws InvalidInput (all
/// violations at once) for inconsistent sizes, repeated or out-of-range dofs, non-finite
/// values or bad options; SimulationError (naming the load step, iteration and residual) when
/// a step does not converge and options.throw_on_failure, or when no descent is possible.
StaticResult solve_static(const StaticProblem& problem, const Eigen::VectorXd& x0,
                          const StaticSolverOptions& options = {});

}  // namespace fabricdrape
