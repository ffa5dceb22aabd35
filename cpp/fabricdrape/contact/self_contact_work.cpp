#include "fabricdrape/contact/self_contact_work.hpp"

#include <algorithm>
#include <limits>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

SelfContactWork::SelfContactWork(const SelfContactBarrier& barrier,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const SelfContactCandidates& c, What what, bool project_psd)
    : barrier_(barrier),
      x_(x),
      c_(c),
      what_(what),
      project_psd_(project_psd),
      chunks_((c.point_triangle.size() + c.edge_edge.size() + kSelfContactChunkPairs - 1) /
              kSelfContactChunkPairs),
      counter_(chunks_.size()) {}

void SelfContactWork::work() {
  const size_t n = c_.point_triangle.size() + c_.edge_edge.size();
  counter_.take_all([&](size_t k) {
    Chunk& ch = chunks_[k];
    const size_t first = k * kSelfContactChunkPairs;
    const size_t last = std::min(n, first + kSelfContactChunkPairs);
    try {
      if (what_ == What::value)
        ch.admissible = barrier_.pair_values(x_, c_, first, last, ch.values);
      else if (what_ == What::gradient)
        barrier_.pair_gradients(x_, c_, first, last, ch.gradients);
      else
        barrier_.pair_hessians(x_, c_, first, last, project_psd_, ch.hessian);
    } catch (...) {
      ch.error = std::current_exception();
    }
  });
}

void SelfContactWork::complete() {
  work();
  counter_.wait_all();
}

double SelfContactWork::value() {
  complete();
  if (!x_.allFinite()) return std::numeric_limits<double>::infinity();  // as the barrier's value()
  double E = 0.0;
  for (const Chunk& ch : chunks_) {
    if (ch.error) std::rethrow_exception(ch.error);
    if (!ch.admissible) return std::numeric_limits<double>::infinity();
    for (double e : ch.values) E += e;
  }
  return E;
}

void SelfContactWork::add_gradient(Eigen::Ref<Eigen::VectorXd> grad) {
  complete();
  for (const Chunk& ch : chunks_)
    if (ch.error) std::rethrow_exception(ch.error);
  for (const Chunk& ch : chunks_)
    for (const SelfContactPairGradient& g : ch.gradients)
      for (int i = 0; i < 4; ++i) grad.segment<3>(3 * g.nodes[i]) += g.grad.segment<3>(3 * i);
}

void SelfContactWork::append_hessian(Triplets& out, double factor) {
  complete();
  size_t n = 0;
  for (const Chunk& ch : chunks_) {
    if (ch.error) std::rethrow_exception(ch.error);
    n += ch.hessian.size();
  }
  out.reserve(out.size() + n);
  for (const Chunk& ch : chunks_)
    for (const auto& t : ch.hessian) out.emplace_back(t.row(), t.col(), factor * t.value());
}

}  // namespace fabricdrape
