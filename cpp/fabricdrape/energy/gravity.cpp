// Gravity on lumped masses: value, gradient and (empty) Hessian.
#include "fabricdrape/energy/gravity.hpp"

#include <cmath>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

GravityEnergy::GravityEnergy(Eigen::VectorXd masses_kg, const Eigen::Vector3d& g_m_s2)
    : m_(std::move(masses_kg)), g_(g_m_s2), total_mass_(0.0) {
  ViolationList v("gravity energy");
  if (m_.size() == 0) v.add("masses_kg", "0 values", "must have one mass per node");
  int bad = 0;
  for (Eigen::Index i = 0; i < m_.size(); ++i)
    if (!(std::isfinite(m_(i)) && m_(i) >= 0.0) && bad++ < 10)
      v.require_non_negative("masses_kg[" + std::to_string(i) + "]", m_(i), "kg");
  if (bad > 10) v.add("masses_kg", std::to_string(bad) + " bad values", "only the first 10 are listed");
  for (int k = 0; k < 3; ++k) v.require_finite("g_m_s2[" + std::to_string(k) + "]", g_(k), "m/s^2");
  v.throw_if_any();
  total_mass_ = m_.sum();
}

void GravityEnergy::check_positions(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * m_.size())
    throw InvalidInput("gravity energy",
                       {{"x", std::to_string(x.size()) + " values",
                         "must have 3 * #V = " + std::to_string(3 * m_.size()) + " values"}});
  if (!x.allFinite()) {
    Eigen::Index i = 0;
    while (std::isfinite(x(i))) ++i;
    throw InvalidInput("gravity energy", {{"x[" + std::to_string(i) + "]",
                                           format_number(x(i)) + " m", "positions must be finite"}});
  }
}

double GravityEnergy::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_positions(x);
  double E = 0.0;
  for (Eigen::Index i = 0; i < m_.size(); ++i)
    E -= m_(i) * (g_(0) * x(3 * i) + g_(1) * x(3 * i + 1) + g_(2) * x(3 * i + 2));
  return E;
}

void GravityEnergy::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> grad) const {
  check_positions(x);
  if (grad.size() != x.size())
    throw InvalidInput("gravity energy",
                       {{"grad", std::to_string(grad.size()) + " values",
                         "must have 3 * #V = " + std::to_string(x.size()) + " values"}});
  for (Eigen::Index i = 0; i < m_.size(); ++i) grad.segment<3>(3 * i) -= m_(i) * g_;
}

void GravityEnergy::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets&,
                                bool) const {
  check_positions(x);
}

}  // namespace fabricdrape
