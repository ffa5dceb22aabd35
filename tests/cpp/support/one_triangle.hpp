// A cloth of a single triangle (nodes 0, 1, 2), for the contact tests whose cloth is one
// triangle placed by hand; its rest shape (a 5 cm right triangle) is irrelevant there.
#pragma once

#include "fabricdrape/cloth/cloth_mesh.hpp"

namespace fabricdrape::test {

inline ClothMesh one_triangle() {
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 2;
  ClothMesh::Corners R(1, 6);
  R << 0, 0, 0.05, 0, 0, 0.05;
  return ClothMesh(3, F, R, {0}, {Panel{"t", 0}});
}

}  // namespace fabricdrape::test
