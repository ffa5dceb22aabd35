// Tests of the point-triangle and edge-edge squared distances: the type classification of
// every region, the value against a brute-force minimum over a dense parameter grid, central
// finite differences of the gradient and Hessian of every type (including near-parallel
// edges, a point exactly above an edge, coincident points, degenerate triangles and edges),
// and finiteness of every degenerate fallback.
#include "fabricdrape/collision/primitive_distance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>

using namespace fabricdrape;
using Eigen::Vector3d;

namespace {

using PT = PointTriangleDistanceType;
using EE = EdgeEdgeDistanceType;

// f(x12, grad, hess) -> value, with x12 the four points stacked.
using Fn = std::function<double(const Vector12d&, Vector12d*, Matrix12d*)>;

Fn pt_fn(PT type) {
  return [type](const Vector12d& x, Vector12d* g, Matrix12d* H) {
    return point_triangle_distance2(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                                    x.segment<3>(9), type, g, H);
  };
}
Fn ee_fn(EE type) {
  return [type](const Vector12d& x, Vector12d* g, Matrix12d* H) {
    return edge_edge_distance2(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                               x.segment<3>(9), type, g, H);
  };
}

Vector12d stack(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  Vector12d x;
  x << a, b, c, d;
  return x;
}

// Central differences with step h: gradient from values, Hessian from analytic gradients.
// Relative errors |fd - an| / max(|an|, floor) returned through the out-parameters.
void fd_errors(const Fn& f, const Vector12d& x, double h, double& err_g, double& err_H) {
  Vector12d g;
  Matrix12d H;
  f(x, &g, &H);
  Vector12d g_fd;
  Matrix12d H_fd;
  for (int j = 0; j < 12; ++j) {
    Vector12d xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const double hh = xp[j] - xm[j];
    g_fd[j] = (f(xp, nullptr, nullptr) - f(xm, nullptr, nullptr)) / hh;
    Vector12d gp, gm;
    f(xp, &gp, nullptr);
    f(xm, &gm, nullptr);
    H_fd.col(j) = (gp - gm) / hh;
  }
  err_g = (g_fd - g).norm() / std::max(g.norm(), 1e-12);
  err_H = (H_fd - H).norm() / std::max(H.norm(), 1e-12);
}

void expect_fd(const Fn& f, const Vector12d& x, double h, double tol_g, double tol_H,
               const std::string& label) {
  double eg, eH;
  fd_errors(f, x, h, eg, eH);
  EXPECT_LE(eg, tol_g) << label;
  EXPECT_LE(eH, tol_H) << label;
  std::cout << "[ measured ] " << label << ": rel. FD error gradient " << eg << ", Hessian " << eH
            << "\n";
}

// Brute-force squared distances over a parameter grid (n steps per parameter).
double brute_pt(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c,
                int n) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Vector3d q = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
      best = std::min(best, (p - q).squaredNorm());
    }
  return best;
}
double brute_ee(const Vector3d& a0, const Vector3d& a1, const Vector3d& b0, const Vector3d& b1,
                int n) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const Vector3d p = a0 + (a1 - a0) * (double(i) / n), q = b0 + (b1 - b0) * (double(j) / n);
      best = std::min(best, (p - q).squaredNorm());
    }
  return best;
}

// A fixed random rigid motion + small shape noise, so no test sits on axis-aligned special
// cases by accident.
struct Scramble {
  Eigen::Matrix3d R;
  Vector3d t;
  explicit Scramble(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    R = Eigen::AngleAxisd(3 * U(rng), Vector3d(U(rng), U(rng), U(rng)).normalized())
            .toRotationMatrix();
    t = Vector3d(U(rng), U(rng), U(rng));
  }
  Vector3d operator()(const Vector3d& p) const { return R * p + t; }
};

const Vector3d T0(0, 0, 0), T1(1, 0, 0), T2(0, 1, 0);

}  // namespace

TEST(PrimitiveDistance, PointTriangleTypesValuesAndFiniteDifferences) {
  // One point in each of the seven Voronoi regions of a unit right triangle, under a random
  // rigid motion: the type, the value against brute force (grid 400, 4e-3 d + 1e-5: the grid's
  // own resolution), and FD (h = 1e-6, gradient rel 1e-7, Hessian 1e-6).
  struct Case {
    Vector3d p;
    PT type;
  };
  const Case cases[] = {{{0.2, 0.3, 0.5}, PT::kP_T},    {{0.5, -0.3, 0.4}, PT::kP_E0},
                        {{0.7, 0.7, -0.3}, PT::kP_E1},  {{-0.3, 0.5, 0.2}, PT::kP_E2},
                        {{-0.3, -0.4, 0.2}, PT::kP_T0}, {{1.3, -0.2, 0.1}, PT::kP_T1},
                        {{-0.2, 1.3, -0.1}, PT::kP_T2}};
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Scramble S(seed);
    for (const Case& c : cases) {
      const Vector3d p = S(c.p), a = S(T0), b = S(T1), t2 = S(T2);
      const std::string label = "PT type " + std::to_string(int(c.type)) + " seed " +
                                std::to_string(seed);
      EXPECT_EQ(point_triangle_distance_type(p, a, b, t2), c.type) << label;
      const double d2 = point_triangle_distance2(p, a, b, t2);
      EXPECT_NEAR(d2, brute_pt(p, a, b, t2, 400), 4e-3 * std::sqrt(d2) + 1e-5) << label;
      EXPECT_LE(d2, brute_pt(p, a, b, t2, 400) + 1e-14) << label;  // never above the true min
      if (seed == 1) expect_fd(pt_fn(c.type), stack(p, a, b, t2), 1e-6, 1e-7, 1e-6, label);
    }
  }
}

TEST(PrimitiveDistance, PointExactlyAboveAnEdgeIsC1) {
  // On the boundary of the face and edge regions the two formulas give the same value and
  // gradient (1e-12 relative), and each formula's Hessian matches its own FD (1e-6).
  const Vector3d p(0.5, 0.0, 0.4);
  const Vector12d x = stack(p, T0, T1, T2);
  Vector12d gT, gE;
  const double dT = point_triangle_distance2(p, T0, T1, T2, PT::kP_T, &gT, nullptr);
  const double dE = point_triangle_distance2(p, T0, T1, T2, PT::kP_E0, &gE, nullptr);
  EXPECT_NEAR(dT, 0.16, 1e-14);
  EXPECT_NEAR(dE, 0.16, 1e-14);
  EXPECT_LE((gT - gE).norm(), 1e-12 * gT.norm());
  expect_fd(pt_fn(PT::kP_T), x, 1e-6, 1e-7, 1e-6, "above edge, plane formula");
  expect_fd(pt_fn(PT::kP_E0), x, 1e-6, 1e-7, 1e-6, "above edge, line formula");
  // The same above a vertex: plane, line and point formulas agree in value and gradient.
  Vector12d gV;
  const double dV = point_triangle_distance2(Vector3d(0, 0, 0.4), T0, T1, T2, PT::kP_T0, &gV,
                                             nullptr);
  point_triangle_distance2(Vector3d(0, 0, 0.4), T0, T1, T2, PT::kP_T, &gT, nullptr);
  EXPECT_NEAR(dV, 0.16, 1e-14);
  EXPECT_LE((gT - gV).norm(), 1e-12 * gV.norm());
}

TEST(PrimitiveDistance, PointTriangleDegenerateInputsStayFinite) {
  // Coincident point and corner: d2 = 0, gradient 0, Hessian 2[I -I; -I I] (exact).
  Vector12d g;
  Matrix12d H;
  EXPECT_EQ(point_triangle_distance_type(T0, T0, T1, T2), PT::kP_T0);
  EXPECT_EQ(point_triangle_distance2(T0, T0, T1, T2, &g, &H), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
  EXPECT_DOUBLE_EQ(H(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(H(0, 3), -2.0);
  // A point in the triangle's plane (d2 = 0 of the plane formula): finite, FD-consistent.
  const Vector3d in(0.2, 0.3, 0.0);
  EXPECT_EQ(point_triangle_distance2(in, T0, T1, T2, &g, &H), 0.0);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
  expect_fd(pt_fn(PT::kP_T), stack(in, T0, T1, T2), 1e-6, 1e-7, 1e-6, "point in plane");
  // Collinear triangle and a triangle with two coincident corners: never kP_T, finite
  // derivatives even when the plane type is forced, value = brute force.
  const Vector3d p(0.3, 0.4, 0.2);
  for (const Vector3d& c2 : {Vector3d(0.5, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 0, 0)}) {
    EXPECT_NE(point_triangle_distance_type(p, T0, T1, c2), PT::kP_T);
    const double d2 = point_triangle_distance2(p, T0, T1, c2, &g, &H);
    EXPECT_NEAR(d2, brute_pt(p, T0, T1, c2, 400), 1e-6);
    EXPECT_TRUE(g.allFinite() && H.allFinite());
    const double forced = point_triangle_distance2(p, T0, T1, c2, PT::kP_T, &g, &H);
    EXPECT_TRUE(std::isfinite(forced) && g.allFinite() && H.allFinite());
  }
  // Every point coincident.
  EXPECT_EQ(point_triangle_distance2(T0, T0, T0, T0, PT::kP_T, &g, &H), 0.0);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
}

TEST(PrimitiveDistance, EdgeEdgeTypesValuesAndFiniteDifferences) {
  // Edge a = (0,0,0)-(1,0,0); edge b placed so each of the nine types is the closest pair.
  struct Case {
    Vector3d b0, b1;
    EE type;
  };
  const Case cases[] = {
      {{0.4, -0.5, 0.3}, {0.6, 0.5, 0.35}, EE::kEA_EB},
      {{-0.3, -0.2, 0.3}, {-0.6, -0.8, 0.4}, EE::kEA0_EB0},
      {{-0.6, -0.8, 0.4}, {-0.3, -0.2, 0.3}, EE::kEA0_EB1},
      {{1.3, -0.2, 0.3}, {1.6, -0.8, 0.4}, EE::kEA1_EB0},
      {{1.6, -0.8, 0.4}, {1.3, -0.2, 0.3}, EE::kEA1_EB1},
      {{0.5, 0.1, 0.3}, {0.7, 0.8, 0.9}, EE::kEA_EB0},
      {{0.7, 0.8, 0.9}, {0.5, 0.1, 0.3}, EE::kEA_EB1},
      {{-0.3, -0.5, 0.3}, {-0.3, 0.5, 0.4}, EE::kEA0_EB},
      {{1.3, -0.5, 0.3}, {1.35, 0.5, 0.4}, EE::kEA1_EB},
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Scramble S(seed + 10);
    for (const Case& c : cases) {
      const Vector3d a0 = S(T0), a1 = S(T1), b0 = S(c.b0), b1 = S(c.b1);
      const std::string label = "EE type " + std::to_string(int(c.type)) + " seed " +
                                std::to_string(seed);
      EXPECT_EQ(edge_edge_distance_type(a0, a1, b0, b1), c.type) << label;
      const double d2 = edge_edge_distance2(a0, a1, b0, b1);
      EXPECT_NEAR(d2, brute_ee(a0, a1, b0, b1, 1000), 4e-3 * std::sqrt(d2) + 1e-5) << label;
      EXPECT_LE(d2, brute_ee(a0, a1, b0, b1, 1000) + 1e-14) << label;
      if (seed == 1) expect_fd(ee_fn(c.type), stack(a0, a1, b0, b1), 1e-6, 1e-7, 1e-6, label);
    }
  }
}

TEST(PrimitiveDistance, NearParallelAndParallelEdges) {
  // Edges 0.3 apart at angles 1e-2 and 1e-3 rad, crossing in projection: line-line type;
  // its value is 0.09 (the lines' separation, exact to 1e-12) and its FD matches (h = 1e-7,
  // gradient 1e-6, Hessian 1e-4: the Hessian grows like 1/angle^2, so roundoff in the
  // differences grows too).
  for (double ang : {1e-2, 1e-3}) {
    const Vector3d a0(0, 0, 0), a1(1, 0, 0);
    const Vector3d b0(0.5 - 0.4 * std::cos(ang), -0.4 * std::sin(ang), 0.3),
        b1(0.5 + 0.4 * std::cos(ang), 0.4 * std::sin(ang), 0.3);
    EXPECT_EQ(edge_edge_distance_type(a0, a1, b0, b1), EE::kEA_EB) << ang;
    EXPECT_NEAR(edge_edge_distance2(a0, a1, b0, b1), 0.09, 1e-12);
    expect_fd(ee_fn(EE::kEA_EB), stack(a0, a1, b0, b1), 1e-7, 1e-6, 1e-4,
              "near-parallel " + std::to_string(ang));
  }
  // Exactly parallel, overlapping: not line-line, value exact (0.09 + 0 offset), finite, and
  // the forced line-line type falls back to the same value.
  const Vector3d a0(0, 0, 0), a1(1, 0, 0), b0(0.2, 0, 0.3), b1(1.4, 0, 0.3);
  const EE type = edge_edge_distance_type(a0, a1, b0, b1);
  EXPECT_NE(type, EE::kEA_EB);
  Vector12d g;
  Matrix12d H;
  EXPECT_NEAR(edge_edge_distance2(a0, a1, b0, b1, &g, &H), 0.09, 1e-15);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
  EXPECT_NEAR(edge_edge_distance2(a0, a1, b0, b1, EE::kEA_EB, &g, &H), 0.09, 1e-15);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
  expect_fd(ee_fn(type), stack(a0, a1, b0, b1), 1e-6, 1e-7, 1e-6, "parallel, fallback type");
  // Collinear, overlapping edges: d2 = 0, finite.
  EXPECT_EQ(edge_edge_distance2(a0, a1, Vector3d(0.5, 0, 0), Vector3d(2, 0, 0), &g, &H), 0.0);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
}

TEST(PrimitiveDistance, EdgeEdgeDegenerateInputsStayFinite) {
  Vector12d g;
  Matrix12d H;
  const Vector3d a0(0, 0, 0), a1(1, 0, 0), b1(0.3, 1, 0.5);
  // Shared (coincident) endpoint: point-point, d2 = 0, gradient 0.
  EXPECT_EQ(edge_edge_distance_type(a0, a1, a0, b1), EE::kEA0_EB0);
  EXPECT_EQ(edge_edge_distance2(a0, a1, a0, b1, &g, &H), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
  EXPECT_TRUE(H.allFinite());
  // Crossing edges (d2 = 0 of the line-line formula): finite and FD-consistent.
  const Vector3d c0(0.5, -0.5, 0), c1(0.5, 0.5, 0);
  EXPECT_EQ(edge_edge_distance2(a0, a1, c0, c1, &g, &H), 0.0);
  EXPECT_TRUE(g.allFinite() && H.allFinite());
  expect_fd(ee_fn(EE::kEA_EB), stack(a0, a1, c0, c1), 1e-6, 1e-7, 1e-6, "crossing edges");
  // Zero-length edges, forced into every type: finite, and the classified value is exact.
  const Vector3d p(0.4, 0.3, 0.2);
  EXPECT_NEAR(edge_edge_distance2(a0, a1, p, p), 0.13, 1e-15);
  EXPECT_NEAR(edge_edge_distance2(p, p, a0, a1), 0.13, 1e-15);
  EXPECT_NEAR(edge_edge_distance2(p, p, a0, a0), 0.29, 1e-15);
  for (int t = 0; t <= int(EE::kEA_EB); ++t) {
    const double v = edge_edge_distance2(p, p, a0, a1, EE(t), &g, &H);
    EXPECT_TRUE(std::isfinite(v) && g.allFinite() && H.allFinite()) << t;
    const double w = edge_edge_distance2(a0, a0, a0, a0, EE(t), &g, &H);
    EXPECT_TRUE(std::isfinite(w) && g.allFinite() && H.allFinite()) << t;
  }
}

TEST(PrimitiveDistance, RandomPairsMatchBruteForce) {
  // 300 random point-triangle and edge-edge pairs: the classified distance equals the
  // brute-force minimum (grids 300 / 600) to the grid's resolution and is never above it.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const auto R = [&] { return Vector3d(U(rng), U(rng), U(rng)); };
  for (int k = 0; k < 300; ++k) {
    const Vector3d p = R(), a = R(), b = R(), c = R(), d = R();
    const double pt = point_triangle_distance2(p, a, b, c);
    const double pt_bf = brute_pt(p, a, b, c, 300);
    EXPECT_LE(pt, pt_bf + 1e-14);
    EXPECT_GE(pt, pt_bf - 5e-2 * std::sqrt(pt_bf) - 5e-4) << k;
    const double ee = edge_edge_distance2(p, a, b, d);
    const double ee_bf = brute_ee(p, a, b, d, 600);
    EXPECT_LE(ee, ee_bf + 1e-14);
    EXPECT_GE(ee, ee_bf - 2e-2 * std::sqrt(ee_bf) - 1e-4) << k;
  }
}

TEST(PrimitiveDistance, CrossSquaredNormFiniteDifferences) {
  // |ea x eb|^2 (the mollifier's argument): value and FD (1e-7 / 1e-6), also for parallel
  // edges where it is 0 and its gradient vanishes.
  const Scramble S(99);
  const Vector12d x = stack(S(T0), S(T1), S(Vector3d(0.3, -0.4, 0.2)), S(Vector3d(0.6, 0.5, 0.1)));
  const Fn f = [](const Vector12d& y, Vector12d* g, Matrix12d* H) {
    return edge_edge_cross_squarednorm(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6),
                                       y.segment<3>(9), g, H);
  };
  const Vector3d ea = x.segment<3>(3) - x.segment<3>(0), eb = x.segment<3>(9) - x.segment<3>(6);
  EXPECT_NEAR(f(x, nullptr, nullptr), ea.cross(eb).squaredNorm(), 1e-14);
  expect_fd(f, x, 1e-6, 1e-7, 1e-6, "cross squared norm");
  Vector12d g;
  Matrix12d H;
  EXPECT_EQ(edge_edge_cross_squarednorm(T0, T1, T2, T2 + Vector3d(2, 0, 0), &g, &H), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
}
