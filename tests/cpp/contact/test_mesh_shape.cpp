// Tests of MeshShape, the triangle-mesh obstacle: phi and the normal against a brute-force
// closest point and a winding-number inside test (solid mode) on an icosphere and a box mesh;
// the shell mode of an open mesh; finite differences of phi's gradient and of the normal's
// Jacobian (the Hessian) on face, edge and vertex features inside and outside (icosphere,
// box, torus); flipping of inside-out meshes; refusal of bad input; use through
// ObstacleShape/PosedObstacle; and the contact barrier against a fine sphere mesh versus the
// analytic Sphere, within the mesh's chordal error.
#include "fabricdrape/contact/mesh_shape.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "fabricdrape/collision/point_triangle.hpp"
#include "fabricdrape/collision/pseudo_normals.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/contact/obstacle_shape.hpp"
#include "support/shapes.hpp"

using namespace fabricdrape;
using fabricdrape::test::Shape;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Brute-force closest point: every triangle, with the library's point-triangle routine
// (itself tested against an independent Ericson implementation in test_point_triangle.cpp);
// no tree, no feature logic.
struct Brute {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance = kInf;
};

Brute brute_force(const Shape& s, const Eigen::Vector3d& p) {
  Brute best;
  for (int f = 0; f < s.F.rows(); ++f) {
    const PointTriangleClosest c =
        closest_point_on_triangle(p, s.V.row(s.F(f, 0)).transpose(), s.V.row(s.F(f, 1)).transpose(),
                                  s.V.row(s.F(f, 2)).transpose());
    const double d = (p - c.point).norm();
    if (d < best.distance) best = {c.point, d};
  }
  return best;
}

// Independent inside test (no normals): the generalized winding number, the solid angles of
// the faces seen from p over 4 pi (Van Oosterom & Strackee, IEEE TBME 30(2), 1983).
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

// A box mesh: the unit cube of shapes.hpp mapped to [-a, a] x [-b, b] x [-c, c] + offset
// (a positive scaling keeps the outward orientation).
Shape box_mesh(const Eigen::Vector3d& half, const Eigen::Vector3d& offset) {
  Shape s = test::cube();
  for (Eigen::Index i = 0; i < s.V.rows(); ++i)
    s.V.row(i) = ((2.0 * s.V.row(i).transpose() - Eigen::Vector3d::Ones()).cwiseProduct(half) +
                  offset)
                     .transpose();
  return s;
}

// Random points in and around the mesh: a third uniformly in a box 3x the mesh size, a
// third within 1e-2 m of random surface points, a third within 1e-6 m of vertices and edge
// midpoints (where the sign comes from the vertex and edge pseudo-normals).
Eigen::MatrixX3d sample_points(const Shape& s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const Eigen::Vector3d lo = s.V.colwise().minCoeff(), hi = s.V.colwise().maxCoeff();
  const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dir(U(rng), U(rng), U(rng));
    const int f = std::uniform_int_distribution<int>(0, static_cast<int>(s.F.rows()) - 1)(rng);
    Eigen::Vector3d p;
    if (i % 3 == 0) {
      p = mid + 1.5 * half.cwiseProduct(dir);
    } else if (i % 3 == 1) {
      double u = U01(rng), v = U01(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      p = (1 - u - v) * s.V.row(s.F(f, 0)).transpose() + u * s.V.row(s.F(f, 1)).transpose() +
          v * s.V.row(s.F(f, 2)).transpose() + 1e-2 * dir;
    } else {
      p = (i % 2) ? Eigen::Vector3d(s.V.row(s.F(f, 0)).transpose())
                  : Eigen::Vector3d(0.5 * (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1))).transpose());
      p += 1e-6 * dir;
    }
    P.row(i) = p.transpose();
  }
  return P;
}

// phi, sign and normal of a solid MeshShape against the oracles at 1,000 points.
void check_solid_against_oracle(const Shape& s, const MeshShape& shape, const std::string& label) {
  ASSERT_TRUE(shape.solid()) << label;
  const Eigen::MatrixX3d P = sample_points(s, 1000, 7);
  int signs = 0, inside = 0;
  double worst_phi = 0, worst_foot = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    const Brute b = brute_force(s, p);
    const SdfSample smp = shape.evaluate(p);
    ASSERT_EQ(shape.distance_m(p), smp.phi_m) << label << " point " << i;
    worst_phi = std::max(worst_phi, std::abs(std::abs(smp.phi_m) - b.distance));
    ASSERT_NEAR(std::abs(smp.phi_m), b.distance, 1e-12) << label << " point " << i;
    ASSERT_NEAR(smp.normal.norm(), 1.0, 1e-12) << label << " point " << i;
    if (b.distance > 1e-9) {
      const double w = winding_number(s, p);
      ASSERT_TRUE(std::abs(w) < 1e-6 || std::abs(w - 1) < 1e-6) << "winding " << w;
      const bool in = w > 0.5;
      ASSERT_EQ(smp.phi_m < 0, in) << label << " point " << i << " phi " << smp.phi_m;
      inside += in;
      // The normal is the gradient: the foot p - phi n is a closest point of the mesh.
      const double foot = brute_force(s, p - smp.phi_m * smp.normal).distance;
      worst_foot = std::max(worst_foot, foot);
      ASSERT_LE(foot, 1e-12) << label << " point " << i;
      ++signs;
    }
  }
  std::printf("[ measured ] %s: max |phi| - oracle = %.2e m, max foot distance = %.2e m, "
              "%d signs checked (%d inside)\n",
              label.c_str(), worst_phi, worst_foot, signs, inside);
  EXPECT_GT(signs, 600) << label;
  EXPECT_GT(inside, 100) << label;
}

// Feature (kind, index) of the closest point: the Hessian formula is one smooth expression
// while it does not change.
std::pair<int, int> feature_of(const MeshShape& m, const Eigen::Vector3d& p) {
  const ClosestPoint c = m.tree().closest_point(p);
  return {static_cast<int>(c.feature), c.feature_index};
}

struct FdCounts {
  int by_kind[2][3] = {{0, 0, 0}, {0, 0, 0}};  // [inside][face, edge, vertex]
  double worst_grad = 0, worst_hess = 0;
};

// Central differences with step h of phi (against the normal) and of the normal (against the
// Hessian) at points p whose closest feature is the same at every p +- h e_i. Gradient:
// absolute 1e-6 on the unit normal; Hessian: 1e-6 x max(|H|_F, 1/m) (truncation ~ h^2/d^2
// = 1e-8 relative at d >= 1 mm, rounding ~ 1e-16/h = 1e-9 absolute).
void fd_check(const MeshShape& m, const Eigen::Vector3d& p, double h, FdCounts& counts,
              const std::string& label) {
  const auto f0 = feature_of(m, p);
  for (int i = 0; i < 3; ++i)
    for (double sgn : {-1.0, 1.0}) {
      Eigen::Vector3d q = p;
      q[i] += sgn * h;
      if (feature_of(m, q) != f0) return;  // a Voronoi boundary inside the stencil
    }
  const SdfSample s = m.evaluate(p);
  Eigen::Vector3d g_fd;
  Eigen::Matrix3d H_fd;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d a = p, b = p;
    a[i] += h;
    b[i] -= h;
    const double step = a[i] - b[i];  // the representable 2h
    g_fd[i] = (m.distance_m(a) - m.distance_m(b)) / step;
    H_fd.col(i) = (m.evaluate(a).normal - m.evaluate(b).normal) / step;
  }
  const double eg = (g_fd - s.normal).norm();
  const double eh = (H_fd - s.hessian_1_m).norm() / std::max(s.hessian_1_m.norm(), 1.0);
  counts.worst_grad = std::max(counts.worst_grad, eg);
  counts.worst_hess = std::max(counts.worst_hess, eh);
  EXPECT_LE(eg, 1e-6) << label << " at " << p.transpose() << " phi " << s.phi_m;
  EXPECT_LE(eh, 1e-6) << label << " at " << p.transpose() << " phi " << s.phi_m << "\nH=\n"
                      << s.hessian_1_m << "\nFD=\n" << H_fd;
  ++counts.by_kind[s.phi_m < 0][f0.first];
}

// Points at distance 1-30 mm from random surface points, vertices and edge midpoints (both
// sides), and along vertex pseudo-normals; points nearer than 1 mm to the surface are skipped.
FdCounts fd_sweep(const Shape& s, const MeshShape& m, int n, unsigned seed, const std::string& label) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1), D(1e-3, 3e-2);
  FdCounts counts;
  const double h = 1e-7;
  for (int k = 0; k < n; ++k) {
    const int f = std::uniform_int_distribution<int>(0, static_cast<int>(s.F.rows()) - 1)(rng);
    Eigen::Vector3d base;
    if (k % 4 == 3) {
      // Along a vertex pseudo-normal (perturbed): lands in the vertex's small Voronoi cone.
      const int v = s.F(f, 0);
      const Eigen::Vector3d nv = m.tree().pseudo_normals().vertex.row(v).transpose();
      const Eigen::Vector3d p = s.V.row(v).transpose() +
                                D(rng) * (nv + 0.05 * Eigen::Vector3d(U(rng), U(rng), U(rng))).normalized();
      if (m.tree().closest_point(p).distance >= 1e-3) fd_check(m, p, h, counts, label);
      continue;
    }
    if (k % 3 == 0) {
      double u = U01(rng), v = U01(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      base = (1 - u - v) * s.V.row(s.F(f, 0)).transpose() + u * s.V.row(s.F(f, 1)).transpose() +
             v * s.V.row(s.F(f, 2)).transpose();
    } else if (k % 3 == 1) {
      base = s.V.row(s.F(f, 0)).transpose();
    } else {
      base = 0.5 * (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1))).transpose();
    }
    const Eigen::Vector3d p = base + D(rng) * Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    if (m.tree().closest_point(p).distance < 1e-3) continue;  // keep h^2/d^2 small
    fd_check(m, p, h, counts, label);
  }
  std::printf("[ measured ] %s FD: outside face/edge/vertex %d/%d/%d, inside %d/%d/%d; "
              "max gradient error %.2e, max relative Hessian error %.2e\n",
              label.c_str(), counts.by_kind[0][0], counts.by_kind[0][1], counts.by_kind[0][2],
              counts.by_kind[1][0], counts.by_kind[1][1], counts.by_kind[1][2], counts.worst_grad,
              counts.worst_hess);
  return counts;
}

Pose tilted_pose() {
  Pose X;
  X.R_WS = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.p_WS = Eigen::Vector3d(0.1, 0.9, -0.2);
  return X;
}

}  // namespace

TEST(MeshShape, SolidIcosphereMatchesBruteForceAndWindingNumber) {
  const Shape s = test::icosphere(3, 0.15, {0.02, 0.3, -0.01});
  check_solid_against_oracle(s, MeshShape(s.V, s.F), "icosphere");
}

TEST(MeshShape, SolidBoxMeshMatchesBruteForceAndWindingNumber) {
  const Shape s = box_mesh({0.15, 0.1, 0.05}, {0.0, 0.1, 0.03});
  check_solid_against_oracle(s, MeshShape(s.V, s.F), "box");
}

TEST(MeshShape, GradientAndHessianMatchFiniteDifferences) {
  // Outside: faces, edges and vertices of all three. Inside: faces, and on the torus (not
  // convex) also edges, where the Hessian (P - n n^T)/phi has phi < 0.
  const Shape ico = test::icosphere(2, 0.1);
  const Shape box = box_mesh({0.15, 0.1, 0.05}, {0.0, 0.1, 0.0});
  const Shape tor = test::torus(0.12, 0.05, 24, 12);
  const std::vector<std::pair<const Shape*, std::string>> cases = {
      {&ico, "icosphere"}, {&box, "box"}, {&tor, "torus"}};
  for (const auto& [s, label] : cases) {
    const MeshShape m(s->V, s->F);
    const FdCounts c = fd_sweep(*s, m, 900, 11, label);
    for (int kind = 0; kind < 3; ++kind) EXPECT_GT(c.by_kind[0][kind], 20) << label << " " << kind;
    EXPECT_GT(c.by_kind[1][0], 20) << label;
    if (label == "torus") EXPECT_GT(c.by_kind[1][1], 5) << "torus: inside edge features";
  }
}

TEST(MeshShape, OpenMeshIsAShellOfHalfThicknessBand) {
  // An icosphere with a cap of faces removed (a hole): phi = unsigned distance - band on
  // both sides, against the brute force; FD of the shell's gradient and Hessian.
  const Shape full = test::icosphere(3, 0.1);
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < full.F.rows(); ++f) {
    const double yc = (full.V(full.F(f, 0), 1) + full.V(full.F(f, 1), 1) + full.V(full.F(f, 2), 1)) / 3;
    if (yc < 0.08) faces.push_back(full.F.row(f).transpose());
  }
  Shape s;
  s.V = full.V;
  s.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) s.F.row(i) = faces[i].transpose();
  MeshShapeOptions o;
  o.band_m = 1.5e-3;
  const MeshShape m(s.V, s.F, o);
  EXPECT_FALSE(m.solid());
  EXPECT_EQ(m.band_m(), 1.5e-3);
  EXPECT_GT(m.check().boundary_edges, 0);
  ASSERT_FALSE(m.warnings().empty());
  EXPECT_NE(m.warnings()[0].find("thin shell"), std::string::npos) << m.warnings()[0];
  const Eigen::MatrixX3d P = sample_points(s, 1000, 3);
  int inside_ball_positive = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    const double want = brute_force(s, p).distance - o.band_m;
    ASSERT_NEAR(m.distance_m(p), want, 1e-12) << i;
    ASSERT_NEAR(m.evaluate(p).phi_m, want, 1e-12) << i;
    // Both sides of the shell are "outside": a point inside the (open) ball, off the band,
    // has phi > 0.
    if (p.norm() < 0.09 && want > 0) ++inside_ball_positive;
  }
  EXPECT_GT(inside_ball_positive, 50);
  const FdCounts c = fd_sweep(s, m, 900, 5, "open icosphere (shell)");
  for (int kind = 0; kind < 3; ++kind) EXPECT_GT(c.by_kind[0][kind], 20) << kind;
  // On the surface: phi = -band, a unit normal, Hessian 0, no NaN.
  const SdfSample on = m.evaluate(s.V.row(s.F(0, 0)).transpose());
  EXPECT_NEAR(on.phi_m, -o.band_m, 1e-15);
  EXPECT_NEAR(on.normal.norm(), 1.0, 1e-12);
  EXPECT_EQ(on.hessian_1_m.norm(), 0.0);
}

TEST(MeshShape, InsideOutClosedMeshIsFlippedWithAWarningOrRefused) {
  const Shape s = test::icosphere(2, 0.1);
  Shape inv = s;
  inv.F.col(1).swap(inv.F.col(2));
  const MeshShape good(s.V, s.F), flipped(inv.V, inv.F);
  EXPECT_FALSE(good.flipped());
  EXPECT_TRUE(good.warnings().empty());
  EXPECT_TRUE(flipped.flipped());
  EXPECT_TRUE(flipped.solid());
  EXPECT_GT(flipped.check().signed_volume, 0.0);
  ASSERT_EQ(flipped.warnings().size(), 1u);
  EXPECT_NE(flipped.warnings()[0].find("inside-out"), std::string::npos);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d(0.2, 0.1, 0.0),
                                   Eigen::Vector3d(0.0, 0.1 + 1e-4, 0.0)}) {
    EXPECT_EQ(flipped.distance_m(p), good.distance_m(p));
    EXPECT_LE((flipped.evaluate(p).normal - good.evaluate(p).normal).norm(), 1e-15);
  }
  EXPECT_LT(flipped.distance_m(Eigen::Vector3d::Zero()), 0.0);
  MeshShapeOptions refuse;
  refuse.flip_inside_out = false;
  try {
    MeshShape(inv.V, inv.F, refuse);
    ADD_FAILURE() << "an inside-out mesh must be refused with flip_inside_out = false";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("signed volume"), std::string::npos) << e.what();
  }
}

TEST(MeshShape, BadInputIsRefusedAndNothingIsNaN) {
  const Shape s = test::icosphere(1, 0.1);
  EXPECT_THROW(MeshShape(Eigen::MatrixX3d(0, 3), Eigen::MatrixX3i(0, 3)), InvalidInput);
  Shape nan = s;
  nan.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MeshShape(nan.V, nan.F), InvalidInput);
  Shape idx = s;
  idx.F(2, 0) = static_cast<int>(s.V.rows());
  EXPECT_THROW(MeshShape(idx.V, idx.F), InvalidInput);
  for (double band : {0.0, -1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    MeshShapeOptions o;
    o.band_m = band;
    try {
      MeshShape(s.V, s.F, o);
      ADD_FAILURE() << "band_m " << band << " accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("band_m"), std::string::npos) << e.what();
    }
  }
  const MeshShape m(s.V, s.F);
  EXPECT_TRUE(std::isnan(m.distance_m(Eigen::Vector3d(0, std::nan(""), 0))));
  EXPECT_THROW(m.evaluate(Eigen::Vector3d(kInf, 0, 0)), InvalidInput);
  // On the surface (a vertex, an edge midpoint, a face centre) and at the centre: finite.
  const Eigen::Vector3d v0 = s.V.row(s.F(0, 0)).transpose(), v1 = s.V.row(s.F(0, 1)).transpose(),
                        v2 = s.V.row(s.F(0, 2)).transpose();
  const std::vector<Eigen::Vector3d> on_surface = {v0, 0.5 * (v0 + v1), (v0 + v1 + v2) / 3.0,
                                                   Eigen::Vector3d::Zero()};
  for (const Eigen::Vector3d& p : on_surface) {
    const SdfSample smp = m.evaluate(p);
    EXPECT_TRUE(std::isfinite(smp.phi_m) && smp.normal.allFinite() && smp.hessian_1_m.allFinite());
    EXPECT_NEAR(smp.normal.norm(), 1.0, 1e-12);
  }
  // A degenerate face (repeated index) is accepted and reported.
  Shape deg = s;
  deg.F.conservativeResize(deg.F.rows() + 1, 3);
  deg.F.row(deg.F.rows() - 1) = Eigen::RowVector3i(0, 0, 1);
  const MeshShape md(deg.V, deg.F);
  bool reported = false;
  for (const std::string& w : md.warnings()) reported |= w.find("degenerate") != std::string::npos;
  EXPECT_TRUE(reported);
}

TEST(MeshShape, WorksThroughObstacleShapeAndPosedObstacle) {
  const Shape s = test::icosphere(2, 0.1);
  const MeshShape m(s.V, s.F);
  const ObstacleShape os{ShapeGeometry(m)};
  EXPECT_EQ(os.kind(), "mesh");
  EXPECT_TRUE(check_shape(ShapeGeometry(m)).empty());
  // Copies share the immutable tree.
  const MeshShape copy = std::get<MeshShape>(os.geometry());
  EXPECT_EQ(&copy.tree().V(), &m.tree().V());
  const Pose X = tilted_pose();
  const PosedObstacle ob(m, X);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-0.15, 0.15);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d pS(U(rng), U(rng), U(rng));
    const Eigen::Vector3d pW = X.R_WS * pS + X.p_WS;
    const SdfSample a = m.evaluate(pS), b = ob.evaluate_world(pW);
    EXPECT_NEAR(b.phi_m, a.phi_m, 1e-15);
    EXPECT_NEAR(ob.distance_m(pW), a.phi_m, 1e-15);
    EXPECT_LE((b.normal - X.R_WS * a.normal).norm(), 1e-14);
    EXPECT_LE((b.hessian_1_m - X.R_WS * a.hessian_1_m * X.R_WS.transpose()).norm(),
              1e-12 * std::max(1.0, a.hessian_1_m.norm()));
  }
}

TEST(MeshShape, ContactBarrierGradientAndHessianFiniteDifferences) {
  // Nodes in the barrier band of a tilted torus mesh (convex and saddle regions), on face,
  // edge and vertex features; central differences of the barrier energy (step 1e-4 gap).
  const Shape s = test::torus(0.12, 0.05, 24, 12);
  const MeshShape m(s.V, s.F);
  const Pose X = tilted_pose();
  const PosedObstacle ob(m, X);
  const double dhat = kDefaultBarrierSupport_m, t = kDefaultContactOffset_m;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1), G(0.05, 0.95);
  std::vector<Eigen::Vector3d> nodes;
  std::vector<double> gaps;
  for (int k = 0; nodes.size() < 30 && k < 10000; ++k) {
    const int f = std::uniform_int_distribution<int>(0, static_cast<int>(s.F.rows()) - 1)(rng);
    const Eigen::Vector3d base = (k % 3 == 0) ? Eigen::Vector3d(s.V.row(s.F(f, 0)).transpose())
                                 : (k % 3 == 1)
                                     ? Eigen::Vector3d(0.5 * (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1))).transpose())
                                     : Eigen::Vector3d((s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2))).transpose() / 3);
    const double gap = G(rng) * dhat;
    // A point at distance t + gap in a random outward direction, on a stable feature.
    const Eigen::Vector3d pS = base + (t + gap) * (m.evaluate(base).normal + 0.5 * Eigen::Vector3d(U(rng), U(rng), U(rng))).normalized();
    const double phi = m.distance_m(pS);
    if (!(phi - t > 0.02 * dhat && phi - t < 0.98 * dhat)) continue;
    const double h = 1e-4 * (phi - t);
    const auto f0 = feature_of(m, pS);
    bool stable = true;
    for (int i = 0; i < 3 && stable; ++i)
      for (double sg : {-1.0, 1.0}) {
        Eigen::Vector3d q = pS;
        q[i] += sg * h;
        // the world stencil is rotated; a 2h ball covers it
        stable &= feature_of(m, q) == f0;
      }
    if (!stable) continue;
    nodes.push_back(X.R_WS * pS + X.p_WS);
    gaps.push_back(phi - t);
  }
  ASSERT_EQ(nodes.size(), 30u);
  const int n = static_cast<int>(nodes.size());
  Eigen::VectorXd x(3 * n), mass = Eigen::VectorXd::Constant(n, 2e-5);
  for (int i = 0; i < n; ++i) x.segment<3>(3 * i) = nodes[i];
  const ContactBarrier B(mass, {ob});
  ASSERT_TRUE(B.admissible(x));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n);
  B.add_gradient(x, g);
  Triplets trip;
  B.add_hessian(x, trip, false);
  Eigen::SparseMatrix<double> Hs(3 * n, 3 * n);
  Hs.setFromTriplets(trip.begin(), trip.end());
  const Eigen::MatrixXd H(Hs);
  double worst_g = 0, worst_h = 0;
  for (int i = 0; i < n; ++i) {
    const double h = 1e-4 * gaps[i];
    for (int a = 0; a < 3; ++a) {
      Eigen::VectorXd xp = x, xm = x;
      xp[3 * i + a] += h;
      xm[3 * i + a] -= h;
      const double step = xp[3 * i + a] - xm[3 * i + a];
      const double gfd = (B.value(xp) - B.value(xm)) / step;
      Eigen::VectorXd gp = Eigen::VectorXd::Zero(3 * n), gm = Eigen::VectorXd::Zero(3 * n);
      B.add_gradient(xp, gp);
      B.add_gradient(xm, gm);
      const Eigen::VectorXd hfd = (gp - gm) / step;
      const double gref = g.segment<3>(3 * i).norm(), href = H.middleRows(3 * i, 3).norm();
      worst_g = std::max(worst_g, std::abs(gfd - g[3 * i + a]) / gref);
      worst_h = std::max(worst_h, (hfd - H.col(3 * i + a)).norm() / href);
    }
  }
  std::printf("[ measured ] barrier on a torus mesh: max relative FD error gradient %.2e, "
              "Hessian %.2e\n", worst_g, worst_h);
  EXPECT_LE(worst_g, 1e-5);
  EXPECT_LE(worst_h, 1e-5);
}

TEST(MeshShape, ContactBarrierOnFineSphereMeshMatchesAnalyticSphereWithinChordalError) {
  // Icosphere of 20,480 faces inscribed in the sphere of radius r. Its chordal error: the
  // mesh lies inside the ball, at most delta = r - min over faces of the distance of the
  // face plane from the centre, so 0 <= phi_mesh - phi_sphere <= delta outside; and its
  // normals differ from the radial direction by at most 2 theta_c, theta_c the largest angle
  // between a face normal and its corners' radii (the normal cone of a face or vertex is
  // within theta_c of the radius there, and p's radius lies between). Hence per node
  //   |F_mesh - F_sphere| <= |dN/dd|(gap_sphere) delta + N_sphere 2 theta_c
  // (|dN/dd| decreases with the gap, and the mesh gap is the larger).
  const double r = 0.1;
  const Eigen::Vector3d c(0.0, 0.4, 0.0);
  const Shape s = test::icosphere(5, r, c);
  double delta = 0, theta_c = 0;
  for (int f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)).transpose() - c, b = s.V.row(s.F(f, 1)).transpose() - c,
                          d = s.V.row(s.F(f, 2)).transpose() - c;
    const Eigen::Vector3d n = (b - a).cross(d - a).normalized();
    delta = std::max(delta, r - n.dot(a));
    for (const Eigen::Vector3d& v : {a, b, d})
      theta_c = std::max(theta_c, std::acos(std::min(1.0, n.dot(v.normalized()))));
  }
  const MeshShape m(s.V, s.F);
  const PosedObstacle mesh_ob(m, Pose{}), sphere_ob(Sphere{r}, Pose{Eigen::Matrix3d::Identity(), c});
  const double dhat = kDefaultBarrierSupport_m, t = kDefaultContactOffset_m;
  std::mt19937 rng(4);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> G(0.05, 0.9);
  const int n = 400;
  Eigen::VectorXd x(3 * n), mass = Eigen::VectorXd::Constant(n, 3e-5);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(N01(rng), N01(rng), N01(rng)).normalized();
    x.segment<3>(3 * i) = c + (r + t + G(rng) * dhat) * dir;
  }
  const ContactBarrier Bm(mass, {mesh_ob}), Bs(mass, {sphere_ob});
  ASSERT_TRUE(Bm.admissible(x));
  Eigen::VectorXd gm = Eigen::VectorXd::Zero(3 * n), gs = Eigen::VectorXd::Zero(3 * n);
  Bm.add_gradient(x, gm);
  Bs.add_gradient(x, gs);
  const double kappa = Bs.kappa_1_s2();
  double worst_ratio = 0, worst_diff = 0, worst_dphi = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = x.segment<3>(3 * i);
    const double phi_m = mesh_ob.distance_m(p), phi_s = sphere_ob.distance_m(p);
    EXPECT_GE(phi_m - phi_s, -1e-15);
    EXPECT_LE(phi_m - phi_s, delta + 1e-15);
    worst_dphi = std::max(worst_dphi, phi_m - phi_s);
    const double gap_s = phi_s - t;
    const double Ns = -mass[i] * kappa * ipc_barrier_d1(gap_s, dhat);
    const double dN = mass[i] * kappa * ipc_barrier_d2(gap_s, dhat);
    const double bound = dN * delta + Ns * 2.0 * theta_c;
    const double diff = (gm.segment<3>(3 * i) - gs.segment<3>(3 * i)).norm();
    EXPECT_LE(diff, bound) << "node " << i << " gap " << gap_s;
    worst_ratio = std::max(worst_ratio, diff / bound);
    worst_diff = std::max(worst_diff, diff / Ns);
  }
  std::printf("[ measured ] sphere mesh (20480 faces, r = 0.1 m): chordal error delta = %.3e m "
              "(max phi_mesh - phi_sphere seen %.3e m), theta_c = %.3e rad; max force "
              "difference / bound = %.3f, / N_sphere = %.3e\n",
              delta, worst_dphi, theta_c, worst_ratio, worst_diff);
}
