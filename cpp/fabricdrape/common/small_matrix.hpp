// Small fixed-size matrix helpers shared by the energy, contact and collision terms.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace fabricdrape {

/// The cross-product matrix [v]x, with [v]x w = v x w (dimensionless factor of v's units).
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// The nearest symmetric positive semi-definite matrix to the symmetric A in the Frobenius
/// norm: its eigenvalues clamped at 0 (Higham 1988, "Computing a nearest symmetric positive
/// semidefinite matrix"). Fixed size: no heap allocation. A is returned unchanged when
/// already PSD.
template <int N>
Eigen::Matrix<double, N, N> project_psd(const Eigen::Matrix<double, N, N>& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(A);
  if (es.eigenvalues()[0] >= 0.0) return A;
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() *
         es.eigenvectors().transpose();
}

/// The nearest symmetric negative semi-definite matrix: -project_psd(-A).
template <int N>
Eigen::Matrix<double, N, N> project_nsd(const Eigen::Matrix<double, N, N>& A) {
  return -project_psd<N>(-A);
}

}  // namespace fabricdrape
