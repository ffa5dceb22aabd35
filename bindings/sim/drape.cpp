// Bindings of cpp/fabricdrape/sim/scene.hpp and drape.hpp.
#include "fabricdrape/sim/drape.hpp"

#include <limits>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_drape(py::module_& m) {
  py::class_<Scene>(m, "Scene", "Simbody system: obstacle bodies + the cloth subsystem.")
      .def(py::init<std::shared_ptr<const ClothModel>, const Eigen::VectorXd&,
                    const Eigen::VectorXd&>(),
           py::arg("model"), py::arg("x0_m"), py::arg("v0_m_s") = Eigen::VectorXd(),
           py::keep_alive<1, 2>())
      .def("add_fixed_obstacle", &Scene::add_fixed_obstacle, py::arg("shape"), py::arg("X_WS"))
      .def("add_moving_obstacle", &Scene::add_moving_obstacle, py::arg("shape"), py::arg("X_WS"),
           py::arg("velocity_m_s"))
      .def_property_readonly("num_obstacles", &Scene::num_obstacles);

  py::enum_<IntegratorKind>(m, "IntegratorKind")
      .value("cvode", IntegratorKind::cvode)
      .value("implicit_euler", IntegratorKind::implicit_euler);
  py::enum_<ErrorNorm>(m, "ErrorNorm")
      .value("rms", ErrorNorm::rms)
      .value("per_node", ErrorNorm::per_node)
      .value("blended", ErrorNorm::blended);
  py::class_<CvodeOptions>(m, "CvodeOptions")
      .def(py::init<>())
      .def_readwrite("rtol", &CvodeOptions::rtol)
      .def_readwrite("atol_position_m", &CvodeOptions::atol_position_m)
      .def_readwrite("atol_velocity_m_s", &CvodeOptions::atol_velocity_m_s)
      .def_readwrite("max_step_s", &CvodeOptions::max_step_s)
      .def_readwrite("stall_step_s", &CvodeOptions::stall_step_s)
      .def_readwrite("initial_step_s", &CvodeOptions::initial_step_s)
      .def_readwrite("max_num_steps", &CvodeOptions::max_num_steps)
      .def_readwrite("max_order", &CvodeOptions::max_order)
      .def_readwrite("stability_limit_detection", &CvodeOptions::stability_limit_detection)
      .def_readwrite("restart_inadmissible_predictors",
                     &CvodeOptions::restart_inadmissible_predictors)
      .def_readwrite("predictor_restart_fraction", &CvodeOptions::predictor_restart_fraction)
      .def_readwrite("restart_refused_iterates", &CvodeOptions::restart_refused_iterates)
      .def_readwrite("backtrack_inadmissible_updates",
                     &CvodeOptions::backtrack_inadmissible_updates)
      .def_readwrite("compiled_vector_ops", &CvodeOptions::compiled_vector_ops,
                     "CVODE's vector operations compiled here, not Debian's unoptimised "
                     "SUNDIALS ones (bit for bit the same results)")
      .def_readwrite("max_nonlinear_iterations", &CvodeOptions::max_nonlinear_iterations)
      .def_readwrite("nonlinear_convergence_coefficient",
                     &CvodeOptions::nonlinear_convergence_coefficient)
      .def_readwrite("convergence_failure_step_factor",
                     &CvodeOptions::convergence_failure_step_factor)
      .def_readwrite("divergence_step_factor", &CvodeOptions::divergence_step_factor)
      .def_readwrite("error_norm", &CvodeOptions::error_norm,
                     "norm of the error and Newton tests: rms (CVODE's), per_node (largest RMS "
                     "of a node's position or velocity triple) or blended (max(rms, per_node / "
                     "10))");
  py::class_<ImplicitEulerOptions>(m, "ImplicitEulerOptions")
      .def(py::init<>())
      .def_readwrite("step_s", &ImplicitEulerOptions::step_s)
      .def_readwrite("newton_tolerance_m_s", &ImplicitEulerOptions::newton_tolerance_m_s)
      .def_readwrite("newton_rtol", &ImplicitEulerOptions::newton_rtol)
      .def_readwrite("max_newton_iterations", &ImplicitEulerOptions::max_newton_iterations);
  py::class_<DrapeOptions>(m, "DrapeOptions")
      .def(py::init<>())
      .def_readwrite("integrator", &DrapeOptions::integrator)
      .def_readwrite("cvode", &DrapeOptions::cvode)
      .def_readwrite("implicit_euler", &DrapeOptions::implicit_euler)
      .def_readwrite("check_body_start", &DrapeOptions::check_body_start,
                     "refuse a start at which a mesh body crosses the cloth's triangles")
      .def_readwrite("energy_growth_limit", &DrapeOptions::energy_growth_limit,
                     "CVODE only: refuse a converged step that adds more than this fraction of "
                     "the energy scale while every obstacle is at rest; 0 = off")
      .def_readwrite("threads", &DrapeOptions::threads,
                     "threads of the cloth's evaluations: 1 or 2; 0 = 2 on a machine with at "
                     "least two hardware threads (the trajectory does not depend on it)");
  py::class_<RestTolerances>(m, "RestTolerances")
      .def(py::init<>())
      .def_readwrite("rms_speed_m_s", &RestTolerances::rms_speed_m_s)
      .def_readwrite("max_relative_force", &RestTolerances::max_relative_force);
  py::class_<SelfContactUpkeep>(m, "SelfContactUpkeep",
                                "Self-contact Verlet list upkeep so far (counts)")
      .def_readonly("rebuilds", &SelfContactUpkeep::rebuilds, "broad phases run")
      .def_readonly("swaps", &SelfContactUpkeep::swaps,
                    "spare lists swapped back in instead of a broad phase")
      .def_readonly("near_refreshes", &SelfContactUpkeep::near_refreshes,
                    "near lists refreshed (one at each rebuild, and between them)");

  py::class_<Drape>(m, "Drape", "Time integration of a Scene.")
      .def(py::init<Scene&, DrapeOptions>(), py::arg("scene"), py::arg("options") = DrapeOptions(),
           py::keep_alive<1, 2>())
      .def("advance_to", &Drape::advance_to, py::arg("t_s"),
           py::call_guard<py::gil_scoped_release>())
      .def("advance_past", &Drape::advance_past, py::arg("t_s"),
           py::arg("t_stop_s") = std::numeric_limits<double>::infinity(),
           py::call_guard<py::gil_scoped_release>(),
           "integrate until time_s >= t_s without stopping exactly there (steps not "
           "shortened), never past t_stop_s (s), where it stops exactly")
      .def_property_readonly("time_s", &Drape::time_s)
      .def_property_readonly("x", &Drape::x, "3 #V positions, m")
      .def_property_readonly("v", &Drape::v, "3 #V velocities, m/s")
      .def("stats", &Drape::stats)
      .def_property_readonly("inadmissible_states", &Drape::inadmissible_states)
      .def_property_readonly("energy_refusals", &Drape::energy_refusals,
                             "converged steps refused by the energy guard")
      .def_property_readonly("ccd_refusals", &Drape::ccd_refusals,
                             "converged steps refused by continuous collision detection")
      .def("self_contact_upkeep", &Drape::self_contact_upkeep,
           "self-contact Verlet list upkeep so far (zeros without self-collision)")
      .def("kinetic_energy_J", &Drape::kinetic_energy_J)
      .def("rms_speed_m_s", &Drape::rms_speed_m_s)
      .def("max_relative_force", &Drape::max_relative_force)
      .def("at_rest", &Drape::at_rest, py::arg("tolerances") = RestTolerances())
      .def("obstacles", &Drape::obstacles, "obstacles posed at the current time")
      .def("obstacle_reactions_N", &Drape::obstacle_reactions_N,
           "#obstacles x 6: [force N, moment N*m about the body origin] the cloth exerts")
      .def("step_limiting_components", &Drape::step_limiting_components, py::arg("count"));
}
