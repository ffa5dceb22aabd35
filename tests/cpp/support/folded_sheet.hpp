// A rectangular cloth folded in half about its middle node column: the left half flat at
// height y0, the right half mirrored on top of it `separation` higher, the middle column
// half-way between (so the fold triangles stretch by only (sep/2)^2 / (2 h^2)).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "fabricdrape/cloth/cloth_mesh.hpp"

namespace fabricdrape::test {

/// Packed positions (3 #V, m) of `mesh` (an odd number of node columns along pattern u)
/// folded as described above.
inline Eigen::VectorXd folded_sheet(const ClothMesh& mesh, double separation_m, double y0_m) {
  const Eigen::MatrixX2d& uv = mesh.pattern_uv_m();
  const double mid = 0.5 * (uv.col(0).minCoeff() + uv.col(0).maxCoeff());
  Eigen::VectorXd x(3 * uv.rows());
  for (Eigen::Index i = 0; i < uv.rows(); ++i) {
    const double u = uv(i, 0), w = uv(i, 1);
    if (std::abs(u - mid) < 1e-9)
      x.segment<3>(3 * i) << mid, y0_m + 0.5 * separation_m, w;
    else if (u < mid)
      x.segment<3>(3 * i) << u, y0_m, w;
    else
      x.segment<3>(3 * i) << 2 * mid - u, y0_m + separation_m, w;
  }
  return x;
}

/// True for the nodes of the upper (mirrored) half.
inline bool in_upper_half(const ClothMesh& mesh, Eigen::Index node) {
  const Eigen::MatrixX2d& uv = mesh.pattern_uv_m();
  const double mid = 0.5 * (uv.col(0).minCoeff() + uv.col(0).maxCoeff());
  return uv(node, 0) > mid + 1e-9;
}

}  // namespace fabricdrape::test
