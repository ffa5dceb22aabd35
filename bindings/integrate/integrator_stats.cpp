// Bindings of cpp/fabricdrape/integrate/integrator_stats.hpp.
#include "fabricdrape/integrate/integrator_stats.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using fabricdrape::IntegratorStats;

void define_integrator_stats(py::module_& m) {
  py::class_<IntegratorStats>(m, "IntegratorStats", "Counters and timings of an integration.")
      .def_readonly("steps", &IntegratorStats::steps)
      .def_readonly("rhs_evals", &IntegratorStats::rhs_evals)
      .def_readonly("jacobian_evals", &IntegratorStats::jacobian_evals)
      .def_readonly("forced_jacobian_updates", &IntegratorStats::forced_jacobian_updates)
      .def_readonly("factorizations", &IntegratorStats::factorizations)
      .def_readonly("ldlt_factorizations", &IntegratorStats::ldlt_factorizations)
      .def_readonly("cholesky_failures", &IntegratorStats::cholesky_failures)
      .def_readonly("symbolic_analyses", &IntegratorStats::symbolic_analyses)
      .def_readonly("linear_solves", &IntegratorStats::linear_solves)
      .def_readonly("nonlinear_iterations", &IntegratorStats::nonlinear_iterations)
      .def_readonly("nonlinear_convergence_failures",
                    &IntegratorStats::nonlinear_convergence_failures)
      .def_readonly("error_test_failures", &IntegratorStats::error_test_failures)
      .def_readonly("inadmissible_iterates", &IntegratorStats::inadmissible_iterates)
      .def_readonly("inadmissible_predictors", &IntegratorStats::inadmissible_predictors)
      .def_readonly("newton_divergences", &IntegratorStats::newton_divergences)
      .def_readonly("newton_restarts", &IntegratorStats::newton_restarts)
      .def_readonly("newton_backtracks", &IntegratorStats::newton_backtracks)
      .def_readonly("jacobians_at_accepted_state", &IntegratorStats::jacobians_at_accepted_state)
      .def_readonly("last_step_s", &IntegratorStats::last_step_s)
      .def_readonly("last_order", &IntegratorStats::last_order)
      .def_readonly("current_time_s", &IntegratorStats::current_time_s)
      .def_readonly("forces_time_s", &IntegratorStats::forces_time_s)
      .def_readonly("jacobians_time_s", &IntegratorStats::jacobians_time_s)
      .def_readonly("factorization_time_s", &IntegratorStats::factorization_time_s)
      .def_readonly("solve_time_s", &IntegratorStats::solve_time_s);
}
