// A check shared by the self-contact candidate-list tests: a kept list gives a fresh broad
// phase's barrier at x.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "fabricdrape/contact/self_contact.hpp"

namespace fabricdrape::test {

// Expects `pairs` (a Verlet or near list said to be valid at x, 3 #V m) to give the value and
// gradient of a fresh broad phase at x to round-off (relative 1e-12), with some pair active
// (value > 0, so the comparison is not empty). Returns the fresh candidates.
inline SelfContactCandidates expect_fresh_barrier(const SelfContactBarrier& B,
                                                  const Eigen::VectorXd& x,
                                                  const SelfContactCandidates& pairs) {
  SelfContactCandidates fresh;
  B.candidates(x, fresh);
  Eigen::VectorXd g1 = Eigen::VectorXd::Zero(x.size()), g2 = g1;
  B.add_gradient(x, pairs, g1);
  B.add_gradient(x, fresh, g2);
  const double e = B.value(x, fresh);
  EXPECT_GT(e, 0.0);
  EXPECT_NEAR(B.value(x, pairs), e, 1e-12 * e);
  EXPECT_LE((g1 - g2).norm(), 1e-12 * g2.norm());
  return fresh;
}

}  // namespace fabricdrape::test
