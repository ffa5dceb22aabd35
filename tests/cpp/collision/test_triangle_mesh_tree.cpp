#include "fabricdrape/collision/triangle_mesh_tree.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <thread>
#include <ctime>

#include "fabricdrape/collision/pseudo_normals.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/shapes.hpp"

using namespace fabricdrape;
using fabricdrape::test::Shape;

namespace {

// Independent oracle: Ericson, Real-Time Collision Detection (2005), sec. 5.1.5, written
// again here (returns only the point) so the library's version is not checked against itself.
Eigen::Vector3d oracle_closest(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct Brute {
  Eigen::Vector3d point;
  double distance;
};

Brute brute_force(const Shape& s, const Eigen::Vector3d& p) {
  Brute best{Eigen::Vector3d::Zero(), std::numeric_limits<double>::infinity()};
  for (int f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d q = oracle_closest(p, s.V.row(s.F(f, 0)), s.V.row(s.F(f, 1)),
                                             s.V.row(s.F(f, 2)));
    const double d = (p - q).norm();
    if (d < best.distance) best = {q, d};
  }
  return best;
}

// Independent inside test: the generalized winding number, the sum of the solid angles of
// the faces seen from p over 4 pi (Van Oosterom & Strackee, IEEE TBME 30(2), 1983), which is
// 1 inside and 0 outside a closed outward-oriented mesh, with no use of normals.
double winding_number(const Shape& s, const Eigen::Vector3d& p) {
  double sum = 0;
  for (int f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)).transpose() - p,
                          b = s.V.row(s.F(f, 1)).transpose() - p,
                          c = s.V.row(s.F(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4 * M_PI);
}

// Random points: a third uniformly in a box 3x the mesh size (far), a third within 1e-2 of
// random surface points (near), a third within 1e-6 of random vertices and edge midpoints,
// where the sign comes from the vertex and edge pseudo-normals.
Eigen::MatrixX3d sample_points(const Shape& s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const Eigen::Vector3d lo = s.V.colwise().minCoeff(), hi = s.V.colwise().maxCoeff();
  const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), U(rng));
    const int f = std::uniform_int_distribution<int>(0, s.F.rows() - 1)(rng);
    Eigen::Vector3d p;
    if (i % 3 == 0) {
      p = mid + 3.0 * half.cwiseProduct(dir);
    } else if (i % 3 == 1) {
      double u = U01(rng), v = U01(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      p = (1 - u - v) * s.V.row(s.F(f, 0)).transpose() + u * s.V.row(s.F(f, 1)).transpose() +
          v * s.V.row(s.F(f, 2)).transpose() + 1e-2 * dir;
    } else {
      const int k = i % 2;
      if (k) p = s.V.row(s.F(f, 0)).transpose();
      else p = 0.5 * (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1))).transpose();
      p += 1e-6 * dir;
    }
    P.row(i) = p.transpose();
  }
  return P;
}

void check_against_oracles(const Shape& s, const TriangleMeshTree& tree, const Eigen::MatrixX3d& P,
                           int* signs_checked) {
  for (int i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    const Brute b = brute_force(s, p);
    const SignedDistance sd = tree.signed_distance(p);
    const ClosestPoint& c = sd.closest;
    ASSERT_NEAR(c.distance, b.distance, 1e-12) << "point " << i;
    ASSERT_LE((c.point - b.point).norm(), 1e-12) << "point " << i;
    // The barycentric coordinates reproduce the point on the reported triangle.
    const Eigen::Vector3d from_bary = c.barycentric[0] * s.V.row(s.F(c.triangle, 0)).transpose() +
                                      c.barycentric[1] * s.V.row(s.F(c.triangle, 1)).transpose() +
                                      c.barycentric[2] * s.V.row(s.F(c.triangle, 2)).transpose();
    ASSERT_LE((from_bary - c.point).norm(), 1e-12);
    EXPECT_NEAR(std::abs(sd.distance), b.distance, 1e-12);
    EXPECT_NEAR(sd.normal.norm(), 1.0, 1e-12);
    if (b.distance > 1e-9) {
      const double w = winding_number(s, p);
      ASSERT_TRUE(std::abs(w) < 1e-6 || std::abs(w - 1) < 1e-6) << "winding " << w;
      const bool inside = w > 0.5;
      ASSERT_EQ(sd.distance < 0, inside) << "point " << i << " d " << sd.distance;
      // Normal = gradient of the signed distance: p = point + distance * normal.
      ASSERT_LE((c.point + sd.distance * sd.normal - p).norm(), 1e-12);
      ++*signs_checked;
    }
  }
}

}  // namespace

TEST(TriangleMeshTree, IcosphereClosestPointAndSignMatchOracles) {
  const Shape s = fabricdrape::test::icosphere(3, 0.3, {0.1, -0.2, 0.05});  // 1280 triangles
  const TriangleMeshTree tree(s.V, s.F);
  const Eigen::MatrixX3d P = sample_points(s, 2000, 1);
  int signs = 0;
  check_against_oracles(s, tree, P, &signs);
  EXPECT_GT(signs, 1900);
  // Analytic check of the sign away from the polyhedral error: inside the inscribed sphere
  // (radius 0.3 cos of the largest face's angular radius, > 0.98 x 0.3) is inside,
  // outside the circumscribed sphere is outside.
  int analytic = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const double rho = (P.row(i) - Eigen::RowVector3d(0.1, -0.2, 0.05)).norm();
    const double d = tree.signed_distance(P.row(i).transpose()).distance;
    if (rho < 0.29) {
      EXPECT_LT(d, 0) << i;
      ++analytic;
    } else if (rho > 0.3) {
      EXPECT_GT(d, 0) << i;
      ++analytic;
    }
  }
  EXPECT_GT(analytic, 1000);
}

TEST(TriangleMeshTree, TorusClosestPointAndSignMatchOracles) {
  const Shape s = fabricdrape::test::torus(0.4, 0.15, 48, 24);  // non-convex, 2304 triangles
  const TriangleMeshTree tree(s.V, s.F);
  const Eigen::MatrixX3d P = sample_points(s, 2000, 2);
  int signs = 0;
  check_against_oracles(s, tree, P, &signs);
  EXPECT_GT(signs, 1900);
  // Analytic torus: inside iff (sqrt(x^2 + y^2) - R)^2 + z^2 < r^2; the mesh deviates from
  // it by at most r (1 - cos(pi/24)) + (R + r)(1 - cos(pi/48)) < 2.5e-3.
  int analytic = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const double q = std::hypot(std::hypot(P(i, 0), P(i, 1)) - 0.4, P(i, 2)) - 0.15;
    if (std::abs(q) > 2.5e-3) {
      EXPECT_EQ(tree.signed_distance(P.row(i).transpose()).distance < 0, q < 0) << i;
      ++analytic;
    }
  }
  EXPECT_GT(analytic, 600);
}

TEST(TriangleMeshTree, FeatureClassificationAndPseudoNormalsOnCube) {
  const Shape s = fabricdrape::test::cube();
  const TriangleMeshTree tree(s.V, s.F);
  // Near a corner from outside along the diagonal: closest feature is vertex 7 = (1, 1, 1),
  // whose angle-weighted pseudo-normal is the diagonal (3 faces of pi/2 each).
  const SignedDistance v = tree.signed_distance({1.1, 1.1, 1.1});
  EXPECT_EQ(v.closest.feature, MeshFeature::kVertex);
  EXPECT_EQ(v.closest.feature_index, 7);
  EXPECT_NEAR(v.distance, std::sqrt(3.0) * 0.1, 1e-15);
  EXPECT_LE((tree.pseudo_normals().vertex.row(7) - Eigen::RowVector3d::Ones() / std::sqrt(3.0)).norm(),
            1e-15);
  // Off an edge midpoint: edge feature, normal at 45 degrees.
  const SignedDistance e = tree.signed_distance({1.2, 0.5, 1.2});
  EXPECT_EQ(e.closest.feature, MeshFeature::kEdge);
  EXPECT_NEAR(e.distance, 0.2 * std::sqrt(2.0), 1e-15);
  EXPECT_LE((e.normal - Eigen::Vector3d(1, 0, 1).normalized()).norm(), 1e-15);
  // Inside, near a corner: distance to the nearest face, normal outward through it.
  const SignedDistance in = tree.signed_distance({0.9, 0.5, 0.6});
  EXPECT_NEAR(in.distance, -0.1, 1e-15);
  EXPECT_LE((in.normal - Eigen::Vector3d(1, 0, 0)).norm(), 1e-14);
  // On the surface: distance 0, normal = the face's.
  const SignedDistance on = tree.signed_distance({0.5, 0.5, 1.0});
  EXPECT_EQ(on.distance, 0.0);
  EXPECT_LE((on.normal - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
}

TEST(TriangleMeshTree, SegmentQueries) {
  const Shape s = fabricdrape::test::cube();
  const TriangleMeshTree tree(s.V, s.F);
  // Through the cube along x at (y, z) = (0.3, 0.7): enters at x = 0, t = 0.5/3.
  const Eigen::Vector3d a(-0.5, 0.3, 0.7), b(2.5, 0.3, 0.7);
  EXPECT_TRUE(tree.segment_intersects(a, b));
  const auto h = tree.first_hit(a, b);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->t, 0.5 / 3.0, 1e-15);
  EXPECT_LE((h->point - Eigen::Vector3d(0, 0.3, 0.7)).norm(), 1e-15);
  EXPECT_NEAR(tree.pseudo_normals().face(h->triangle, 0), -1.0, 1e-15);  // the x = 0 face
  // Reversed: first contact at x = 1.
  const auto r = tree.first_hit(b, a);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->t, 1.5 / 3.0, 1e-15);
  // Misses, a segment ending short of the surface, and a degenerate segment.
  EXPECT_FALSE(tree.segment_intersects({-1, 2, 2}, {2, 2, 2}));
  EXPECT_FALSE(tree.first_hit({-1, 0.5, 0.5}, {-0.01, 0.5, 0.5}).has_value());
  EXPECT_FALSE(tree.segment_intersects({-1, 0.5, 0.5}, {-1, 0.5, 0.5}));
  EXPECT_TRUE(tree.segment_intersects({0, 0.5, 0.5}, {0, 0.5, 0.5}));
  // A segment lying in the z = 0 face's plane from outside: first contact at its border.
  const auto c = tree.first_hit({-1, 0.5, 0}, {0.5, 0.5, 0});
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->t, 1.0 / 1.5, 1e-12);
  // Inside-to-outside on a sphere: exactly one crossing at the mesh's radius along +z... the
  // hit point is on the surface.
  const Shape sp = fabricdrape::test::icosphere(2, 1.0);
  const TriangleMeshTree st(sp.V, sp.F);
  const auto sh = st.first_hit({0.01, 0.02, 0}, {0.01, 0.02, 3});
  ASSERT_TRUE(sh.has_value());
  EXPECT_LT(st.closest_point(sh->point).distance, 1e-12);
}

TEST(TriangleMeshTree, BatchEqualsSingleQueries) {
  const Shape s = fabricdrape::test::torus(0.4, 0.15, 24, 12);
  const TriangleMeshTree tree(s.V, s.F);
  const Eigen::MatrixX3d P = sample_points(s, 300, 3);
  const ClosestPointBatch cb = tree.closest_points(P);
  const SignedDistanceBatch sb = tree.signed_distances(P);
  ASSERT_EQ(cb.distance.size(), 300);
  for (int i = 0; i < 300; ++i) {
    const SignedDistance sd = tree.signed_distance(P.row(i).transpose());
    EXPECT_EQ(cb.distance[i], sd.closest.distance);
    EXPECT_EQ(cb.triangle[i], sd.closest.triangle);
    EXPECT_EQ(cb.point.row(i), sd.closest.point.transpose());
    EXPECT_EQ(cb.barycentric.row(i), sd.closest.barycentric.transpose());
    EXPECT_EQ(sb.distance[i], sd.distance);
    EXPECT_EQ(sb.normal.row(i), sd.normal.transpose());
  }
}

TEST(TriangleMeshTree, ConcurrentQueriesAgree) {
  const Shape s = fabricdrape::test::icosphere(3, 1.0);
  const TriangleMeshTree tree(s.V, s.F);
  const Eigen::MatrixX3d P = sample_points(s, 600, 4);
  const SignedDistanceBatch ref = tree.signed_distances(P);
  SignedDistanceBatch r1, r2;
  const TriangleMeshTree copy = tree;  // shares the immutable tree
  std::thread t1([&] { r1 = tree.signed_distances(P); });
  std::thread t2([&] { r2 = copy.signed_distances(P); });
  t1.join();
  t2.join();
  EXPECT_EQ(r1.distance, ref.distance);
  EXPECT_EQ(r2.distance, ref.distance);
}

TEST(TriangleMeshTree, BadInputIsRefused) {
  Shape s = fabricdrape::test::cube();
  EXPECT_THROW(TriangleMeshTree(Eigen::MatrixX3d(0, 3), Eigen::MatrixX3i(0, 3)), InvalidInput);
  Shape nan = s;
  nan.V(3, 1) = std::nan("");
  nan.F(2, 0) = 8;
  nan.F(5, 2) = -1;
  try {
    TriangleMeshTree t(nan.V, nan.F);
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("V(3,1) = nan"), std::string::npos) << w;
    EXPECT_NE(w.find("F(2,0) = 8"), std::string::npos) << w;
    EXPECT_NE(w.find("F(5,2) = -1"), std::string::npos) << w;
  }
  const TriangleMeshTree tree(s.V, s.F);
  EXPECT_THROW(tree.signed_distance({0, std::nan(""), 0}), InvalidInput);
  Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(4, 3);
  P(2, 2) = std::numeric_limits<double>::infinity();
  try {
    tree.closest_points(P);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("P.row(2)"), std::string::npos) << e.what();
  }
}

// Timing on a ~50k-triangle sphere (printed, and bounded loosely so a pathological slowdown
// fails): build, near queries (within 1 cm of a 0.3 m sphere) and far queries (~1 m away).
TEST(TriangleMeshTree, TimingOn50kTriangles) {
  const Shape s = fabricdrape::test::icosphere(6, 0.3);  // 81,920 triangles
  // Keep the first 50k of them: an open cap is fine for unsigned closest points.
  Shape s50{s.V, s.F.topRows(50000)};
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const TriangleMeshTree tree(s50.V, s50.F);
  const double build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = 20000;
  Eigen::MatrixX3d near(n, 3), far(n, 3);
  for (int i = 0; i < n; ++i) {
    const int v = s50.F(std::uniform_int_distribution<int>(0, 49999)(rng), 0);
    near.row(i) = s50.V.row(v) + 0.01 * Eigen::RowVector3d(U(rng), U(rng), U(rng));
    far.row(i) = Eigen::RowVector3d(U(rng), U(rng), U(rng)).normalized() * 1.3;
  }
  // Thread CPU time as well as wall time: on a shared, loaded machine wall time overstates.
  const auto cpu = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
  };
  const auto t1 = Clock::now();
  const double c1 = cpu();
  const SignedDistanceBatch a = tree.signed_distances(near);
  const auto t2 = Clock::now();
  const double c2 = cpu();
  const SignedDistanceBatch b = tree.signed_distances(far);
  const auto t3 = Clock::now();
  const double c3 = cpu();
  const double near_us = std::chrono::duration<double, std::micro>(t2 - t1).count() / n;
  const double far_us = std::chrono::duration<double, std::micro>(t3 - t2).count() / n;
  std::printf("[timing] 50k triangles: build %.3f s wall; near %.2f us/point wall, %.2f cpu; "
              "far %.2f us/point wall, %.2f cpu\n",
              build_s, near_us, (c2 - c1) / n, far_us, (c3 - c2) / n);
  EXPECT_LT(a.distance.cwiseAbs().maxCoeff(), 0.02);
  EXPECT_GT(b.distance.minCoeff(), 0.9);
  EXPECT_LT(build_s, 5.0);
  EXPECT_LT(far_us, 1000.0);
}
