#include "fabricdrape/cloth/cloth_mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

TEST(ClothMesh, RectangleTopologyAndAreas) {
  const ClothMesh m = make_rectangle(1.0, 0.5, 5, 3, 0.3);
  EXPECT_EQ(m.num_nodes(), 15);
  EXPECT_EQ(m.num_triangles(), 16);
  // Euler: V - E + F = 1 for a disc.
  EXPECT_EQ(m.num_nodes() - m.num_edges() + m.num_triangles(), 1);
  EXPECT_NEAR(m.rest_area_m2().sum(), 0.5, 1e-14);  // rotation keeps areas
  const Eigen::VectorXd mass = m.lumped_masses_kg({0.2});
  EXPECT_NEAR(mass.sum(), 0.2 * 0.5, 1e-14);
  int boundary = 0;
  for (bool b : m.boundary_node()) boundary += b;
  EXPECT_EQ(boundary, 15 - 3);  // only the 3 interior nodes of a 5 x 3 grid are inside
  for (int f = 0; f < m.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = m.triangle_neighbors()(f, k);
      if (g >= 0) {  // neighbourhood is symmetric
        bool back = false;
        for (int l = 0; l < 3; ++l) back |= m.triangle_neighbors()(g, l) == f;
        EXPECT_TRUE(back);
      }
    }
}

TEST(ClothMesh, GrainAngleRotatesMaterialFrame) {
  const double t = 0.5;
  const ClothMesh m = make_rectangle(1.0, 1.0, 2, 2, t);
  // Node 1 is at pattern (1, 0): its warp coordinate is cos t, weft -sin t.
  for (int f = 0; f < m.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.triangles()(f, k) == 1) {
        EXPECT_NEAR(m.rest_material_m()(f, 2 * k), std::cos(t), 1e-15);
        EXPECT_NEAR(m.rest_material_m()(f, 2 * k + 1), -std::sin(t), 1e-15);
      }
}

TEST(ClothMesh, BadInputIsRefusedWithNames) {
  EXPECT_THROW(make_rectangle(-1.0, 1.0, 4, 4), InvalidInput);
  EXPECT_THROW(make_rectangle(1.0, 1.0, 1, 4), InvalidInput);
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 1;
  ClothMesh::Corners r(1, 6);
  r << 0, 0, 1, 0, 0, 1;
  try {
    ClothMesh(3, F, r, {0}, {Panel{"p", 0}});
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("triangles[0]"), std::string::npos) << w;
    EXPECT_NE(w.find("node 2"), std::string::npos) << w;
  }
  F << 0, 1, 2;
  r << 0, 0, 0, 1, 1, 0;  // clockwise
  EXPECT_THROW(ClothMesh(3, F, r, {0}, {Panel{"p", 0}}), InvalidInput);
}

TEST(ClothMesh, HorizontalSheetFacesUp) {
  const ClothMesh m = make_rectangle(1.0, 1.0, 3, 3);
  const Eigen::MatrixX3d X = horizontal_sheet(m.pattern_uv_m(), 2.0);
  for (int f = 0; f < m.num_triangles(); ++f) {
    const Eigen::Vector3d a = X.row(m.triangles()(f, 0)), b = X.row(m.triangles()(f, 1)),
                          c = X.row(m.triangles()(f, 2));
    EXPECT_GT((b - a).cross(c - a).y(), 0);
  }
  EXPECT_NEAR(X.col(0).mean(), 0.0, 1e-15);
  EXPECT_EQ(X(0, 1), 2.0);
}

TEST(ClothMesh, SameDiagonalRectangleSplitsEveryQuadAlike) {
  const ClothMesh m = make_rectangle(1.0, 1.0, 4, 3, 0.2, /*alternating_diagonals=*/false);
  EXPECT_EQ(m.num_triangles(), 12);
  for (int f = 0; f < m.num_triangles(); f += 2) {  // (a, b, d), then (a, d, c)
    const int a = m.triangles()(f, 0);
    EXPECT_EQ(m.triangles()(f, 2), a + 4 + 1);
    EXPECT_EQ(m.triangles()(f + 1, 1), a + 4 + 1);
  }
  EXPECT_NEAR(m.rest_area_m2().sum(), 1.0, 1e-14);
}
