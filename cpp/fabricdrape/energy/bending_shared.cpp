#include "fabricdrape/energy/bending_shared.hpp"

#include <algorithm>

namespace fabricdrape {

BendingEnergy::Shared::Shared(const BendingEnergy& energy,
                              const Eigen::Ref<const Eigen::VectorXd>& x, bool gradient)
    : energy_(energy),
      x_(x),
      gradient_(gradient),
      counter_((energy.num_interior_hinges() + kBendingChunkHinges - 1) / kBendingChunkHinges) {
  energy.check_x(x);
  energy.size_hinges(gradient, hs_);
  errors_.resize(counter_.chunks());
}

void BendingEnergy::Shared::work() {
  const size_t n = energy_.num_interior_hinges();
  counter_.take_all([&](size_t k) {
    const size_t first = k * kBendingChunkHinges, last = std::min(n, first + kBendingChunkHinges);
    try {
      energy_.eval_hinge_range(x_.data(), gradient_, hs_, first, last);
    } catch (...) {
      errors_[k] = std::current_exception();
    }
  });
}

void BendingEnergy::Shared::wait_and_rethrow() {
  work();
  counter_.wait_all();
  for (const std::exception_ptr& e : errors_)
    if (e) std::rethrow_exception(e);  // the first in hinge order, as eval_hinges throws it
}

double BendingEnergy::Shared::finish_value() {
  wait_and_rethrow();
  return energy_.value_from_hinges(hs_);
}

void BendingEnergy::Shared::finish_gradient(Eigen::Ref<Eigen::VectorXd> grad) {
  wait_and_rethrow();
  energy_.check_grad(grad);
  energy_.add_gradient_from_hinges(hs_, grad);
}

}  // namespace fabricdrape
