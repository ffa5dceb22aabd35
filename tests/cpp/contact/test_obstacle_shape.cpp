// Tests of the analytic obstacle SDFs: finite differences of the gradient and Hessian at many
// random points (away from the measure-zero kinks), values against independent brute-force
// closest-point computations, the distance-function identities |grad phi| = 1 and
// Hess phi * n = 0, world-frame evaluation under a pose, and refused parameters.
#include "fabricdrape/contact/obstacle_shape.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

using namespace fabricdrape;

namespace {

// Region label of a point, so that FD stencils straddling a Hessian kink are skipped. Built
// from the shape definitions (active face/edge/corner sets), not from the SDF code.
int region(const ShapeGeometry& g, const Eigen::Vector3d& p) {
  if (const auto* c = std::get_if<Capsule>(&g)) return std::abs(p.y()) < c->half_length_m ? 0 : (p.y() > 0 ? 1 : 2);
  if (const auto* b = std::get_if<Box>(&g)) {
    const Eigen::Vector3d q = p.cwiseAbs() - b->half_extents_m;
    int code = 0;
    for (int i = 0; i < 3; ++i) code = code * 3 + (q[i] > 0 ? (p[i] > 0 ? 1 : 2) : 0);
    if (q.maxCoeff() <= 0) {
      int k;
      q.maxCoeff(&k);
      code = 100 + k * 2 + (p[k] > 0);
    }
    return code;
  }
  if (const auto* c = std::get_if<Cylinder>(&g)) {
    const double q1 = std::hypot(p.x(), p.z()) - c->radius_m, q2 = std::abs(p.y()) - c->half_height_m;
    const int sy = p.y() > 0;
    if (q1 > 0 && q2 > 0) return 1 + sy * 10;
    if (q1 > 0) return 2;
    if (q2 > 0) return 3 + sy * 10;
    return q1 >= q2 ? 4 : 5 + sy * 10;
  }
  return 0;
}

// Distance of p to the axis/centre of round shapes, where the SDF is singular.
double singular_distance(const ShapeGeometry& g, const Eigen::Vector3d& p) {
  if (std::holds_alternative<Sphere>(g)) return p.norm();
  if (const auto* c = std::get_if<Capsule>(&g)) {
    const double yc = std::clamp(p.y(), -c->half_length_m, c->half_length_m);
    return Eigen::Vector3d(p.x(), p.y() - yc, p.z()).norm();
  }
  if (std::holds_alternative<Cylinder>(g)) return std::hypot(p.x(), p.z());
  return 1.0;
}

// Medial-surface kinks inside a box/cylinder are where two inside candidates tie; the
// region label covers them. Returns true if every stencil point shares the centre's region.
bool stencil_in_one_region(const ShapeGeometry& g, const Eigen::Vector3d& p, double h) {
  const int r0 = region(g, p);
  for (int k = 0; k < 3; ++k)
    for (double s : {-2.0, -1.0, 1.0, 2.0}) {
      Eigen::Vector3d q = p;
      q[k] += s * h;
      if (region(g, q) != r0) return false;
    }
  return true;
}

std::vector<ShapeGeometry> all_shapes() {
  return {Sphere{0.3}, Plane{}, Capsule{0.1, 0.25}, Box{Eigen::Vector3d(0.4, 0.05, 0.3)},
          Cylinder{0.35, 0.02}};
}

// Brute-force signed distance from the shape's surface pieces, each projected onto by
// clamping, independent of the q = |p| - b construction used in the library.
double brute_force_distance(const ShapeGeometry& g, const Eigen::Vector3d& p) {
  if (const auto* b = std::get_if<Box>(&g)) {
    const Eigen::Vector3d& e = b->half_extents_m;
    double best = std::numeric_limits<double>::infinity();
    for (int axis = 0; axis < 3; ++axis)
      for (double side : {-1.0, 1.0}) {
        Eigen::Vector3d c = p.cwiseMax(-e).cwiseMin(e);  // clamp into the box...
        c[axis] = side * e[axis];                         // ...then onto this face
        best = std::min(best, (p - c).norm());
      }
    const bool inside = (p.cwiseAbs() - e).maxCoeff() < 0;
    return inside ? -best : best;
  }
  if (const auto* c = std::get_if<Cylinder>(&g)) {
    const double r = c->radius_m, h = c->half_height_m;
    const double rho = std::hypot(p.x(), p.z());
    const Eigen::Vector3d er = rho > 0 ? Eigen::Vector3d(p.x() / rho, 0, p.z() / rho)
                                       : Eigen::Vector3d::UnitX();
    // side: the point of the side wall nearest p; caps: the nearest point of each disc.
    const Eigen::Vector3d side = r * er + std::clamp(p.y(), -h, h) * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d top = std::min(rho, r) * er + h * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d bot = std::min(rho, r) * er - h * Eigen::Vector3d::UnitY();
    const double best = std::min({(p - side).norm(), (p - top).norm(), (p - bot).norm()});
    const bool inside = rho < r && std::abs(p.y()) < h;
    return inside ? -best : best;
  }
  if (const auto* c = std::get_if<Capsule>(&g)) {
    // Dense sampling of the core segment, then a parabola is not needed: the sampling error
    // is below (dt)^2 / (2 L), about 1e-10 m here.
    double best = std::numeric_limits<double>::infinity();
    const int n = 20000;
    for (int k = 0; k <= n; ++k) {
      const double t = -c->half_length_m + 2.0 * c->half_length_m * k / n;
      best = std::min(best, (p - Eigen::Vector3d(0, t, 0)).norm());
    }
    return best - c->radius_m;
  }
  if (const auto* s = std::get_if<Sphere>(&g)) return p.norm() - s->radius_m;
  return p.y();
}

}  // namespace

TEST(ObstacleShape, GradientAndHessianMatchFiniteDifferences) {
  // Central differences, step h = 1e-5 m on shapes of size 0.02-0.4 m. With L the local
  // radius of curvature of the level set (>= min(|phi|, distance to the centre/axis)),
  // truncation errors are ~h^2/L^2 for the gradient and ~h^2/L^3 for the Hessian, roundoff
  // ~1e-16/h. Tolerances: |g_fd - g|_inf <= 1e-9 + h^2/L^2,
  // |H_fd - H|_inf <= 1e-6 max(1, |H|_inf) + h^2/L^3.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.7, 0.7);
  const double h = 1e-5;
  for (const ShapeGeometry& g : all_shapes()) {
    const ObstacleShape shape(g);
    int tested = 0, tries = 0;
    while (tested < 400 && tries < 4000) {
      ++tries;
      const Eigen::Vector3d p(U(rng), U(rng), U(rng));
      if (singular_distance(g, p) < 1e-2 || !stencil_in_one_region(g, p, h)) continue;
      const SdfSample s = shape.evaluate(p);
      const double L = std::min(std::max(std::abs(s.phi_m), 1e-4), singular_distance(g, p));
      Eigen::Vector3d g_fd;
      Eigen::Matrix3d H_fd;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d pp = p, pm = p;
        pp[k] += h;
        pm[k] -= h;
        g_fd[k] = (shape.distance_m(pp) - shape.distance_m(pm)) / (2 * h);
        H_fd.col(k) = (shape.evaluate(pp).normal - shape.evaluate(pm).normal) / (2 * h);
      }
      EXPECT_NEAR(shape.distance_m(p), s.phi_m, 1e-15);
      EXPECT_LE((g_fd - s.normal).cwiseAbs().maxCoeff(), 1e-9 + h * h / (L * L))
          << shape.kind() << " at " << p.transpose();
      EXPECT_LE((H_fd - s.hessian_1_m).cwiseAbs().maxCoeff(),
                1e-6 * std::max(1.0, s.hessian_1_m.cwiseAbs().maxCoeff()) + h * h / (L * L * L))
          << shape.kind() << " at " << p.transpose() << "\nH=\n"
          << s.hessian_1_m << "\nH_fd=\n"
          << H_fd;
      ++tested;
    }
    EXPECT_EQ(tested, 400) << shape.kind();  // the skip rule must not hide the test
  }
}

TEST(ObstacleShape, ValuesMatchBruteForceClosestPoints) {
  // Box and cylinder: exact per-face projections (tolerance 1e-14 m); capsule: dense
  // sampling of its core segment (tolerance 1e-9 m).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.7, 0.7);
  for (const ShapeGeometry& g : all_shapes()) {
    const ObstacleShape shape(g);
    const double tol = std::holds_alternative<Capsule>(g) ? 1e-9 : 1e-14;
    for (int n = 0; n < (std::holds_alternative<Capsule>(g) ? 200 : 5000); ++n) {
      const Eigen::Vector3d p(U(rng), U(rng), U(rng));
      EXPECT_NEAR(shape.distance_m(p), brute_force_distance(g, p), tol)
          << shape.kind() << " at " << p.transpose();
    }
  }
  // Hand-checked values.
  const ObstacleShape box(Box{Eigen::Vector3d(1, 2, 3)});
  EXPECT_DOUBLE_EQ(box.distance_m({4, 6, 3}), 5.0);       // corner region: |(3, 4, 0)|
  EXPECT_DOUBLE_EQ(box.distance_m({0.5, 0, 0}), -0.5);     // inside, nearest face x = 1
  const ObstacleShape cyl(Cylinder{1.0, 0.5});
  EXPECT_DOUBLE_EQ(cyl.distance_m({4, 4.5, 0}), 5.0);      // rim: |(3, 4)|
  EXPECT_DOUBLE_EQ(cyl.distance_m({0, 0.3, 0}), -0.2);     // inside, nearest the top cap
  EXPECT_DOUBLE_EQ(ObstacleShape(Capsule{0.5, 1.0}).distance_m({0, 3, 0}), 1.5);
  EXPECT_DOUBLE_EQ(ObstacleShape(Plane{}).distance_m({5, -0.25, 7}), -0.25);
}

TEST(ObstacleShape, DistanceFunctionIdentitiesOutside) {
  // Outside a convex set, phi is a distance: |grad phi| = 1, Hess phi * n = 0, Hess phi is
  // symmetric positive semi-definite, and the closest point p - phi n lies on the surface
  // (phi = 0 there). Tolerances 1e-12 (relative to |H|).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.7, 0.7);
  for (const ShapeGeometry& g : all_shapes()) {
    const ObstacleShape shape(g);
    int outside = 0;
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d p(U(rng), U(rng), U(rng));
      const SdfSample s = shape.evaluate(p);
      if (s.phi_m <= 1e-6) continue;
      ++outside;
      const double Hn = std::max(1.0, s.hessian_1_m.norm());
      EXPECT_NEAR(s.normal.norm(), 1.0, 1e-14);
      EXPECT_LE((s.hessian_1_m * s.normal).norm(), 1e-12 * Hn);
      EXPECT_LE((s.hessian_1_m - s.hessian_1_m.transpose()).norm(), 1e-12 * Hn);
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s.hessian_1_m).eigenvalues().minCoeff(),
                -1e-12 * Hn);
      EXPECT_NEAR(shape.distance_m(p - s.phi_m * s.normal), 0.0, 1e-14) << shape.kind();
    }
    EXPECT_GT(outside, 500) << shape.kind();
  }
}

TEST(ObstacleShape, SingularPointsAreFinite) {
  // Centre of a sphere, axis of a cylinder and core of a capsule: no NaN.
  for (const ShapeGeometry& g : all_shapes()) {
    const SdfSample s = ObstacleShape(g).evaluate(Eigen::Vector3d::Zero());
    EXPECT_TRUE(std::isfinite(s.phi_m));
    EXPECT_TRUE(s.normal.allFinite());
    EXPECT_NEAR(s.normal.norm(), 1.0, 1e-15);
    EXPECT_TRUE(s.hessian_1_m.allFinite());
  }
  EXPECT_DOUBLE_EQ(ObstacleShape(Sphere{0.3}).evaluate(Eigen::Vector3d::Zero()).phi_m, -0.3);
}

TEST(ObstacleShape, PosedEvaluationIsTheRotatedLocalOne) {
  // A rotated, translated box and cylinder: world values equal local values at
  // R^T (p - c); world gradient and Hessian match central differences in world
  // coordinates (h = 1e-5 m, tolerances as in the first test).
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
       Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Pose pose{R, Eigen::Vector3d(0.2, 0.9, -0.4)};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.7, 0.7);
  for (const ShapeGeometry& g : {ShapeGeometry(Box{Eigen::Vector3d(0.4, 0.05, 0.3)}),
                                 ShapeGeometry(Cylinder{0.35, 0.02}), ShapeGeometry(Plane{})}) {
    const PosedObstacle ob(g, pose);
    int tested = 0;
    for (int n = 0; n < 500; ++n) {
      const Eigen::Vector3d pS(U(rng), U(rng), U(rng));
      const Eigen::Vector3d pW = R * pS + pose.p_WS;
      const SdfSample sW = ob.evaluate_world(pW), sS = ob.shape().evaluate(pS);
      EXPECT_NEAR(sW.phi_m, sS.phi_m, 1e-14);
      EXPECT_LE((sW.normal - R * sS.normal).norm(), 1e-14);
      const double h = 1e-5;
      // A world-axis stencil is a rotated stencil in S: check its region in S.
      bool one = true;
      const int r0 = region(g, pS);
      for (int k = 0; k < 3 && one; ++k)
        for (double s : {-1.0, 1.0})
          one &= region(g, R.transpose() * (pW + s * h * Eigen::Vector3d::Unit(k) - pose.p_WS)) == r0;
      if (!one || singular_distance(g, pS) < 1e-2) continue;
      ++tested;
      const double L = std::min(std::max(std::abs(sS.phi_m), 1e-4), singular_distance(g, pS));
      Eigen::Matrix3d H_fd;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
        EXPECT_NEAR((ob.distance_m(pW + e) - ob.distance_m(pW - e)) / (2 * h), sW.normal[k],
                    1e-9 + h * h / (L * L));
        H_fd.col(k) = (ob.evaluate_world(pW + e).normal - ob.evaluate_world(pW - e).normal) / (2 * h);
      }
      EXPECT_LE((H_fd - sW.hessian_1_m).cwiseAbs().maxCoeff(),
                1e-6 * std::max(1.0, sW.hessian_1_m.cwiseAbs().maxCoeff()) + h * h / (L * L * L));
    }
    EXPECT_GT(tested, 400);
  }
  // Obstacle velocity field: v + omega x (p - c).
  const PosedObstacle moving(Sphere{0.1}, pose, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 2, 0));
  const Eigen::Vector3d vp = moving.velocity_at(pose.p_WS + Eigen::Vector3d(0, 0, 1));
  EXPECT_LE((vp - Eigen::Vector3d(3, 0, 0)).norm(), 1e-15);  // (0,2,0) x (0,0,1) = (2,0,0)
}

TEST(ObstacleShape, BadParametersAreRefusedWithNames) {
  try {
    ObstacleShape(Box{Eigen::Vector3d(-1, 0.5, std::nan(""))});
    FAIL();
  } catch (const InvalidInput& e) {
    ASSERT_EQ(e.violations().size(), 2u) << e.what();
    EXPECT_EQ(e.violations()[0].field, "shape.half_extents_m[0]");
    EXPECT_EQ(e.violations()[1].field, "shape.half_extents_m[2]");
  }
  EXPECT_THROW(ObstacleShape(Sphere{0.0}), InvalidInput);
  EXPECT_THROW(ObstacleShape(Capsule{0.1, -0.2}), InvalidInput);
  EXPECT_THROW(ObstacleShape(Cylinder{0.1, 0.0}), InvalidInput);
  EXPECT_NO_THROW(ObstacleShape(Capsule{0.1, 0.0}));  // a capsule of zero length is a ball
  Pose mirror;
  mirror.R_WS(2, 2) = -1;  // a reflection, orthonormal but det -1
  try {
    PosedObstacle(Sphere{-1}, mirror, Eigen::Vector3d(0, std::nan(""), 0));
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.violations().size(), 3u) << w;
    EXPECT_NE(w.find("shape.radius_m"), std::string::npos) << w;
    EXPECT_NE(w.find("det = -1"), std::string::npos) << w;
    EXPECT_NE(w.find("linear_velocity_m_s[1]"), std::string::npos) << w;
  }
  Pose scaled;
  scaled.R_WS *= 1.01;
  EXPECT_THROW(PosedObstacle(Plane{}, scaled), InvalidInput);
}
