// Tests of the IPC contact barrier: the scalar barrier and its derivatives, finite
// differences of the energy's gradient and Hessian for nodes in the barrier band of every
// shape (near the cylinder rim and box corners, and at gaps 1e-7 dhat), PSD projection,
// inadmissible states, the resting gap of a node under gravity (bisection and Newton), and
// resolution independence.
#include "fabricdrape/contact/contact_barrier.hpp"

#include <gtest/gtest.h>

#include "support/fd_check.hpp"

#include "support/seed_fabrics.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

#include "fabricdrape/cloth/cloth_mesh.hpp"

using namespace fabricdrape;

namespace {

constexpr double kDhat = kDefaultBarrierSupport_m;
constexpr double kT = kDefaultContactOffset_m;

using test::dense_hessian;  // support/fd_check.hpp
using test::gradient;

// Central differences with a step proportional to each node's gap (h = step_frac * gap),
// the effective step being the representable (x + h) - x. Per node, the FD gradient must
// match to `tol` relative to the node's gradient norm, and the FD Hessian rows of the node
// to `tol` relative to the norm of the node's Hessian block. Nodes near dhat have forces
// ~(dhat - d)^2 smaller than the others, below the rounding of the total energy, so the
// reference norm is floored at 1e-4 of the largest node's (a roundoff floor, not slack).
void check_fd(const ContactBarrier& B, const Eigen::VectorXd& x, const std::vector<double>& gaps,
              double step_frac, double tol, const std::string& label) {
  const Eigen::VectorXd g = gradient(B, x);
  const Eigen::MatrixXd H = dense_hessian(B, x, false);
  const int n = B.num_nodes();
  double gmax = 0, Hmax = 0;
  for (int i = 0; i < n; ++i) {
    gmax = std::max(gmax, g.segment<3>(3 * i).norm());
    Hmax = std::max(Hmax, H.middleRows(3 * i, 3).norm());
  }
  double worst_g = 0, worst_H = 0;  // measured relative errors, printed for the record
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d g_fd;
    Eigen::MatrixXd Hrows(3, x.size());
    for (int k = 0; k < 3; ++k) {
      const int j = 3 * i + k;
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += step_frac * gaps[i];
      xm[j] -= step_frac * gaps[i];
      const double h2 = xp[j] - xm[j];
      g_fd[k] = (B.value(xp) - B.value(xm)) / h2;
      Hrows.row(k) = ((gradient(B, xp) - gradient(B, xm)) / h2).transpose();
    }
    const Eigen::Vector3d gi = g.segment<3>(3 * i);
    const Eigen::MatrixXd Hi = H.middleRows(3 * i, 3);
    worst_g = std::max(worst_g, (g_fd - gi).norm() / std::max(gi.norm(), 1e-4 * gmax));
    worst_H = std::max(worst_H, (Hrows - Hi).norm() / std::max(Hi.norm(), 1e-4 * Hmax));
    EXPECT_LE((g_fd - gi).norm(), tol * std::max(gi.norm(), 1e-4 * gmax))
        << label << " node " << i << " gap " << gaps[i] << "\n fd " << g_fd.transpose()
        << "\n an " << gi.transpose();
    EXPECT_LE((Hrows - Hi).norm(), tol * std::max(Hi.norm(), 1e-4 * Hmax))
        << label << " node " << i << " gap " << gaps[i] << "\n fd\n"
        << Hrows.middleCols(3 * i, 3) << "\n an\n"
        << Hi.middleCols(3 * i, 3);
  }
  std::cout << "[ measured ] " << label << ": max rel. FD error gradient " << worst_g
            << ", Hessian " << worst_H << "\n";
}

// A node at gap `gap` from a posed obstacle, along the outward direction `dir_S` from the
// surface point `surf_S` (both in the shape frame; dir_S must be the outward normal there
// or point into the surface point's normal cone, so that `surf_S` stays the closest point).
Eigen::Vector3d place(const PosedObstacle& ob, const Eigen::Vector3d& surf_S,
                      const Eigen::Vector3d& dir_S, double gap) {
  const Eigen::Vector3d pS = surf_S + (kT + gap) * dir_S.normalized();
  return ob.pose().R_WS * pS + ob.pose().p_WS;
}

Pose tilted_pose() {
  return Pose{Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
              Eigen::Vector3d(0.05, 0.8, -0.02)};
}

}  // namespace

TEST(ContactBarrier, ScalarBarrierDerivativesAndSmoothness) {
  // b' and b'' against central differences (relative 1e-6) over six decades of s = d/dhat;
  // C2 at dhat: b, b', b'' -> 0 from below; +inf at d <= 0.
  for (double s : {1e-7, 1e-4, 1e-2, 0.3, 0.5, 0.9, 0.999}) {
    const double d = s * kDhat, h = 1e-4 * d * std::min(1.0, (1 - s) / s);
    const double d1_fd = (ipc_barrier(d + h, kDhat) - ipc_barrier(d - h, kDhat)) / (2 * h);
    const double d2_fd = (ipc_barrier_d1(d + h, kDhat) - ipc_barrier_d1(d - h, kDhat)) / (2 * h);
    EXPECT_NEAR(d1_fd, ipc_barrier_d1(d, kDhat), 1e-6 * std::abs(ipc_barrier_d1(d, kDhat))) << s;
    EXPECT_NEAR(d2_fd, ipc_barrier_d2(d, kDhat), 1e-6 * std::abs(ipc_barrier_d2(d, kDhat))) << s;
    EXPECT_GT(ipc_barrier(d, kDhat), 0);
    EXPECT_LT(ipc_barrier_d1(d, kDhat), 0);
    EXPECT_GT(ipc_barrier_d2(d, kDhat), 0);
  }
  const double d = kDhat * (1 - 1e-6);
  EXPECT_LT(ipc_barrier(d, kDhat), 1e-17 * kDhat * kDhat);  // ~ (1e-6)^3 dhat^2
  EXPECT_LT(std::abs(ipc_barrier_d1(d, kDhat)), 1e-11 * kDhat);
  EXPECT_LT(std::abs(ipc_barrier_d2(d, kDhat)), 1e-5);
  EXPECT_EQ(ipc_barrier(kDhat, kDhat), 0.0);
  EXPECT_EQ(ipc_barrier(0.0, kDhat), std::numeric_limits<double>::infinity());
}

TEST(ContactBarrier, GradientAndHessianFiniteDifferencesEveryShape) {
  // Random nodes at random gaps in (0.01, 0.99) dhat around every shape under a tilted
  // pose. Step 1e-4 gap, relative tolerance 1e-5.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-1, 1), S(0.01, 0.99), M(1e-5, 3e-5);
  const std::vector<ShapeGeometry> shapes = {Sphere{0.1}, Plane{}, Capsule{0.04, 0.1},
                                             Box{Eigen::Vector3d(0.2, 0.02, 0.1)},
                                             Cylinder{0.15, 0.015}};
  for (const ShapeGeometry& g : shapes) {
    const PosedObstacle ob(g, tilted_pose());
    const int n = 24;
    Eigen::VectorXd x(3 * n), m(n);
    std::vector<double> gaps(n);
    for (int i = 0; i < n; ++i) {
      // A random exterior point, pushed along its normal to the chosen gap (moving along the
      // outward normal of a convex set keeps the closest point).
      Eigen::Vector3d pS;
      SdfSample s;
      do {
        pS = 0.3 * Eigen::Vector3d(U(rng), U(rng), U(rng));
        s = ob.shape().evaluate(pS);
      } while (s.phi_m <= 1e-3);
      gaps[i] = S(rng) * kDhat;
      x.segment<3>(3 * i) = place(ob, pS - s.phi_m * s.normal, s.normal, gaps[i]);
      m[i] = M(rng);
    }
    const ContactBarrier B(m, {ob});
    ASSERT_TRUE(B.admissible(x));
    for (int i = 0; i < n; ++i)
      ASSERT_NEAR(ob.distance_m(x.segment<3>(3 * i)) - kT, gaps[i], 1e-15);
    check_fd(B, x, gaps, 1e-4, 1e-5, ob.shape().kind());
  }
}

TEST(ContactBarrier, FiniteDifferencesNearCylinderRimBoxCornersAndTinyGaps) {
  // Cylinder rim (torus region, including directions 1e-3 rad from the side and cap
  // regions), box corners and edges, with gaps from 1e-7 dhat to 0.9 dhat. At gap 1e-7 dhat
  // (1e-10 m) the SDF's rounding (~1e-17 m on 0.1 m shapes) limits central differences:
  // step 1e-2 gap there and tolerance 1e-3; elsewhere step 1e-4 gap, tolerance 1e-5.
  const double r = 0.15, hh = 0.015;
  const PosedObstacle cyl(Cylinder{r, hh}, tilted_pose());
  const PosedObstacle box(Box{Eigen::Vector3d(0.2, 0.02, 0.1)}, tilted_pose());
  for (bool tiny : {false, true}) {
    std::vector<Eigen::Vector3d> X;
    std::vector<double> gaps;
    std::vector<const PosedObstacle*> which;
    const std::vector<double> gap_fracs = tiny ? std::vector<double>{1e-7, 3e-7, 1e-6}
                                               : std::vector<double>{0.02, 0.3, 0.9};
    int idx = 0;
    for (double psi : {1e-3, 0.3, 0.785, 1.2, 1.5698}) {  // angle in the (rho, y) plane
      for (double theta : {0.1, 2.0, 4.0}) {
        const Eigen::Vector3d er(std::cos(theta), 0, std::sin(theta));
        const Eigen::Vector3d rim = r * er + hh * Eigen::Vector3d::UnitY();
        const Eigen::Vector3d dir = std::cos(psi) * er + std::sin(psi) * Eigen::Vector3d::UnitY();
        const double gap = gap_fracs[idx++ % 3] * kDhat;
        X.push_back(place(cyl, rim, dir, gap));
        gaps.push_back(gap);
        which.push_back(&cyl);
      }
    }
    const Eigen::Vector3d e(0.2, 0.02, 0.1);
    for (const Eigen::Vector3d& dir :
         {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 0.001, 0.3), Eigen::Vector3d(-2, 1, -0.5),
          Eigen::Vector3d(1, -1, 0.0), Eigen::Vector3d(0.2, 0.0, -1.0)}) {
      // From a corner (or an edge point when a component is 0), into its normal cone.
      Eigen::Vector3d corner = e.cwiseProduct(dir.cwiseSign());
      for (int k = 0; k < 3; ++k)
        if (dir[k] == 0) corner[k] = 0.3 * e[k];
      const double gap = gap_fracs[idx++ % 3] * kDhat;
      X.push_back(place(box, corner, dir, gap));
      gaps.push_back(gap);
      which.push_back(&box);
    }
    // Two barriers, one per obstacle (each node is far from the other obstacle's band only
    // by accident, so test them separately).
    for (const PosedObstacle* ob : {&cyl, &box}) {
      std::vector<double> g;
      std::vector<Eigen::Vector3d> P;
      for (size_t i = 0; i < X.size(); ++i)
        if (which[i] == ob) {
          P.push_back(X[i]);
          g.push_back(gaps[i]);
        }
      Eigen::VectorXd x(3 * P.size());
      for (size_t i = 0; i < P.size(); ++i) x.segment<3>(3 * i) = P[i];
      const ContactBarrier B(Eigen::VectorXd::Constant(P.size(), 2e-5), {*ob});
      for (size_t i = 0; i < P.size(); ++i)
        ASSERT_NEAR(ob->distance_m(P[i]) - kT, g[i], 1e-16 + 1e-6 * g[i]) << i;
      check_fd(B, x, g, tiny ? 1e-2 : 1e-4, tiny ? 1e-3 : 1e-5,
               ob->shape().kind() + (tiny ? " tiny gaps" : ""));
    }
  }
}

TEST(ContactBarrier, PsdProjectionKeepsNormalStiffnessAndDropsNegativeCurvature) {
  // Near a sphere the curvature term -N Hess phi is negative in the tangent plane, so the
  // raw block is indefinite; projected, it is m kappa b'' n n^T (eigenvalues >= -1e-12 |H|).
  const PosedObstacle ob(Sphere{0.05}, Pose{});
  const double gap = 0.05 * kDhat, m = 2e-5;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, 0.9, -0.2).normalized();
  Eigen::VectorXd x = (0.05 + kT + gap) * n;
  const ContactBarrier B(Eigen::VectorXd::Constant(1, m), {ob});
  const Eigen::Matrix3d H = dense_hessian(B, x, false), Hp = dense_hessian(B, x, true);
  const Eigen::Vector3d lam = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(H).eigenvalues();
  EXPECT_LT(lam.minCoeff(), 0.0);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Hp).eigenvalues().minCoeff(),
            -1e-12 * Hp.norm());
  const Eigen::Matrix3d expected =
      m * B.kappa_1_s2() * ipc_barrier_d2(gap, kDhat) * n * n.transpose();
  EXPECT_LE((Hp - expected).norm(), 1e-10 * expected.norm());
}

TEST(ContactBarrier, InadmissibleStatesAreRefused) {
  const PosedObstacle floor(Plane{}, Pose{});
  const ContactBarrier B(Eigen::VectorXd::Constant(2, 1e-5), {floor});
  Eigen::VectorXd x(6);
  x << 0, 0.5, 0, 0, -0.002, 0;  // node 1 is 2 mm under the floor surface
  EXPECT_FALSE(B.admissible(x));
  EXPECT_EQ(B.value(x), std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(B.max_penetration_m(x), 0.002);
  EXPECT_DOUBLE_EQ(B.min_gap_m(x), -0.002 - kT);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(6);
  EXPECT_THROW(B.add_gradient(x, g), SimulationError);
  x[4] = 0.5 * kT;  // above the surface but inside the offset: still inadmissible
  EXPECT_FALSE(B.admissible(x));
  EXPECT_DOUBLE_EQ(B.max_penetration_m(x), 0.0);
  x[4] = kT + 1e-9;
  EXPECT_TRUE(B.admissible(x));
  EXPECT_NEAR(B.min_gap_m(x), 1e-9, 1e-18);
  x[4] = std::nan("");
  EXPECT_FALSE(B.admissible(x));
  EXPECT_EQ(B.value(x), std::numeric_limits<double>::infinity());
  EXPECT_THROW(B.value(Eigen::VectorXd::Zero(5)), InvalidInput);
}

TEST(ContactBarrier, NodeRestsAtTheDocumentedGapUnderGravity) {
  // A node of mass m on the floor: equilibrium -m kappa b'(d) = m g, solved by bisection
  // (independent of the library's kappa formula) must be s* dhat = 0.5 mm to 1e-12
  // relative, and lie in (0, dhat). Then a Newton descent of E_barrier + m g y using the
  // barrier's own gradient and Hessian lands on the same gap.
  const double m = 1.5625e-5;  // 1.25 cm node of 0.1 kg/m^2 cloth
  const PosedObstacle floor(Plane{}, Pose{});
  const ContactBarrier B(Eigen::VectorXd::Constant(1, m), {floor});
  EXPECT_NEAR(B.kappa_1_s2(), 9.80665 / (1e-3 * (std::log(2.0) + 0.5)), 1e-9);
  EXPECT_NEAR(B.kappa_1_s2(), 8219.1, 0.05);
  auto up_force = [&](double d) { return -m * B.kappa_1_s2() * ipc_barrier_d1(d, kDhat); };
  double lo = 1e-12, hi = kDhat * (1 - 1e-12);  // up_force decreases from +inf to 0
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (up_force(mid) > m * kStandardGravity_m_s2 ? lo : hi) = mid;
  }
  const double d_star = 0.5 * (lo + hi);
  EXPECT_GT(d_star, 0.0);
  EXPECT_LT(d_star, kDhat);
  EXPECT_NEAR(d_star, kDefaultRestGapFraction * kDhat, 1e-12 * kDhat);
  // Normal force reported at the rest gap is the weight.
  Eigen::VectorXd x(3);
  x << 0.1, kT + d_star, -0.3;
  EXPECT_NEAR(B.normal_force_N(x)[0], m * kStandardGravity_m_s2, 1e-9 * m * kStandardGravity_m_s2);
  // Newton with backtracking on E(y) = barrier + m g y, from 0.9 dhat above the offset.
  x[1] = kT + 0.9 * kDhat;
  for (int it = 0; it < 50; ++it) {
    const double gy = gradient(B, x)[1] + m * kStandardGravity_m_s2;
    const double hy = dense_hessian(B, x, true)(1, 1);
    double step = -gy / hy;
    Eigen::VectorXd xn = x;
    for (xn[1] = x[1] + step; !B.admissible(xn); xn[1] = x[1] + step) step *= 0.5;
    x = xn;
  }
  EXPECT_NEAR(x[1] - kT, d_star, 1e-12 * kDhat);
}

TEST(ContactBarrier, RestingGapDoesNotDependOnResolution) {
  // Two sheets (5 x 5 and 17 x 17 nodes, so node masses differ by ~16x and vary between
  // corner, edge and interior nodes) lying flat at the documented rest gap: every node's
  // normal force equals its own weight (relative 1e-12), and the totals equal the sheet's
  // weight for both.
  const PosedObstacle floor(Plane{}, Pose{});
  for (int nx : {5, 17}) {
    const ClothMesh mesh = make_rectangle(0.5, 0.5, nx, nx);
    const Eigen::VectorXd m = mesh.lumped_masses_kg({0.125});
    const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), kT + 0.5 * kDhat);
    Eigen::VectorXd x(3 * X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
    const ContactBarrier B(m, {floor});
    const Eigen::VectorXd N = B.normal_force_N(x);
    for (Eigen::Index i = 0; i < m.size(); ++i)
      EXPECT_NEAR(N[i], m[i] * kStandardGravity_m_s2, 1e-12 * m[i] * kStandardGravity_m_s2);
    EXPECT_NEAR(N.sum(), 0.125 * 0.25 * kStandardGravity_m_s2, 1e-12);
  }
}

TEST(ContactBarrier, ParametersFromFabricAndBadInput) {
  FabricModuli fm = test::seed_table1();
  fm.nu2 = fm.nu1 * fm.D2 / fm.D1;  // reciprocal, so the tensor is exact
  fm.thickness_m = 0.4e-3;
  EXPECT_DOUBLE_EQ(contact_parameters_for(Fabric(fm)).thickness_m, 0.2e-3);
  fm.thickness_m.reset();
  EXPECT_DOUBLE_EQ(contact_parameters_for(Fabric(fm)).thickness_m, kDefaultContactOffset_m);

  ContactParameters p;
  p.dhat_m = 0;
  p.rest_gap_fraction = 1.5;
  p.thickness_m = -1;
  Eigen::VectorXd m(3);
  m << 1e-5, -1, std::nan("");
  try {
    ContactBarrier(m, {}, p);
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.violations().size(), 5u) << w;
    for (const char* f : {"node_mass_kg[1]", "node_mass_kg[2]", "params.dhat_m",
                          "params.thickness_m", "params.rest_gap_fraction"})
      EXPECT_NE(w.find(f), std::string::npos) << f << "\n" << w;
  }
  ContactParameters q;
  q.kappa_1_s2 = 100.0;
  EXPECT_EQ(ContactBarrier(Eigen::VectorXd::Constant(1, 1e-5), {}, q).kappa_1_s2(), 100.0);
}

TEST(ContactBarrier, HelperThreadGivesTheSameContactsEnergyAndAdmissibility) {
  // Nodes scattered above a sphere and a box, many inside the barrier band: contacts() (the
  // list and its order), value() and admissible() with the nodes' two halves on two threads
  // equal those without, bit for bit; an inadmissible node in the second half is found too,
  // and contacts() names the first inadmissible node either way.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 301;
  Eigen::VectorXd x(3 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng) - 0.5, 1.0, u(rng) - 0.5).normalized();
    x.segment<3>(3 * i) = dir * (0.1 + kT + kDhat * (0.05 + 1.5 * u(rng)));
  }
  const ContactBarrier B(Eigen::VectorXd::Constant(n, 1e-3),
                         {PosedObstacle(Sphere{0.1}, Pose{}),
                          PosedObstacle(Box{Eigen::Vector3d(0.5, 0.01, 0.5)}, tilted_pose())});
  ASSERT_TRUE(B.admissible(x));
  TaskPair lanes(2);
  std::vector<NodeContact> c1, c2;
  B.contacts(x, c1);
  B.contacts(x, c2, &lanes);
  ASSERT_GT(c1.size(), 100u);
  ASSERT_EQ(c1.size(), c2.size());
  for (size_t k = 0; k < c1.size(); ++k) {
    EXPECT_EQ(c1[k].node, c2[k].node);
    EXPECT_EQ(c1[k].obstacle, c2[k].obstacle);
    EXPECT_EQ(c1[k].normal_force_N, c2[k].normal_force_N);
  }
  EXPECT_EQ(B.value(x), B.value(x, &lanes));
  EXPECT_GT(B.value(x), 0.0);
  EXPECT_TRUE(B.admissible(x, &lanes));
  Eigen::VectorXd bad = x;
  bad.segment<3>(3 * (n - 3)) = Eigen::Vector3d(0, 0.05, 0);  // inside the sphere, second half
  bad.segment<3>(3 * (n - 1)) = Eigen::Vector3d(0, 0.02, 0);
  EXPECT_FALSE(B.admissible(bad));
  EXPECT_FALSE(B.admissible(bad, &lanes));
  EXPECT_EQ(B.value(bad, &lanes), std::numeric_limits<double>::infinity());
  std::string serial, parallel;
  try { B.contacts(bad, c1); } catch (const SimulationError& e) { serial = e.what(); }
  try { B.contacts(bad, c2, &lanes); } catch (const SimulationError& e) { parallel = e.what(); }
  EXPECT_NE(serial.find("node " + std::to_string(n - 3)), std::string::npos) << serial;
  EXPECT_EQ(serial, parallel);
}
