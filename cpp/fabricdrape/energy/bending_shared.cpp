#include "fabricdrape/energy/bending_shared.hpp"

#include <algorithm>
#include <string>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"


namespace fabricdrape {

BendingEnergy::Shared::Shared(const BendingEnergy& energy,
                              const Eigen::Ref<const Eigen::VectorXd>& x, bool gradient)
    : energy_(energy), x_(x), gradient_(gradient) {
  energy.check_x(x);
  energy.size_hinges(gradient, hs_);
  chunks_ = (energy.num_interior_hinges() + kBendingChunkHinges - 1) / kBendingChunkHinges;
  errors_.resize(chunks_);
}

void BendingEnergy::Shared::work() {
  const size_t n = energy_.num_interior_hinges();
  for (size_t k = next_.fetch_add(1, std::memory_order_relaxed); k < chunks_;
       k = next_.fetch_add(1, std::memory_order_relaxed)) {
    const size_t first = k * kBendingChunkHinges, last = std::min(n, first + kBendingChunkHinges);
    try {
      energy_.eval_hinge_range(x_.data(), gradient_, hs_, first, last);
    } catch (...) {
      errors_[k] = std::current_exception();
    }
    done_.fetch_add(1, std::memory_order_release);  // this chunk's writes before the count
  }
}

void BendingEnergy::Shared::wait_and_rethrow() {
  // Only chunks another thread has taken are missing (this one drained the counter), and
  // that thread is evaluating them: a short wait.
  for (int spins = 0; done_.load(std::memory_order_acquire) < chunks_; ++spins)
    spin_pause(spins);
  for (const std::exception_ptr& e : errors_)
    if (e) std::rethrow_exception(e);  // the first in hinge order, as eval_hinges throws it
}

double BendingEnergy::Shared::finish_value() {
  work();
  wait_and_rethrow();
  return energy_.value_from_hinges(hs_);
}

void BendingEnergy::Shared::finish_gradient(Eigen::Ref<Eigen::VectorXd> grad) {
  work();
  wait_and_rethrow();
  if (grad.size() != x_.size())
    throw InvalidInput("bending energy", {Violation{"grad", std::to_string(grad.size()) + " entries",
                                                    "must match x (" + std::to_string(x_.size()) + ")"}});
  energy_.add_gradient_from_hinges(hs_, grad);
}

}  // namespace fabricdrape
