// A self-check of the CVODE build: an undamped harmonic oscillator x'' = -omega^2 x
// integrated by CvodeIntegrator (BDF, Newton, the reduced sparse direct solve) and compared
// with the closed form x(t) = x0 cos(omega t) + v0/omega sin(omega t).
#pragma once

#include <string>

#include "fabricdrape/integrate/integrator_stats.hpp"

namespace fabricdrape {

struct OscillatorCheck {
  double x_m;                 ///< CVODE's x(t_end), m
  double expected_x_m;        ///< closed form, m
  double max_abs_error_m;     ///< largest |x - exact| over 20 sample times, m
  IntegratorStats stats;      ///< steps, evaluations, factorisations
  std::string sundials_version;
};

/// Integrates the oscillator (omega in rad/s, x0 = 1 m, v0 = 0) to t_end_s with rtol.
OscillatorCheck check_cvode_oscillator(double omega_rad_s, double t_end_s, double rtol = 1e-8);

}  // namespace fabricdrape
