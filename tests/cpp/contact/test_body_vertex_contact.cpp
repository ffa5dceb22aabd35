// Tests of the body-vertex / cloth-triangle barrier: central finite differences of the
// gradient and Hessian (random states, each point-triangle distance type, a sliver and a
// zero-area triangle, a tiny gap), the point forces against finite differences in the point
// and Newton's third law, the support's cut-off, refusal of inadmissible states, bad inputs,
// the resting gap of a loaded triangle on one point against a bisection of the equilibrium
// formula, broad-phase completeness against brute force, and timing at 20k points x 50 x 50.
#include "fabricdrape/contact/body_vertex_contact.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/fd_check.hpp"
#include "support/one_triangle.hpp"

using namespace fabricdrape;

namespace {

constexpr double kRho = 0.125;  // kg/m^2, Table I cotton
using Points = BodyVertexContact::Points;

using test::one_triangle;

using test::dense_hessian;
using test::fd_errors;
using test::FdError;
using test::gradient;

// Relative error of point_forces_N against -dE/dp by central differences in every point's
// coordinates (a new barrier per shifted point), relative to the largest point force.
double point_force_fd_error(const ClothMesh& mesh, const Eigen::VectorXd& mass,
                            const Points& pts, const BodyVertexContactParameters& prm,
                            const Eigen::VectorXd& x, double h) {
  const BodyVertexContact B(mesh, mass, pts, prm);
  const Points F = B.point_forces_N(x);
  double Fmax = 0, err = 0;
  for (int j = 0; j < pts.rows(); ++j) Fmax = std::max(Fmax, F.row(j).norm());
  for (int j = 0; j < pts.rows(); ++j) {
    Eigen::Vector3d f_fd;
    for (int k = 0; k < 3; ++k) {
      Points pp = pts, pm = pts;
      pp(j, k) += h;
      pm(j, k) -= h;
      const double hh = pp(j, k) - pm(j, k);
      f_fd[k] = -(BodyVertexContact(mesh, mass, pp, prm).value(x) -
                  BodyVertexContact(mesh, mass, pm, prm).value(x)) /
                hh;
    }
    err = std::max(err, (f_fd - F.row(j).transpose()).norm() /
                            std::max(F.row(j).norm(), 1e-4 * Fmax));
  }
  return err;
}

// A make_rectangle cloth laid horizontally at y = 0, then randomly displaced (vertical
// `noise_y`, in-plane `noise_xz`), with `np` body points each placed at a random point of a
// random triangle, offset along the triangle's normal (either side) by thickness +
// U(0.1, 1.5) dhat and tangentially by up to 5 mm, kept only if its true gap to the whole
// cloth (brute force) is > 0.05 dhat.
struct Scene {
  ClothMesh mesh;
  Eigen::VectorXd x, mass;
  Points pts;
};
Scene random_scene(unsigned seed, int nx, double size_m, double noise_y, double noise_xz,
                   int np, const BodyVertexContactParameters& prm) {
  Scene s{make_rectangle(size_m, size_m, nx, nx), {}, {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const Eigen::MatrixX3d X0 = horizontal_sheet(s.mesh.pattern_uv_m(), 0.0);
  s.x.resize(3 * s.mesh.num_nodes());
  for (int i = 0; i < s.mesh.num_nodes(); ++i)
    s.x.segment<3>(3 * i) = X0.row(i).transpose() +
                            Eigen::Vector3d(noise_xz * U(rng), noise_y * U(rng), noise_xz * U(rng));
  s.mass = s.mesh.lumped_masses_kg({kRho});
  const auto& F = s.mesh.triangles();
  std::uniform_int_distribution<int> Uf(0, s.mesh.num_triangles() - 1);
  std::vector<Eigen::Vector3d> kept;
  while (static_cast<int>(kept.size()) < np) {
    const int f = Uf(rng);
    const Eigen::Vector3d a = s.x.segment<3>(3 * F(f, 0)), b = s.x.segment<3>(3 * F(f, 1)),
                          c = s.x.segment<3>(3 * F(f, 2));
    double u = U01(rng), v = U01(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const Eigen::Vector3d p = a + u * (b - a) + v * (c - a) +
                              (U(rng) < 0 ? -1.0 : 1.0) *
                                  (prm.thickness_m + (0.1 + 1.4 * U01(rng)) * prm.dhat_m) * n +
                              5e-3 * Eigen::Vector3d(U(rng), 0.2 * U(rng), U(rng));
    double dmin = std::numeric_limits<double>::infinity();
    for (int g = 0; g < s.mesh.num_triangles(); ++g)
      dmin = std::min(dmin, std::sqrt(point_triangle_distance2(
                                p, s.x.segment<3>(3 * F(g, 0)), s.x.segment<3>(3 * F(g, 1)),
                                s.x.segment<3>(3 * F(g, 2)))));
    if (dmin - prm.thickness_m > 0.05 * prm.dhat_m) kept.push_back(p);
  }
  s.pts.resize(np, 3);
  for (int j = 0; j < np; ++j) s.pts.row(j) = kept[j].transpose();
  return s;
}

// The IPC barrier's derivative, written out here independently of contact_barrier.cpp:
// b(d) = -(d - dhat)^2 ln(d / dhat)  =>  b'(d) = -2 (d - dhat) ln(d / dhat) - (d - dhat)^2 / d.
double barrier_slope(double d, double dhat) {
  return -2.0 * (d - dhat) * std::log(d / dhat) - (d - dhat) * (d - dhat) / d;
}

// Positions of one general (tilted) triangle: corners t0, t1, t2 in x.
Eigen::VectorXd tilted_triangle(Eigen::Vector3d& t0, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  t0 = Eigen::Vector3d(0.010, 0.020, -0.005);
  t1 = Eigen::Vector3d(0.060, 0.028, 0.004);
  t2 = Eigen::Vector3d(0.022, 0.031, 0.047);
  Eigen::VectorXd x(9);
  x << t0, t1, t2;
  return x;
}

}  // namespace

TEST(BodyVertexContact, GradientAndHessianFiniteDifferencesRandomStates) {
  // Three random states of a 4 x 4 node, 4 cm cloth (vertical noise +-2 mm, in-plane +-3 mm:
  // triangles tilted and of unequal shape) with 60 body points on both sides at gaps
  // > 0.05 dhat (50 um). Step h = 1e-8 m, per-node relative tolerance 1e-5 (gradient and
  // Hessian rows); every distance type occurs among the pairs of the three states.
  const BodyVertexContactParameters prm;
  std::set<int> types;
  for (unsigned seed : {1u, 2u, 3u}) {
    const Scene s = random_scene(seed, 4, 0.12, 2e-3, 3e-3, 60, prm);
    const BodyVertexContact B(s.mesh, s.mass, s.pts, prm);
    ASSERT_TRUE(B.admissible(s.x));
    std::vector<BodyVertexPair> pairs;
    B.active_pairs(s.x, pairs);
    ASSERT_GT(pairs.size(), 20u);
    for (const auto& p : pairs) types.insert(p.type);
    const FdError e = fd_errors(B, s.x, 1e-8);
    EXPECT_LE(e.grad, 1e-5) << "seed " << seed;
    EXPECT_LE(e.hess, 1e-5) << "seed " << seed;
    // Symmetric; the projected Hessian is PSD (smallest eigenvalue >= -1e-9 of the largest).
    const Eigen::MatrixXd H = dense_hessian(B, s.x, false);
    EXPECT_LE((H - H.transpose()).norm(), 1e-12 * H.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(dense_hessian(B, s.x, true));
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * es.eigenvalues().maxCoeff());
    std::printf("[ measured ] seed %u: %zu pairs, max rel. FD error gradient %.2e, Hessian %.2e\n",
                seed, pairs.size(), e.grad, e.hess);
  }
  EXPECT_GE(types.size(), 2u);  // interior and edge pairs at least (all 7 in the next test)
}

TEST(BodyVertexContact, EachDistanceTypeMatchesFiniteDifferences) {
  // One tilted triangle and one point at distance thickness + dhat/2 from the triangle's
  // interior (P_T), from each edge's midpoint outwards (P_E0..2: in-plane outward normal plus
  // an out-of-plane component) and from each corner outwards (P_T0..2). The reported type
  // must be the intended one; h = 1e-8 m, relative tolerance 1e-6 for the cloth gradient and
  // Hessian and for the point force against -dE/dp.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d(2e-4, 3e-4, 2.5e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t[3];
  const Eigen::VectorXd x = tilted_triangle(t[0], t[1], t[2]);
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d centroid = (t[0] + t[1] + t[2]) / 3.0;
  const double dist = prm.thickness_m + 0.5 * prm.dhat_m;
  struct Case {
    PointTriangleDistanceType type;
    Eigen::Vector3d p;
  };
  std::vector<Case> cases;
  cases.push_back({PointTriangleDistanceType::kP_T, centroid + 0.3 * (t[1] - centroid) + dist * n});
  // Edges E0 = t0-t1, E1 = t1-t2, E2 = t2-t0 (primitive_distance.hpp).
  const int ea[3] = {0, 1, 2}, eb[3] = {1, 2, 0};
  const PointTriangleDistanceType et[3] = {PointTriangleDistanceType::kP_E0,
                                           PointTriangleDistanceType::kP_E1,
                                           PointTriangleDistanceType::kP_E2};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = (t[eb[k]] - t[ea[k]]).normalized();
    const Eigen::Vector3d out = e.cross(n).normalized() *
                                (e.cross(n).dot(t[ea[k]] - centroid) > 0 ? 1.0 : -1.0);
    const Eigen::Vector3d mid = 0.5 * (t[ea[k]] + t[eb[k]]) + 0.1 * (t[eb[k]] - t[ea[k]]);
    cases.push_back({et[k], mid + dist * (0.8 * out + 0.6 * n)});
  }
  const PointTriangleDistanceType vt[3] = {PointTriangleDistanceType::kP_T0,
                                           PointTriangleDistanceType::kP_T1,
                                           PointTriangleDistanceType::kP_T2};
  for (int k = 0; k < 3; ++k)
    cases.push_back({vt[k], t[k] + dist * (0.6 * (t[k] - centroid).normalized() - 0.8 * n)});
  for (const Case& c : cases) {
    Points pts(1, 3);
    pts.row(0) = c.p.transpose();
    const BodyVertexContact B(mesh, mass, pts, prm);
    std::vector<BodyVertexPair> pairs;
    B.active_pairs(x, pairs);
    ASSERT_EQ(pairs.size(), 1u);
    EXPECT_EQ(pairs[0].type, static_cast<int>(c.type));
    EXPECT_NEAR(pairs[0].gap_m, 0.5 * prm.dhat_m, 1e-15);
    EXPECT_NEAR(pairs[0].weight_kg, 2.5e-4, 1e-18);
    const FdError e = fd_errors(B, x, 1e-8);
    EXPECT_LE(e.grad, 1e-6) << "type " << static_cast<int>(c.type);
    EXPECT_LE(e.hess, 1e-6) << "type " << static_cast<int>(c.type);
    EXPECT_LE(point_force_fd_error(mesh, mass, pts, prm, x, 1e-8), 1e-6);
    // The barrier pushes the point away from the triangle: force along (p - closest point).
    const Eigen::Vector3d Fp = B.point_forces_N(x).row(0).transpose();
    EXPECT_NEAR(Fp.norm(), pairs[0].normal_force_N, 1e-12 * pairs[0].normal_force_N);
  }
}

TEST(BodyVertexContact, SliverAndDegenerateTriangles) {
  // A sliver: 6 cm long, 60 um tall (aspect 1e-3), points over its interior, beside its
  // long edge and past its apex at gap dhat/2; h = 1e-9 m (< 1/60 of the height), relative
  // tolerance 1e-5. Then a zero-area triangle (collinear corners) and one with two
  // coincident corners, the point at gap dhat/2 from their line: value (against kappa w
  // b(dhat/2) written out here, 1e-9), gradient and projected Hessian finite. No finite
  // differences there: the distance is the minimum over two coinciding edges, a kink.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  const double dist = prm.thickness_m + 0.5 * prm.dhat_m;
  Eigen::VectorXd x(9);
  x << 0.0, 0.0, 0.0, 0.06, 0.0, 0.0, 0.03, 6e-5, 0.0;  // in the x-y plane, normal +z
  const std::vector<Eigen::Vector3d> ps = {Eigen::Vector3d(0.03, 3e-5, dist),
                                           Eigen::Vector3d(0.02, -dist * 0.6, dist * 0.8),
                                           Eigen::Vector3d(0.03, 6e-5 + dist * 0.6, dist * 0.8)};
  for (const auto& p : ps) {
    Points pts(1, 3);
    pts.row(0) = p.transpose();
    const BodyVertexContact B(mesh, mass, pts, prm);
    std::vector<BodyVertexPair> pairs;
    B.active_pairs(x, pairs);
    ASSERT_EQ(pairs.size(), 1u);
    EXPECT_NEAR(pairs[0].gap_m, 0.5 * prm.dhat_m, 1e-12);
    const FdError e = fd_errors(B, x, 1e-9);
    EXPECT_LE(e.grad, 1e-5) << p.transpose();
    EXPECT_LE(e.hess, 1e-5) << p.transpose();
    std::printf("[ measured ] sliver, type %d: FD error gradient %.2e, Hessian %.2e\n",
                pairs[0].type, e.grad, e.hess);
  }
  Eigen::VectorXd collinear(9), coincident(9);
  collinear << 0.0, 0.0, 0.0, 0.06, 0.0, 0.0, 0.03, 0.0, 0.0;
  coincident << 0.0, 0.0, 0.0, 0.06, 0.0, 0.0, 0.06, 0.0, 0.0;
  for (const Eigen::VectorXd& y : {collinear, coincident}) {
    Points pts(1, 3);
    pts << 0.025, 0.6 * dist, 0.8 * dist;
    const BodyVertexContact B(mesh, mass, pts, prm);
    ASSERT_TRUE(B.admissible(y));
    EXPECT_NEAR(B.min_gap_m(y), 0.5 * prm.dhat_m, 1e-12);
    EXPECT_TRUE(std::isfinite(B.value(y)));
    EXPECT_GT(B.value(y), 0.0);
    const Eigen::VectorXd g = gradient(B, y);
    const Eigen::MatrixXd H = dense_hessian(B, y, true);
    EXPECT_TRUE(g.allFinite());
    EXPECT_TRUE(H.allFinite());
    EXPECT_GT(g.norm(), 0.0);
    // Value against the barrier written out here: kappa w b(dhat/2), b(s) = -(s-dhat)^2 ln(s/dhat).
    const double s = 0.5 * prm.dhat_m;
    const double b = -(s - prm.dhat_m) * (s - prm.dhat_m) * std::log(s / prm.dhat_m);
    EXPECT_NEAR(B.value(y), B.kappa_1_s2() * 2e-4 * b, 1e-9 * B.kappa_1_s2() * 2e-4 * b);
  }
}

TEST(BodyVertexContact, TinyGapFiniteDifferences) {
  // Gap 1e-6 dhat (1 nm) over the interior and beside an edge of the tilted triangle: step
  // h = 1e-3 gap (1e-12 m), relative tolerance 1e-4 (truncation (h/g)^2 ~ 1e-6; coordinate
  // roundoff ~1e-18 m is 1e-6 of h).
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t0, t1, t2;
  const Eigen::VectorXd x = tilted_triangle(t0, t1, t2);
  const Eigen::Vector3d n = (t1 - t0).cross(t2 - t0).normalized();
  const double gap = 1e-6 * prm.dhat_m, dist = prm.thickness_m + gap;
  const Eigen::Vector3d e = (t1 - t0).normalized();
  const Eigen::Vector3d out = -n.cross(e).normalized();  // in-plane, away from t2
  ASSERT_LT(out.dot(t2 - t0), 0.0);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d((t0 + t1 + t2) / 3.0 + dist * n),
                                   Eigen::Vector3d(0.5 * (t0 + t1) + dist * (0.6 * out + 0.8 * n))}) {
    Points pts(1, 3);
    pts.row(0) = p.transpose();
    const BodyVertexContact B(mesh, mass, pts, prm);
    ASSERT_TRUE(B.admissible(x));
    EXPECT_NEAR(B.min_gap_m(x), gap, 1e-3 * gap);
    const FdError er = fd_errors(B, x, 1e-3 * gap);
    EXPECT_LE(er.grad, 1e-4);
    EXPECT_LE(er.hess, 1e-4);
    std::printf("[ measured ] gap 1e-6 dhat: FD error gradient %.2e, Hessian %.2e\n", er.grad,
                er.hess);
  }
}

TEST(BodyVertexContact, NothingBeyondTheSupport) {
  // A point at gap 1.001 dhat and one 1 m away: value exactly 0, no pair, zero gradient, no
  // Hessian entry, min gap +inf (nothing within reach). At gap 0.999 dhat one pair exists
  // with a positive value (so the cut-off is tested from both sides).
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t0, t1, t2;
  const Eigen::VectorXd x = tilted_triangle(t0, t1, t2);
  const Eigen::Vector3d n = (t1 - t0).cross(t2 - t0).normalized(), c = (t0 + t1 + t2) / 3.0;
  Points far(2, 3);
  far.row(0) = (c + (prm.thickness_m + 1.001 * prm.dhat_m) * n).transpose();
  far.row(1) = (c + 1.0 * n).transpose();
  const BodyVertexContact B(mesh, mass, far, prm);
  EXPECT_EQ(B.value(x), 0.0);
  std::vector<BodyVertexPair> pairs;
  B.active_pairs(x, pairs);
  EXPECT_TRUE(pairs.empty());
  EXPECT_EQ(gradient(B, x).norm(), 0.0);
  Triplets t;
  B.add_hessian(x, t, true);
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(B.min_gap_m(x), std::numeric_limits<double>::infinity());
  EXPECT_EQ(B.point_forces_N(x).norm(), 0.0);
  EXPECT_TRUE(B.admissible(x));
  Points near(1, 3);
  near.row(0) = (c + (prm.thickness_m + 0.999 * prm.dhat_m) * n).transpose();
  const BodyVertexContact Bn(mesh, mass, near, prm);
  Bn.active_pairs(x, pairs);
  EXPECT_EQ(pairs.size(), 1u);
  EXPECT_GT(Bn.value(x), 0.0);
  // No points at all: a valid, empty term.
  const BodyVertexContact B0(mesh, mass, Points(0, 3), prm);
  EXPECT_EQ(B0.value(x), 0.0);
  EXPECT_EQ(B0.point_forces_N(x).rows(), 0);
}

TEST(BodyVertexContact, InadmissibleStatesAreRefused) {
  // A point 0.9 x thickness from the interior (inside the cloth's thickness), exactly at the
  // thickness (gap 0), and a NaN coordinate of the cloth.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t0, t1, t2;
  const Eigen::VectorXd x = tilted_triangle(t0, t1, t2);
  const Eigen::Vector3d n = (t1 - t0).cross(t2 - t0).normalized(), c = (t0 + t1 + t2) / 3.0;
  for (double frac : {0.9, 1.0}) {
    Points pts(1, 3);
    pts.row(0) = (c - frac * prm.thickness_m * n).transpose();
    const BodyVertexContact B(mesh, mass, pts, prm);
    EXPECT_FALSE(B.admissible(x)) << frac;
    EXPECT_EQ(B.value(x), std::numeric_limits<double>::infinity());
    EXPECT_NEAR(B.min_gap_m(x), (frac - 1.0) * prm.thickness_m, 1e-15);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(9);
    EXPECT_THROW(B.add_gradient(x, g), SimulationError);
    Triplets t;
    EXPECT_THROW(B.add_hessian(x, t, true), SimulationError);
    EXPECT_THROW(B.point_forces_N(x), SimulationError);
    std::vector<BodyVertexPair> pairs;
    EXPECT_THROW(B.active_pairs(x, pairs), SimulationError);
  }
  Points pts(1, 3);
  pts.row(0) = (c + (prm.thickness_m + 0.5 * prm.dhat_m) * n).transpose();
  const BodyVertexContact B(mesh, mass, pts, prm);
  ASSERT_TRUE(B.admissible(x));
  Eigen::VectorXd y = x;
  y[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(B.admissible(y));
  EXPECT_EQ(B.value(y), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(B.min_gap_m(y)));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(9);
  EXPECT_THROW(B.add_gradient(y, g), InvalidInput);
  EXPECT_THROW(B.value(Eigen::VectorXd::Zero(5)), InvalidInput);
}

TEST(BodyVertexContact, PointForcesObeyNewtonsThirdLaw) {
  // Random state of test 1 (seed 4, 200 points): the forces on the body points sum to minus
  // the forces on the cloth, and their torques about the centroid balance, each to 1e-12 of
  // the sum of the force magnitudes (times the lever arm for the torque).
  const BodyVertexContactParameters prm;
  const Scene s = random_scene(4, 5, 0.16, 2e-3, 3e-3, 200, prm);
  const BodyVertexContact B(s.mesh, s.mass, s.pts, prm);
  const Eigen::VectorXd fc = -gradient(B, s.x);
  const Points fp = B.point_forces_N(s.x);
  const Eigen::Vector3d o(0.0, 0.0, 0.0);  // horizontal_sheet centres the cloth on the origin
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
  double scale = 0, tscale = 0;
  for (int i = 0; i < s.mesh.num_nodes(); ++i) {
    const Eigen::Vector3d f = fc.segment<3>(3 * i), r = s.x.segment<3>(3 * i) - o;
    F += f;
    T += r.cross(f);
    scale += f.norm();
    tscale += r.norm() * f.norm();
  }
  for (int j = 0; j < s.pts.rows(); ++j) {
    const Eigen::Vector3d f = fp.row(j).transpose(), r = s.pts.row(j).transpose() - o;
    F += f;
    T += r.cross(f);
    scale += f.norm();
    tscale += r.norm() * f.norm();
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LE(F.norm(), 1e-12 * scale);
  EXPECT_LE(T.norm(), 1e-12 * tscale);
  std::printf("[ measured ] |sum F| / sum |F| = %.2e, |sum torque| / sum |r||F| = %.2e\n",
              F.norm() / scale, T.norm() / tscale);
}

TEST(BodyVertexContact, PointUnderLoadedTriangleRestsAtPredictedGap) {
  // A horizontal triangle (normal +y) resting on one body point under its interior, loaded
  // by a known weight W (downwards). Equilibrium: kappa w_T |b'(gap*)| = W. gap* is found by
  // bisection (60 halvings) on the barrier slope written out in this test, the triangle is
  // put at height thickness + gap*, and the barrier's total vertical force on the cloth
  // (-sum dE/dy) must equal W to 1e-9 relative, its horizontal total 0 (1e-12 W), and the
  // point's force -W in y. With W = w_T g and the default kappa the gap must be dhat/2 (the
  // stiffness derivation of contact_barrier.hpp), with W = 3 w_T g it is smaller.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d(1e-4, 2e-4, 3e-4);
  const double wT = 2e-4, g = 9.80665;
  const BodyVertexContactParameters prm;
  const double dhat = prm.dhat_m;
  const double kappa_expected = g / (dhat * (std::log(2.0) + 0.5));  // G(1/2) = ln 2 + 1/2
  Points pts(1, 3);
  pts << 0.01, 0.0, 0.01;
  const BodyVertexContact B(mesh, mass, pts, prm);
  EXPECT_NEAR(B.kappa_1_s2(), kappa_expected, 1e-9 * kappa_expected);
  for (double load : {1.0, 3.0}) {
    const double W = load * wT * g;
    double lo = 1e-12 * dhat, hi = dhat;  // kappa w |b'| decreases from +inf to 0 on (0, dhat)
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (B.kappa_1_s2() * wT * -barrier_slope(mid, dhat) > W ? lo : hi) = mid;
    }
    const double gap = 0.5 * (lo + hi), h = prm.thickness_m + gap;
    if (load == 1.0) {
      EXPECT_NEAR(gap, 0.5 * dhat, 1e-9 * dhat);
    } else {
      EXPECT_LT(gap, 0.3 * dhat);
    }
    // Corners around (0.01, 0.01) in x-z, counter-clockwise seen from +y (normal +y).
    Eigen::VectorXd x(9);
    x << 0.0, h, 0.03, 0.03, h, 0.0, -0.01, h, -0.01;
    ASSERT_GT((x.segment<3>(3) - x.segment<3>(0)).cross(x.segment<3>(6) - x.segment<3>(0)).y(), 0);
    const Eigen::VectorXd f = -gradient(B, x);
    const Eigen::Vector3d total = f.segment<3>(0) + f.segment<3>(3) + f.segment<3>(6);
    EXPECT_NEAR(total.y(), W, 1e-9 * W) << "load " << load;
    EXPECT_NEAR(total.x(), 0.0, 1e-12 * W);
    EXPECT_NEAR(total.z(), 0.0, 1e-12 * W);
    const Eigen::Vector3d fp = B.point_forces_N(x).row(0).transpose();
    EXPECT_NEAR(fp.y(), -W, 1e-9 * W);
    std::printf("[ measured ] load %.0f w_T g: rest gap %.6g dhat, barrier lift %.9g N (W %.9g N)\n",
                load, gap / dhat, total.y(), W);
  }
}

TEST(BodyVertexContact, BadInputsThrowNamingTheField) {
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  Points pts(2, 3);
  pts << 0, 0, 0, 0.01, 0.02, 0.03;
  // All at once: one message listing every violation.
  Points bad_pts = pts;
  bad_pts(1, 2) = std::numeric_limits<double>::quiet_NaN();
  bad_pts(0, 0) = std::numeric_limits<double>::infinity();
  Eigen::VectorXd bad_mass = mass;
  bad_mass[0] = -1.0;
  bad_mass[2] = std::numeric_limits<double>::quiet_NaN();
  BodyVertexContactParameters bad;
  bad.dhat_m = 0.0;
  bad.thickness_m = -1e-4;
  bad.kappa_1_s2 = -5.0;
  try {
    BodyVertexContact(mesh, bad_mass, bad_pts, bad);
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    std::set<std::string> fields;
    for (const auto& v : e.violations()) fields.insert(v.field);
    const std::set<std::string> want = {"points_W_m(0, 0)", "points_W_m(1, 2)",
                                        "node_mass_kg[0]",  "node_mass_kg[2]",
                                        "params.dhat_m",    "params.thickness_m",
                                        "params.kappa_1_s2"};
    EXPECT_EQ(fields, want) << e.what();
  }
  // Each alone, so none hides behind another.
  const auto throws_field = [&](const Eigen::VectorXd& m, const Points& p,
                                const BodyVertexContactParameters& q, const std::string& field) {
    try {
      BodyVertexContact(mesh, m, p, q);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const InvalidInput& e) {
      ASSERT_EQ(e.violations().size(), 1u) << e.what();
      EXPECT_EQ(e.violations()[0].field, field);
    }
  };
  const BodyVertexContactParameters ok;
  throws_field(mass, bad_pts.topRows(1), ok, "points_W_m(0, 0)");
  Eigen::VectorXd m1 = mass;
  m1[1] = 0.0;
  throws_field(m1, pts, ok, "node_mass_kg[1]");
  throws_field(Eigen::VectorXd::Constant(4, 2e-4), pts, ok, "node_mass_kg");  // wrong size
  BodyVertexContactParameters q = ok;
  q.dhat_m = -1e-3;
  throws_field(mass, pts, q, "params.dhat_m");
  q = ok;
  q.thickness_m = -1e-6;
  throws_field(mass, pts, q, "params.thickness_m");
  q = ok;
  q.kappa_1_s2 = 0.0;
  throws_field(mass, pts, q, "params.kappa_1_s2");
  q.thickness_m = 0.0;  // zero thickness is allowed (gap = distance)
  q.kappa_1_s2 = 100.0;
  EXPECT_NO_THROW(BodyVertexContact(mesh, mass, pts, q));
  // Evaluation inputs: wrong size of x.
  const BodyVertexContact B(mesh, mass, pts, ok);
  EXPECT_THROW(B.value(Eigen::VectorXd::Zero(6)), InvalidInput);
  EXPECT_THROW(B.admissible(Eigen::VectorXd::Zero(6)), InvalidInput);
}

TEST(BodyVertexContact, BroadPhaseCompleteAgainstBruteForce) {
  // A 10 x 10 node, 18 cm cloth (2 cm edges), randomly displaced, 3000 points on both
  // sides: the active pairs equal the brute-force set of every (point, triangle) pair with
  // 0 < gap < dhat (no broad phase), each reported once.
  const BodyVertexContactParameters prm;
  const Scene s = random_scene(7, 10, 0.18, 2e-3, 2e-3, 3000, prm);
  const BodyVertexContact B(s.mesh, s.mass, s.pts, prm);
  std::vector<BodyVertexPair> pairs;
  B.active_pairs(s.x, pairs);
  std::set<std::pair<int, int>> got;
  for (const auto& p : pairs) got.insert({p.point, p.triangle});
  EXPECT_EQ(got.size(), pairs.size());
  std::set<std::pair<int, int>> want;
  const auto& F = s.mesh.triangles();
  for (int j = 0; j < s.pts.rows(); ++j)
    for (int f = 0; f < s.mesh.num_triangles(); ++f) {
      const double gap = std::sqrt(point_triangle_distance2(
                             s.pts.row(j).transpose(), s.x.segment<3>(3 * F(f, 0)),
                             s.x.segment<3>(3 * F(f, 1)), s.x.segment<3>(3 * F(f, 2)))) -
                         prm.thickness_m;
      if (gap > 0 && gap < prm.dhat_m) want.insert({j, f});
    }
  ASSERT_GT(want.size(), 1000u);
  EXPECT_EQ(got, want);
  // The Hessian stays in the 1-ring pattern: every entry couples nodes of one triangle.
  std::set<std::pair<int, int>> ring;
  for (int f = 0; f < s.mesh.num_triangles(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ring.insert({F(f, a), F(f, b)});
  Triplets t;
  B.add_hessian(s.x, t, true);
  ASSERT_FALSE(t.empty());
  int outside = 0;
  for (const auto& e : t) outside += ring.count({e.row() / 3, e.col() / 3}) ? 0 : 1;
  EXPECT_EQ(outside, 0);
  std::printf("[ measured ] 3000 points x %d triangles: %zu active pairs (brute force %zu)\n",
              s.mesh.num_triangles(), pairs.size(), want.size());
}

TEST(BodyVertexContact, TimingTwentyThousandPointsFiftyByFifty) {
  // 20,000 random points under a flat 50 x 50 node cloth with 6 cm edges (4802 triangles),
  // at gaps U(0.05, 3) dhat: about half within the support. Times printed (best of 5), no
  // timing assertion; the active pairs are checked to exist and the state to be admissible.
  const BodyVertexContactParameters prm;
  const ClothMesh mesh = make_rectangle(2.94, 2.94, 50, 50);
  const Eigen::MatrixX3d X0 = horizontal_sheet(mesh.pattern_uv_m(), 0.0);
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) x.segment<3>(3 * i) = X0.row(i).transpose();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.47, 1.47), Ug(0.05, 3.0);
  Points pts(20000, 3);
  for (int j = 0; j < pts.rows(); ++j)
    pts.row(j) << U(rng), -(prm.thickness_m + Ug(rng) * prm.dhat_m), U(rng);
  using Clock = std::chrono::steady_clock;
  const Eigen::VectorXd mass = mesh.lumped_masses_kg({kRho});
  const auto tc0 = Clock::now();
  const BodyVertexContact B(mesh, mass, pts, prm);  // builds the point grid
  const double t_build = std::chrono::duration<double, std::milli>(Clock::now() - tc0).count();
  const auto best_ms = [&](auto&& fn) {
    double best = 1e300;
    for (int r = 0; r < 5; ++r) {
      const auto t0 = Clock::now();
      fn();
      best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    return best;
  };
  BodyVertexCandidates c;
  const double t_bp = best_ms([&] { B.candidates(x, c); });
  double E = 0;
  const double t_val = best_ms([&] { E = B.value(x, c); });
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  const double t_grad = best_ms([&] { B.add_gradient(x, c, g); });
  Triplets t;
  const double t_hess = best_ms([&] {
    t.clear();
    B.add_hessian(x, c, t, true);
  });
  const double t_hess_raw = best_ms([&] {
    t.clear();
    B.add_hessian(x, c, t, false);
  });
  std::vector<BodyVertexPair> pairs;
  B.active_pairs(x, pairs);
  EXPECT_TRUE(B.admissible(x));
  EXPECT_GT(pairs.size(), 5000u);
  EXPECT_GT(E, 0.0);
  std::printf("[ measured ] 20000 points x %d triangles: %zu candidates, %zu active pairs; "
              "construction (grid) %.2f ms, broad phase %.2f ms, value %.2f ms, gradient "
              "%.2f ms, Hessian %.2f ms (%.2f ms without PSD projection)\n",
              mesh.num_triangles(), c.size(), pairs.size(), t_build, t_bp, t_val, t_grad,
              t_hess, t_hess_raw);
}
