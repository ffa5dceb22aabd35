#include "fabricdrape/diagnostics/cvode_check.hpp"

#include <algorithm>
#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/integrate/cvode_integrator.hpp"
#include "fabricdrape/integrate/sundials_info.hpp"

namespace fabricdrape {
namespace {

// m x'' = -k x with m = 1 kg, k = omega^2 N/m: F = -k x, K = -k, C = 0.
class Oscillator : public SecondOrderProblem {
 public:
  explicit Oscillator(double k) : k_(k) {}
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    F(0) = -k_ * x(0);
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>&,
                              const Eigen::Ref<const Eigen::VectorXd>&,
                              Eigen::SparseMatrix<double>& K,
                              Eigen::SparseMatrix<double>& C) override {
    K.resize(1, 1);
    K.setZero();
    K.insert(0, 0) = -k_;
    C.resize(1, 1);
    C.setZero();
    return ForceStatus::ok;
  }
  bool jacobians_symmetric() const override { return true; }

 private:
  double k_;
};

}  // namespace

OscillatorCheck check_cvode_oscillator(double omega, double t_end, double rtol) {
  ViolationList v("CVODE oscillator check");
  v.require_positive("omega_rad_s", omega, "rad/s");
  v.require_positive("t_end_s", t_end, "s");
  v.require_positive("rtol", rtol, "");
  v.throw_if_any();
  Oscillator problem(omega * omega);
  CvodeOptions opts;
  opts.rtol = rtol;
  opts.atol_position_m = rtol * 1e-2;
  opts.atol_velocity_m_s = rtol * 1e-2 * omega;
  CvodeIntegrator cvode(problem, 0.0, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1), opts);
  OscillatorCheck out{};
  out.max_abs_error_m = 0.0;
  for (int i = 1; i <= 20; ++i) {
    const double t = t_end * i / 20.0;
    cvode.advance_to(t);
    out.max_abs_error_m = std::max(out.max_abs_error_m, std::fabs(cvode.x()(0) - std::cos(omega * t)));
  }
  out.x_m = cvode.x()(0);
  out.expected_x_m = std::cos(omega * t_end);
  out.stats = cvode.stats();
  out.sundials_version = sundials_version();
  return out;
}

}  // namespace fabricdrape
