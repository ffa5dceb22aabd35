// Finite-difference checks shared by the tests of velocity-dependent forces (anything with
// force_N(x, v), add_jacobian_x(x, v, triplets) and add_jacobian_v(x, v, triplets)): central
// differences of the force in x and in v against the analytic Jacobians.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>

#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape::test {

/// The n x n matrix the triplets sum to.
inline Eigen::MatrixXd dense_matrix(const Triplets& t, Eigen::Index n) {
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(A);
}

/// Frobenius errors of dF/dx and dF/dv, relative to the analytic matrix's norm floored at
/// `floor` (for Jacobians that vanish).
struct ForceFdErrors {
  double jx = 0, jv = 0;
};

/// Central differences of F in x (step hx, m) and in v (step hv, m/s); each quotient divides
/// by the representable step.
template <class Force>
ForceFdErrors force_fd_errors(const Force& F, const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                              double hx, double hv, double floor) {
  Triplets tx, tv;
  F.add_jacobian_x(x, v, tx);
  F.add_jacobian_v(x, v, tv);
  const Eigen::MatrixXd Jx = dense_matrix(tx, x.size()), Jv = dense_matrix(tv, x.size());
  Eigen::MatrixXd Jx_fd(x.size(), x.size()), Jv_fd(x.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x, vp = v, vm = v;
    xp[j] += hx;
    xm[j] -= hx;
    vp[j] += hv;
    vm[j] -= hv;
    Jx_fd.col(j) = (F.force_N(xp, v) - F.force_N(xm, v)) / (xp[j] - xm[j]);
    Jv_fd.col(j) = (F.force_N(x, vp) - F.force_N(x, vm)) / (vp[j] - vm[j]);
  }
  return {(Jx_fd - Jx).norm() / std::max(Jx.norm(), floor),
          (Jv_fd - Jv).norm() / std::max(Jv.norm(), floor)};
}

}  // namespace fabricdrape::test
