// Finite-difference checks shared by the energy-term tests: the analytic gradient and
// Hessian of an energy term (anything with value(x), add_gradient(x, g) and
// add_hessian(x, triplets, psd)) and their worst per-node relative central-difference
// errors.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>

#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape::test {

template <class Term>
Eigen::VectorXd gradient(const Term& B, const Eigen::VectorXd& x) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  B.add_gradient(x, g);
  return g;
}

template <class Term>
Eigen::MatrixXd dense_hessian(const Term& B, const Eigen::VectorXd& x, bool psd) {
  Triplets t;
  B.add_hessian(x, t, psd);
  Eigen::SparseMatrix<double> H(x.size(), x.size());
  H.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(H);
}

/// Worst per-node relative central-difference error of the gradient and of the Hessian
/// rows, each against the node's analytic norm floored at 1e-4 of the largest node's (a
/// roundoff floor). Step h (m); the quotient divides by the representable step xp - xm.
struct FdError {
  double grad = 0.0, hess = 0.0;
};

template <class Term>
FdError fd_errors(const Term& B, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd g = gradient(B, x);
  const Eigen::MatrixXd H = dense_hessian(B, x, false);
  const int n = static_cast<int>(x.size() / 3);
  double gmax = 0, Hmax = 0;
  for (int i = 0; i < n; ++i) {
    gmax = std::max(gmax, g.segment<3>(3 * i).norm());
    Hmax = std::max(Hmax, H.middleRows(3 * i, 3).norm());
  }
  FdError e;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d g_fd;
    Eigen::MatrixXd Hrows(3, x.size());
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp[3 * i + k] += h;
      xm[3 * i + k] -= h;
      const double hh = xp[3 * i + k] - xm[3 * i + k];
      g_fd[k] = (B.value(xp) - B.value(xm)) / hh;
      Hrows.row(k) = ((gradient(B, xp) - gradient(B, xm)) / hh).transpose();
    }
    const Eigen::Vector3d gi = g.segment<3>(3 * i);
    const Eigen::MatrixXd Hi = H.middleRows(3 * i, 3);
    e.grad = std::max(e.grad, (g_fd - gi).norm() / std::max(gi.norm(), 1e-4 * gmax));
    e.hess = std::max(e.hess, (Hrows - Hi).norm() / std::max(Hi.norm(), 1e-4 * Hmax));
  }
  return e;
}

}  // namespace fabricdrape::test
