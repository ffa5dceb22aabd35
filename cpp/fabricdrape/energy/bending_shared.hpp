// A bending value or gradient whose hinge angles are shared out between threads.
//
// The hinge angles and their gradients (a dihedral angle, atan2 and four cross products per
// interior edge) are two thirds of a bending evaluation, and bending ran alone on the
// helper thread while the calling thread, done with the membrane and contacts, waited for
// it: 37 % of a force evaluation's time in Example 1 (docs/engine.md). Here any number of
// threads call work(), each evaluating chunks of kBendingChunkHinges hinges taken from a
// counter (every hinge writes only its own values), and one of them then calls finish_*(),
// which waits for the chunks still in progress and runs the element passes on its thread.
// The hinge values do not depend on who computed them, and the element passes are those of
// BendingEnergy::value() and add_gradient(): the same bits, with one thread or two.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <exception>
#include <vector>

#include "fabricdrape/common/chunk_counter.hpp"
#include "fabricdrape/energy/bending.hpp"

namespace fabricdrape {

/// Interior hinges per chunk of BendingEnergy::Shared.
inline constexpr size_t kBendingChunkHinges = 256;

class BendingEnergy::Shared {
 public:
  /// The value (gradient = false) or gradient of `energy` at x (3 #V, m; checked as by
  /// value()). Both must outlive the object; nothing is evaluated until work().
  Shared(const BendingEnergy& energy, const Eigen::Ref<const Eigen::VectorXd>& x, bool gradient);
  Shared(const Shared&) = delete;
  Shared& operator=(const Shared&) = delete;

  /// Evaluates chunks of hinges until none is left; from any number of threads at once.
  /// Never throws: an error is kept with its chunk.
  void work();
  /// Once, from one thread, after its own work(): waits for the other chunks, then the
  /// energy, J (as value(); rethrows the first chunk's SimulationError, as value() would).
  double finish_value();
  /// The same for the gradient: grad (3 #V) += dE/dx, J/m (as add_gradient()).
  void finish_gradient(Eigen::Ref<Eigen::VectorXd> grad);

 private:
  // work(), then waits for every chunk and rethrows the first chunk's error.
  void wait_and_rethrow();

  const BendingEnergy& energy_;
  Eigen::Ref<const Eigen::VectorXd> x_;
  bool gradient_;
  ChunkCounter counter_;
  HingeValues hs_;
  std::vector<std::exception_ptr> errors_;  // per chunk
};

}  // namespace fabricdrape
