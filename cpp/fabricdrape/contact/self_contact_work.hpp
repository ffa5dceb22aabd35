// One self-contact evaluation (the barrier's value, gradient or Hessian over a candidate
// list) shared out between the two threads of a TaskPair.
//
// In Example 1 with self-collision the pairs' gradient was 72 % of the calling thread's
// part of a force evaluation, while the helper's part (bending) took 45 % as long, and the
// pairs' value likewise outweighed bending in the energy guard (docs/engine.md). Both
// threads call work() once they are done with their own terms: each takes chunks of
// kChunkPairs candidates from a shared counter and keeps the chunk's results apart. The
// results are then combined in candidate order, so the energy, the gradient and the
// Hessian's triplets are the bits a single pass gives (SelfContactBarrier::value,
// add_gradient, add_hessian), whichever thread took which chunk, and with one thread or two.
// The pairs' 12 x 12 Hessians with their eigen-projections were about 5 % of the calling
// thread in 1b, beside the helper's membrane blocks of the Newton matrix.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <exception>
#include <vector>

#include "fabricdrape/common/chunk_counter.hpp"
#include "fabricdrape/contact/self_contact.hpp"

namespace fabricdrape {

/// Candidates per chunk of SelfContactWork.
inline constexpr size_t kSelfContactChunkPairs = 256;

class SelfContactWork {
 public:
  enum class What { value, gradient, hessian };

  /// The evaluation of `what` for `barrier` at x (3 #V, m) over the candidates `c` (valid at
  /// x); the Hessian's blocks PSD-projected with `project_psd`. All three must outlive the
  /// object; nothing is evaluated until work().
  SelfContactWork(const SelfContactBarrier& barrier, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const SelfContactCandidates& c, What what, bool project_psd = true);
  SelfContactWork(const SelfContactWork&) = delete;
  SelfContactWork& operator=(const SelfContactWork&) = delete;

  /// The candidates it evaluates (as given).
  const SelfContactCandidates& candidates() const { return c_; }

  /// Evaluates chunks until none is left. Any number of threads may call it at once; it
  /// never throws (an error is kept with its chunk for the results below).
  void work();

  /// The results below first evaluate what is left (as work()) and wait for the chunks
  /// that another thread is still evaluating; they may be read from inside a task.
  /// The barrier's energy, J, the pairs' energies summed in candidate order; +inf at an
  /// inadmissible pair (What::value).
  double value();
  /// grad (3 #V) += the pairs' gradients, J/m, in candidate order (What::gradient).
  /// Rethrows the error of the first chunk that had one (an inadmissible pair:
  /// SimulationError, as SelfContactBarrier::add_gradient), before adding anything.
  void add_gradient(Eigen::Ref<Eigen::VectorXd> grad);
  /// Appends factor x each Hessian triplet, N/m, in candidate order (What::hessian); errors
  /// as add_gradient().
  void append_hessian(Triplets& out, double factor);

 private:
  struct Chunk {
    std::vector<double> values;
    std::vector<SelfContactPairGradient> gradients;
    Triplets hessian;
    bool admissible = true;
    std::exception_ptr error;
  };
  // work(), then waits until every chunk is done.
  void complete();
  const SelfContactBarrier& barrier_;
  Eigen::Ref<const Eigen::VectorXd> x_;
  const SelfContactCandidates& c_;
  What what_;
  bool project_psd_;
  std::vector<Chunk> chunks_;
  ChunkCounter counter_;
};

}  // namespace fabricdrape
