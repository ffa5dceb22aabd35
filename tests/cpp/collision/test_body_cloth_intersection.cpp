// body_cloth_intersections: exact triangle-pair intersections between a body mesh and the
// cloth, against configurations whose answer is known by construction.
#include "fabricdrape/collision/body_cloth_intersection.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

namespace {

// One horizontal cloth triangle at height y (the unit right triangle in x, z).
Eigen::MatrixX3d cloth_at(double y) {
  Eigen::MatrixX3d V(3, 3);
  V << 0, y, 0,  1, y, 0,  0, y, 1;
  return V;
}
const Eigen::MatrixX3i kOne = (Eigen::MatrixX3i(1, 3) << 0, 1, 2).finished();

// A vertical body triangle through (0.25, *, 0.25), spanning heights lo..hi.
Eigen::MatrixX3d fin(double lo, double hi) {
  Eigen::MatrixX3d V(3, 3);
  V << 0.2, lo, 0.25,  0.3, lo, 0.25,  0.25, hi, 0.25;
  return V;
}

}  // namespace

TEST(BodyClothIntersection, AFinThroughTheInteriorIsFoundAndOneBelowIsNot) {
  // The fin crosses the cloth's plane y = 0 inside the triangle: an intersection with every
  // cloth vertex far from the fin.
  const auto hit = body_cloth_intersections(fin(-0.1, 0.1), kOne, cloth_at(0.0), kOne);
  ASSERT_EQ(hit.size(), 1u);
  EXPECT_EQ(hit[0], std::make_pair(0, 0));
  // Entirely below, 1 mm under the cloth: none.
  EXPECT_TRUE(body_cloth_intersections(fin(-0.1, -0.001), kOne, cloth_at(0.0), kOne).empty());
  // Touching counts: the apex exactly on the cloth.
  EXPECT_EQ(body_cloth_intersections(fin(-0.1, 0.0), kOne, cloth_at(0.0), kOne).size(), 1u);
}

TEST(BodyClothIntersection, BadInputIsRefusedNamingTheField) {
  Eigen::MatrixX3i bad = kOne;
  bad(0, 2) = 7;
  try {
    body_cloth_intersections(fin(-0.1, 0.1), bad, cloth_at(0.0), kOne);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("body_F(0, 2)"), std::string::npos) << e.what();
  }
  Eigen::MatrixX3d nan = cloth_at(0.0);
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(body_cloth_intersections(fin(-0.1, 0.1), kOne, nan, kOne), InvalidInput);
}

TEST(SegmentClothIntersection, ASegmentThroughTheInteriorIsFoundAndOneBesideIsNot) {
  // Vertical segments at (0.25, 0.25) through the cloth (found), at (0.8, 0.8) beside the
  // triangle (its hypotenuse is x + z = 1: none), ending 1 mm below the cloth (none),
  // ending on it (touching counts), and of zero length on the cloth (skipped).
  Eigen::MatrixX3d P(9, 3);
  P << 0.25, -0.1, 0.25,  0.25, 0.1, 0.25,
       0.8, -0.1, 0.8,    0.8, 0.1, 0.8,
       0.25, -0.1, 0.25,  0.25, -0.001, 0.25,
       0.25, 0.0, 0.25,   0.3, 0.0, 0.3,  0.2, 0.0, 0.2;
  Eigen::MatrixX2i E(5, 2);
  E << 0, 1,  2, 3,  4, 5,  4, 6,  8, 8;
  const auto hit = segment_cloth_intersections(P, E, cloth_at(0.0), kOne);
  ASSERT_EQ(hit.size(), 2u);
  EXPECT_EQ(hit[0], std::make_pair(0, 0));
  EXPECT_EQ(hit[1], std::make_pair(3, 0));
  Eigen::MatrixX2i bad = E;
  bad(1, 1) = 9;
  try {
    segment_cloth_intersections(P, bad, cloth_at(0.0), kOne);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("E(1, 1)"), std::string::npos) << e.what();
  }
}
