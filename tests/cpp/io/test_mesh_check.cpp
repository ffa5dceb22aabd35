#include "fabricdrape/io/mesh_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "support/shapes.hpp"

using namespace fabricdrape;

TEST(MeshCheck, ClosedCube) {
  const test::Shape s = test::cube();
  const MeshCheck c = check_mesh(s.V, s.F);
  EXPECT_EQ(c.num_vertices, 8);
  EXPECT_EQ(c.num_faces, 12);
  EXPECT_EQ(c.num_edges, 18);  // Euler: V - E + F = 2
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.non_manifold_edges, 0);
  EXPECT_EQ(c.inconsistent_edges, 0);
  EXPECT_EQ(c.degenerate_faces, 0);
  EXPECT_EQ(c.connected_components, 1);
  EXPECT_TRUE(c.watertight);
  EXPECT_TRUE(c.closed_and_oriented);
  EXPECT_NEAR(c.signed_volume, 1.0, 1e-15);
  EXPECT_NEAR(c.area, 6.0, 1e-15);
}

TEST(MeshCheck, OpenCube) {
  const test::Shape s = test::cube();
  const Eigen::MatrixX3i F = s.F.bottomRows(10);  // drop the two z = 0 triangles
  const MeshCheck c = check_mesh(s.V, F);
  EXPECT_EQ(c.boundary_edges, 4);
  EXPECT_EQ(c.num_edges, 17);  // the diagonal of the removed face is gone
  EXPECT_FALSE(c.watertight);
  EXPECT_FALSE(c.closed_and_oriented);
  EXPECT_EQ(c.inconsistent_edges, 0);
  EXPECT_EQ(c.connected_components, 1);
}

TEST(MeshCheck, FlippedFace) {
  test::Shape s = test::cube();
  std::swap(s.F(4, 1), s.F(4, 2));  // flip one triangle of the y = 0 side
  const MeshCheck c = check_mesh(s.V, s.F);
  EXPECT_TRUE(c.watertight);
  EXPECT_EQ(c.inconsistent_edges, 3);  // all three of its edges now disagree
  EXPECT_FALSE(c.closed_and_oriented);
  // That triangle (area 1/2) now contributes -1/6 instead of +1/6 of volume... only for
  // faces not through the origin; this one has vertex 0 at the origin, so volume is kept.
  EXPECT_NEAR(c.signed_volume, 1.0, 1e-15);
  std::swap(s.F(2, 1), s.F(2, 2));  // a z = 1 triangle: det != 0, so volume changes
  const MeshCheck d = check_mesh(s.V, s.F);
  EXPECT_EQ(d.inconsistent_edges, 6);
  EXPECT_NEAR(d.signed_volume, 1.0 - 2.0 / 6.0, 1e-15);
}

TEST(MeshCheck, TwoDisjointSpheresAndDegenerateFaces) {
  const test::Shape a = test::icosphere(2, 1.0), b = test::icosphere(2, 0.5, {3, 0, 0});
  Eigen::MatrixX3d V(a.V.rows() + b.V.rows(), 3);
  V << a.V, b.V;
  Eigen::MatrixX3i F(a.F.rows() + b.F.rows(), 3);
  F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  const MeshCheck c = check_mesh(V, F);
  EXPECT_EQ(c.connected_components, 2);
  EXPECT_TRUE(c.closed_and_oriented);
  EXPECT_EQ(c.num_vertices - c.num_edges + c.num_faces, 4);  // Euler characteristic 2 + 2
  // A polyhedron with vertices on a sphere lies between the sphere and the inscribed
  // sphere tangent to its closest face plane, so its volume lies between theirs.
  double r_in = 1.0;  // inscribed radius relative to the circumscribed one (same for both)
  for (int f = 0; f < a.F.rows(); ++f) {
    const Eigen::Vector3d p = a.V.row(a.F(f, 0)), q = a.V.row(a.F(f, 1)), r = a.V.row(a.F(f, 2));
    r_in = std::min(r_in, std::abs((q - p).cross(r - p).normalized().dot(p)));
  }
  const double spheres = 4.0 / 3.0 * M_PI * (1.0 + 0.125);
  EXPECT_LT(c.signed_volume, spheres);
  EXPECT_GT(c.signed_volume, std::pow(r_in, 3) * spheres);

  // Degenerate: repeated index and collinear corners; an unused vertex.
  Eigen::MatrixX3d W(4, 3);
  W << 0, 0, 0, 1, 0, 0, 2, 0, 0, 5, 5, 5;
  Eigen::MatrixX3i G(2, 3);
  G << 0, 1, 1, 0, 1, 2;
  const MeshCheck g = check_mesh(W, G);
  EXPECT_EQ(g.degenerate_faces, 2);
  EXPECT_EQ(g.unreferenced_vertices, 1);
  G(0, 0) = 7;
  EXPECT_THROW(check_mesh(W, G), InvalidInput);
}

TEST(MeshCheck, NonManifoldEdge) {
  Eigen::MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  Eigen::MatrixX3i F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;  // three faces on edge (0, 1)
  const MeshCheck c = check_mesh(V, F);
  EXPECT_EQ(c.non_manifold_edges, 1);
  EXPECT_FALSE(c.watertight);
  EXPECT_EQ(c.boundary_edges, 6);
}
