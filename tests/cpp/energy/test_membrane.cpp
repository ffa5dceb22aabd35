// Tests of the orthotropic St. Venant-Kirchhoff membrane energy.
//
// Derivatives: central finite differences of the value (-> gradient) and of the analytic
// gradient (-> Hessian), step h = 1e-6 * (smallest rest altitude of the mesh), with the step
// made exactly representable ((x + h) - x). Tolerances, relative to the largest entry:
// gradient ||g - g_fd||_inf <= 1e-6 ||g||_inf, Hessian ||H - H_fd||_max <= 1e-5 ||H||_max.
//
// Physics, against references that do not use the energy's code: rigid motions, an affine
// patch computed by hand, and uniaxial strip tests against the seed's off-axis modulus
// D_theta (Fabric::D_theta, seed eq. 9) and against an independent rotation of the
// compliance matrix (which also fixes the sign of the grain angle through the shear
// coupling).
#include "fabricdrape/energy/membrane.hpp"

#include <gtest/gtest.h>

#include "support/fd_check.hpp"

#include "support/seed_fabrics.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/fabric/fabric.hpp"

using namespace fabricdrape;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGradRelTol = 1e-6;
constexpr double kHessRelTol = 1e-5;

// Seed Table II "cotton 1" with nu2 made exactly reciprocal (nu2 = nu1 D2 / D1), so the
// symmetric tensor is exact and D_theta of seed eq. 9 applies unchanged.
FabricModuli cotton1() { return test::seed_cotton1_reciprocal(); }

Eigen::Matrix3d cotton1_C() { return Fabric(cotton1()).C_membrane(); }

Eigen::VectorXd pack(const Eigen::MatrixX3d& X) {
  Eigen::VectorXd x(3 * X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  return x;
}

using test::dense_hessian;  // support/fd_check.hpp
using test::gradient;

// Smallest rest altitude 2A / (longest edge) over the triangles, m.
double min_altitude(const ClothMesh& mesh) {
  double h = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const auto r = mesh.rest_material_m().row(f);
    double longest = 0;
    for (int k = 0; k < 3; ++k) {
      const int l = (k + 1) % 3;
      longest = std::max(longest, std::hypot(r(2 * l) - r(2 * k), r(2 * l + 1) - r(2 * k + 1)));
    }
    h = std::min(h, 2 * mesh.rest_area_m2()(f) / longest);
  }
  return h;
}

struct FdErrors {
  double grad_err, grad_scale, hess_err, hess_scale, hess_asym;
};

FdErrors fd_errors(const EnergyTerm& t, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd g = gradient(t, x);
  const Eigen::MatrixXd H = dense_hessian(t, x, false);
  const Eigen::Index n = x.size();
  Eigen::VectorXd gfd(n);
  Eigen::MatrixXd Hfd(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double step = (xp(i) - x(i)) + (x(i) - xm(i));  // exactly representable 2h
    gfd(i) = (t.value(xp) - t.value(xm)) / step;
    Hfd.col(i) = (gradient(t, xp) - gradient(t, xm)) / step;
  }
  return {(g - gfd).cwiseAbs().maxCoeff(), g.cwiseAbs().maxCoeff(),
          (H - Hfd).cwiseAbs().maxCoeff(), H.cwiseAbs().maxCoeff(),
          (H - H.transpose()).cwiseAbs().maxCoeff()};
}

// `force_floor_N` replaces ||g||_inf in the gradient tolerance when the gradient vanishes
// (all corners coincident); elsewhere it is far below ||g|| and does not matter.
void expect_fd_match(const EnergyTerm& t, const Eigen::VectorXd& x, double h,
                     const std::string& label, double force_floor_N = 0.0) {
  const FdErrors r = fd_errors(t, x, h);
  EXPECT_LE(r.grad_err, kGradRelTol * std::max(r.grad_scale, force_floor_N))
      << label << ": |g| = " << r.grad_scale;
  EXPECT_LE(r.hess_err, kHessRelTol * r.hess_scale) << label << ": |H| = " << r.hess_scale;
  EXPECT_LE(r.hess_asym, 1e-12 * r.hess_scale) << label;
  EXPECT_GT(r.hess_scale, 0.0) << label;
  std::printf("  [fd] %-34s grad rel err %.2e   hess rel err %.2e\n", label.c_str(),
              r.grad_err / std::max(r.grad_scale, force_floor_N), r.hess_err / r.hess_scale);
}

Eigen::VectorXd noisy(const Eigen::VectorXd& x, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd y = x;
  for (Eigen::Index i = 0; i < y.size(); ++i) y(i) += amplitude * u(rng);
  return y;
}

// The horizontal rest sheet of a rectangle, packed.
Eigen::VectorXd rest_sheet(const ClothMesh& mesh) {
  return pack(horizontal_sheet(mesh.pattern_uv_m(), 0.0));
}

// One triangle with the given rest material corners [u0 v0 u1 v1 u2 v2].
ClothMesh single_triangle(double u0, double v0, double u1, double v1, double u2, double v2) {
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 2;
  ClothMesh::Corners r(1, 6);
  r << u0, v0, u1, v1, u2, v2;
  return ClothMesh(3, F, r, {0}, {Panel{"triangle", 0.0}});
}

Eigen::VectorXd embed_material(const ClothMesh& mesh) {  // rest corners -> z = 0 plane
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * mesh.num_nodes());
  for (int f = 0; f < mesh.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.triangles()(f, k);
      x(3 * i) = mesh.rest_material_m()(f, 2 * k);
      x(3 * i + 1) = mesh.rest_material_m()(f, 2 * k + 1);
    }
  return x;
}

}  // namespace

// ---------------------------------------------------------------- finite differences ------

TEST(MembraneEnergyFd, RandomStatesOfRectangle) {
  for (double grain : {0.0, 0.7}) {
    const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3, grain);
    const MembraneEnergy E(mesh, {cotton1_C()});
    const double h = 1e-6 * min_altitude(mesh);
    const Eigen::VectorXd X = rest_sheet(mesh);
    for (unsigned seed : {1u, 2u, 3u}) {
      // 30 % of an edge per coordinate: strains of order 1, in every direction.
      const Eigen::VectorXd x = noisy(X, 0.3 * 0.033, seed);
      expect_fd_match(E, x, h, "random grain " + std::to_string(grain) + " seed " +
                                   std::to_string(seed));
    }
  }
}

TEST(MembraneEnergyFd, RestAndNearlyFlat) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3, 0.7);
  const MembraneEnergy E(mesh, {cotton1_C()});
  const double h = 1e-6 * min_altitude(mesh);
  const Eigen::VectorXd X = rest_sheet(mesh);
  // At rest: no energy, no force (absolute, against the force of a 1e-12 strain), and the
  // Hessian is the material part alone.
  EXPECT_LE(E.value(X), 1e-25);
  const double force_unit = 3475.0 * 0.033;  // D1 * edge: force of a unit strain on an edge
  EXPECT_LE(gradient(E, X).cwiseAbs().maxCoeff(), 1e-12 * force_unit);
  {
    const FdErrors r = fd_errors(E, X, h);
    EXPECT_LE(r.hess_err, kHessRelTol * r.hess_scale);
  }
  // Nearly flat: 2 % in-plane stretch noise, 1e-7 of an edge out of the plane.
  Eigen::VectorXd x = X;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    x(3 * i) *= 1.0 + 0.02 * u(rng);
    x(3 * i + 1) += 1e-7 * 0.033 * u(rng);
    x(3 * i + 2) *= 1.0 + 0.02 * u(rng);
  }
  expect_fd_match(E, x, h, "nearly flat");
}

TEST(MembraneEnergyFd, CompressedState) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3, 0.7);
  const MembraneEnergy E(mesh, {cotton1_C()});
  const Eigen::VectorXd x = noisy(0.6 * rest_sheet(mesh), 0.01 * 0.033, 11);
  expect_fd_match(E, x, 1e-6 * min_altitude(mesh), "compressed to 60 %");
  // Compression really is there: every triangle has a negative principal strain.
  const MembraneStrains s = E.strains(x);
  EXPECT_LT(s.max_strain, 0.0);
}

TEST(MembraneEnergyFd, InvertedTriangles) {
  // Rectangle with an interior node pushed 1.5 edges along x, through its neighbours.
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3, 0.0);
  const MembraneEnergy E(mesh, {cotton1_C()});
  Eigen::VectorXd x = noisy(rest_sheet(mesh), 1e-3, 5);
  x(3 * 5) += 1.5 * 0.0333;  // node 5 = (1, 1), interior
  expect_fd_match(E, x, 1e-6 * min_altitude(mesh), "interior node pushed through");

  // A single triangle with a corner pushed through the opposite edge.
  const double L = 0.02;
  const ClothMesh tri = single_triangle(0, 0, L, 0, 0, L);
  const MembraneEnergy Et(tri, {cotton1_C()});
  Eigen::VectorXd y(9);
  y << 0, 0, 0, L, 0, 0, 0.3 * L, -0.5 * L, 1e-3 * L;
  expect_fd_match(Et, y, 1e-6 * min_altitude(tri), "corner through opposite edge");

  // Exact in-plane reflection: the metric is unchanged (in 3D it is a rigid half-turn), so
  // the membrane energy and force vanish; the bending term must resist the fold.
  Eigen::VectorXd r = embed_material(tri);
  for (int i = 0; i < 3; ++i) r(3 * i + 1) = -r(3 * i + 1);
  EXPECT_LE(Et.value(r), 1e-25);
  EXPECT_LE(gradient(Et, r).cwiseAbs().maxCoeff(), 1e-12 * 3475 * L);
}

TEST(MembraneEnergyFd, SliverRestTriangles) {
  // A regular triangle (0, 3, 1) and a sliver (0, 1, 2) of aspect ratio 1e-3 sharing an edge.
  const double L = 0.02, eps = 1e-3;
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 3, 1;
  ClothMesh::Corners r(2, 6);
  r << 0, 0, L, 0, 0.5 * L, eps * L,  //
      0, 0, 0.5 * L, -L, L, 0;
  const ClothMesh mesh(4, F, r, {0, 0}, {Panel{"sliver", 0.0}});
  const MembraneEnergy E(mesh, {cotton1_C()});
  const double alt = min_altitude(mesh);
  EXPECT_NEAR(alt, eps * L, 1e-3 * eps * L);
  const Eigen::VectorXd X = embed_material(mesh);
  // Noise of 30 % of the sliver's height: strains of order 1 in the sliver.
  for (unsigned seed : {21u, 22u})
    expect_fd_match(E, noisy(X, 0.3 * alt, seed), 1e-6 * alt,
                    "sliver 1e-3, seed " + std::to_string(seed));
  // Noise of 1 % of the edge: the sliver is stretched 10x across, huge strains.
  expect_fd_match(E, noisy(X, 0.01 * L, 23), 1e-6 * alt, "sliver 1e-3, large strain");
}

TEST(MembraneEnergyFd, CoincidentCurrentPoints) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3, 0.7);
  const MembraneEnergy E(mesh, {cotton1_C()});
  Eigen::VectorXd x = noisy(rest_sheet(mesh), 0.05 * 0.033, 31);
  x.segment<3>(3 * 5) = x.segment<3>(3 * 6);  // nodes 5 and 6 share an edge: two degenerate
  expect_fd_match(E, x, 1e-6 * min_altitude(mesh), "two corners coincident");

  // All three corners of a triangle at one point: F = 0, e = (-1/2, -1/2, 0). The force is
  // exactly zero (E is even in F) but the Hessian, the compressive geometric stiffness
  // A0 (G S G^T) (x) I3, is not.
  const double L = 0.02;
  const ClothMesh tri = single_triangle(0, 0, L, 0, 0.3 * L, 0.8 * L);
  const MembraneEnergy Et(tri, {cotton1_C()});
  Eigen::VectorXd y(9);
  y << 0.1, 0.2, 0.3, 0.1, 0.2, 0.3, 0.1, 0.2, 0.3;
  EXPECT_EQ(gradient(Et, y).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::Vector3d e(-0.5, -0.5, 0.0);
  EXPECT_NEAR(Et.value(y), 0.5 * tri.rest_area_m2()(0) * e.dot(cotton1_C() * e),
              1e-14 * Et.value(y));
  expect_fd_match(Et, y, 1e-6 * min_altitude(tri), "three corners coincident",
                  /*force_floor_N=*/1e-9 * 3475 * L);
}

// ------------------------------------------------------------------------ physics ---------

TEST(MembranePhysics, RigidMotionsGiveZeroEnergyAndForce) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 5, 4, 0.7);
  const MembraneEnergy E(mesh, {cotton1_C()});
  const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.3);
  const double area = mesh.rest_area_m2().sum();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Eigen::RowVector3d t(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const Eigen::MatrixX3d x = (X * R.transpose()).rowwise() + t;
    // Zero to round-off: below the energy of a uniform 1e-10 strain, force of 1e-10 strain.
    EXPECT_LE(E.value(pack(x)), area * 3475 * 1e-20) << "trial " << trial;
    EXPECT_LE(gradient(E, pack(x)).cwiseAbs().maxCoeff(), 1e-10 * 3475 * 0.025)
        << "trial " << trial;
  }
  // The check can fail: a 1e-6 stretch is seen.
  const Eigen::MatrixX3d stretched = X * 1.000001;
  EXPECT_GT(E.value(pack(stretched)), area * 3475 * 1e-13);
}

TEST(MembranePhysics, AffinePatchMatchesHandComputation) {
  for (double grain : {0.0, 0.7}) {
    const ClothMesh mesh = make_rectangle(0.1, 0.08, 5, 4, grain);
    const Eigen::Matrix3d C = cotton1_C();
    const MembraneEnergy E(mesh, {C});
    Eigen::Matrix<double, 3, 2> A;  // x = A p + t, p in the pattern plane
    A << 1.1, 0.2, -0.1, 0.9, 0.3, 0.1;
    const Eigen::Vector3d t(0.5, -0.2, 1.0);
    Eigen::VectorXd x(3 * mesh.num_nodes());
    for (int i = 0; i < mesh.num_nodes(); ++i)
      x.segment<3>(3 * i) = A * mesh.pattern_uv_m().row(i).transpose() + t;
    // By hand: material coordinates m = Q p (warp at `grain` from pattern x), so
    // F = dx/dm = A Q^T, and e from F^T F.
    const double c = std::cos(grain), s = std::sin(grain);
    Eigen::Matrix2d Q;
    Q << c, s, -s, c;
    const Eigen::Matrix<double, 3, 2> F = A * Q.transpose();
    const Eigen::Matrix2d M = F.transpose() * F;
    const Eigen::Vector3d e(0.5 * (M(0, 0) - 1), 0.5 * (M(1, 1) - 1), M(0, 1));
    const double area = 0.1 * 0.08;
    const double expected = area * 0.5 * e.dot(C * e);
    EXPECT_NEAR(E.value(x), expected, 1e-12 * expected) << "grain " << grain;

    // Homogeneous stress: the internal nodes carry no net force (the patch test).
    const Eigen::VectorXd g = gradient(E, x);
    const double gmax = g.cwiseAbs().maxCoeff();
    for (int i = 0; i < mesh.num_nodes(); ++i)
      if (!mesh.boundary_node()[i])
        EXPECT_LE(g.segment<3>(3 * i).cwiseAbs().maxCoeff(), 1e-12 * gmax) << "node " << i;

    // strains(): every triangle reports the hand strain; principal strain from a 2x2 solve.
    const MembraneStrains st = E.strains(x);
    Eigen::Matrix2d Et;
    Et << e(0), 0.5 * e(2), 0.5 * e(2), e(1);
    const double pmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Et).eigenvalues()(1);
    for (int f = 0; f < mesh.num_triangles(); ++f) {
      EXPECT_LE((st.green.row(f).transpose() - e).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_NEAR(st.max_principal(f), pmax, 1e-13);
    }
    EXPECT_NEAR(st.max_strain, pmax, 1e-13);
    EXPECT_NEAR(st.mean_strain, pmax, 1e-13);
  }
}

namespace {

// A strip test on a 3x3-node square patch in the z = 0 plane: pattern point p maps to
// (a px + b py, c py, 0), i.e. F_p = [[a, b], [0, c]] in the pattern frame (the rotation is
// free, so an upper-triangular F_p is general). a is imposed; (b, c) minimise the energy by
// Newton, which leaves a uniaxial stress along pattern x: S_yy = S_xy = 0.
struct StripResult {
  double a, b, c;
  double dE_da;  // J
  double area;   // m^2
  double residual, residual_scale;
};

StripResult strip_test(double grain, double a) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 3, 3, grain);
  const MembraneEnergy E(mesh, {cotton1_C()});
  const int n = mesh.num_nodes();
  const Eigen::MatrixX2d& p = mesh.pattern_uv_m();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * n, 2);  // d x / d (b, c)
  Eigen::VectorXd da = Eigen::VectorXd::Zero(3 * n);    // d x / d a
  for (int i = 0; i < n; ++i) {
    J(3 * i, 0) = p(i, 1);
    J(3 * i + 1, 1) = p(i, 1);
    da(3 * i) = p(i, 0);
  }
  auto state = [&](double b, double c) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * n);
    for (int i = 0; i < n; ++i) {
      x(3 * i) = a * p(i, 0) + b * p(i, 1);
      x(3 * i + 1) = c * p(i, 1);
    }
    return x;
  };
  Eigen::Vector2d q(0.0, 1.0);
  for (int it = 0; it < 50; ++it) {
    const Eigen::VectorXd x = state(q(0), q(1));
    const Eigen::Vector2d r = J.transpose() * gradient(E, x);
    const Eigen::Matrix2d K = J.transpose() * dense_hessian(E, x, false) * J;
    const Eigen::Vector2d dq = K.ldlt().solve(-r);
    q += dq;
    if (dq.cwiseAbs().maxCoeff() < 1e-16) break;
  }
  const Eigen::VectorXd x = state(q(0), q(1));
  const Eigen::VectorXd g = gradient(E, x);
  return {a, q(0), q(1), g.dot(da), 0.01, (J.transpose() * g).cwiseAbs().maxCoeff(),
          std::abs(g.dot(da))};
}

// Independent reference: rotate the compliance. Material coordinates m = Q p, so tensors
// go T_m = Q T_p Q^T. Unit uniaxial stress along pattern x -> pattern-frame Green strain.
Eigen::Matrix2d reference_strain_per_unit_stress(double grain) {
  const double c = std::cos(grain), s = std::sin(grain);
  Eigen::Matrix2d Q;
  Q << c, s, -s, c;
  Eigen::Matrix2d Sp = Eigen::Matrix2d::Zero();
  Sp(0, 0) = 1.0;
  const Eigen::Matrix2d Sm = Q * Sp * Q.transpose();
  const Eigen::Vector3d em = cotton1_C().inverse() * Eigen::Vector3d(Sm(0, 0), Sm(1, 1), Sm(0, 1));
  Eigen::Matrix2d Em;
  Em << em(0), 0.5 * em(2), 0.5 * em(2), em(1);
  return Q.transpose() * Em * Q;
}

}  // namespace

TEST(MembranePhysics, UniaxialStressAlongWarpGivesD1AndNu1) {
  const FabricModuli m = cotton1();
  for (double s : {1e-6, 1e-5, 1e-4, 0.1}) {
    const StripResult r = strip_test(0.0, std::sqrt(1 + 2 * s));  // Green strain E_xx = s
    ASSERT_LE(r.residual, 1e-8 * r.residual_scale) << "Newton did not converge, s = " << s;
    // Uniaxial stress: S_xx = (dE/da) / (A a) because S_xy = S_yy = 0 at the minimum.
    const double Sxx = r.dE_da / (r.area * r.a);
    const double Eyy = 0.5 * (r.b * r.b + r.c * r.c - 1);
    EXPECT_NEAR(Sxx / s / m.D1, 1.0, 1e-6) << "s = " << s;
    EXPECT_NEAR(Eyy / s, -m.nu1, 1e-6) << "s = " << s;
    EXPECT_NEAR(r.a * r.b / s, 0.0, 1e-6) << "no shear on axis, s = " << s;
    // In the lab's measures (nominal force per rest width over engineering strain) the
    // St. Venant-Kirchhoff strip is D1 lambda (lambda + 1)/2: 1.5 s too stiff at small s and
    // +15.5 % at 10 % strain; lateral engineering strain sqrt(1 - 2 nu1 E_xx) - 1.
    const double eps_eng = r.a - 1, N = r.dE_da / r.area;
    EXPECT_NEAR(N / eps_eng / m.D1, r.a * (r.a + 1) / 2, 1e-6 * r.a);
    EXPECT_NEAR(r.c, std::sqrt(1 - 2 * m.nu1 * s), 1e-9);
    std::printf("  [strip warp] E11 %.0e: S11/E11 = %.6f D1, E22/E11 = %.6f;"
                "  N/eps_eng = %.6f D1, lateral/axial eng = %.6f\n",
                s, Sxx / s / m.D1, Eyy / s, N / eps_eng / m.D1, (r.c - 1) / eps_eng);
  }
}

TEST(MembranePhysics, UniaxialStressOffAxisGivesDTheta) {
  const Fabric fabric(cotton1());
  for (double grain : {kPi / 4, 0.7, -0.7}) {
    const Eigen::Matrix2d ref = reference_strain_per_unit_stress(grain);
    // The two references agree (Fabric's seed eq. 9 closed forms vs the compliance rotation).
    EXPECT_NEAR(fabric.D_theta(grain) * ref(0, 0), 1.0, 1e-12);
    EXPECT_NEAR(fabric.nu_theta(grain), -ref(1, 1) / ref(0, 0), 1e-12);
    for (double s : {1e-6, 1e-4}) {
      const StripResult r = strip_test(grain, std::sqrt(1 + 2 * s));
      ASSERT_LE(r.residual, 1e-8 * r.residual_scale) << "Newton, grain " << grain;
      const double Sxx = r.dE_da / (r.area * r.a);
      const double Eyy = 0.5 * (r.b * r.b + r.c * r.c - 1);
      const double gamma = r.a * r.b;  // 2 E_xy in the pattern frame
      EXPECT_NEAR(Sxx / s / fabric.D_theta(grain), 1.0, 1e-6) << "grain " << grain;
      EXPECT_NEAR(Eyy / s, -fabric.nu_theta(grain), 1e-6) << "grain " << grain;
      // The shear coupling is odd in the grain angle: this fixes its sign.
      EXPECT_NEAR(gamma / s, 2 * ref(0, 1) / ref(0, 0), 1e-6) << "grain " << grain;
      std::printf("  [strip %+.4f rad] E %.0e: S/E = %.4f N/m (D_theta %.4f), "
                  "nu %.5f (nu_theta %.5f), gamma/E %.5f\n",
                  grain, s, Sxx / s, fabric.D_theta(grain), -Eyy / s, fabric.nu_theta(grain),
                  gamma / s);
    }
  }
  // D45 is far below D1 for this fabric (shear-dominated): the test tells 0 from 45 degrees.
  EXPECT_LT(fabric.D45(), 0.5 * cotton1().D1);
}

// -------------------------------------------------------------------- PSD projection ------

TEST(MembranePsd, ProjectedElementHessiansArePsd) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 6, 5, 0.7);
  const MembraneEnergy E(mesh, {cotton1_C()});
  int indefinite = 0, total = 0;
  for (unsigned seed : {41u, 42u, 43u}) {
    // Partly compressed, partly stretched: both branches of the projection are exercised.
    const Eigen::VectorXd x = noisy(0.85 * rest_sheet(mesh), 0.3 * 0.02, seed);
    for (int f = 0; f < mesh.num_triangles(); ++f, ++total) {
      const MembraneEnergy::ElementHessian H = E.element_hessian(x, f, false);
      const MembraneEnergy::ElementHessian P = E.element_hessian(x, f, true);
      const Eigen::SelfAdjointEigenSolver<MembraneEnergy::ElementHessian> eh(H), ep(P);
      const double scale = eh.eigenvalues().cwiseAbs().maxCoeff();
      EXPECT_GE(ep.eigenvalues().minCoeff(), -1e-12 * scale) << "triangle " << f;
      // Nearest PSD matrix: ||P - H||_F = norm of the negative eigenvalues of H.
      const double neg = eh.eigenvalues().cwiseMin(0.0).norm();
      EXPECT_NEAR((P - H).norm(), neg, 1e-12 * scale) << "triangle " << f;
      // Same as clamping the 9x9 eigendecomposition directly (the term works on the
      // translation-free 6x6 block; this is the reference it must equal).
      const MembraneEnergy::ElementHessian direct =
          eh.eigenvectors() * eh.eigenvalues().cwiseMax(0.0).asDiagonal() *
          eh.eigenvectors().transpose();
      EXPECT_LE((P - direct).cwiseAbs().maxCoeff(), 1e-12 * scale) << "triangle " << f;
      if (eh.eigenvalues().minCoeff() < -1e-9 * scale) ++indefinite;
    }
    const Eigen::MatrixXd Hg = dense_hessian(E, x, true);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eg(Hg);
    EXPECT_GE(eg.eigenvalues().minCoeff(), -1e-12 * eg.eigenvalues().cwiseAbs().maxCoeff());
  }
  std::printf("  [psd] %d of %d element Hessians were indefinite before projection\n",
              indefinite, total);
  EXPECT_GT(indefinite, 0);          // the projection had work to do
  EXPECT_LT(indefinite, total);      // and some elements were already PSD
}

// ------------------------------------------------------------------------- inputs ---------

TEST(MembraneInput, RefusesBadTensorsAndPositions) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 3, 3, 0.0);
  Eigen::Matrix3d asym = cotton1_C();
  asym(0, 1) += 10.0;
  Eigen::Matrix3d neg = cotton1_C();
  neg(2, 2) = -1.0;
  Eigen::Matrix3d nan = cotton1_C();
  nan(1, 1) = std::nan("");
  EXPECT_THROW(MembraneEnergy(mesh, {}), InvalidInput);
  EXPECT_THROW(MembraneEnergy(mesh, {cotton1_C(), cotton1_C()}), InvalidInput);
  EXPECT_THROW(MembraneEnergy(mesh, {nan}), InvalidInput);
  try {
    MembraneEnergy bad(mesh, {asym});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("symmetric"), std::string::npos) << e.what();
  }
  try {
    MembraneEnergy bad(mesh, {neg});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
  const MembraneEnergy E(mesh, {cotton1_C()});
  Eigen::VectorXd x = rest_sheet(mesh);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  EXPECT_THROW(E.value(x.head(6)), InvalidInput);
  Eigen::VectorXd gshort = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(E.add_gradient(x, gshort), InvalidInput);
  x(7) = std::nan("");
  try {
    E.value(x);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("x[7]"), std::string::npos) << e.what();
  }
  Triplets T;
  EXPECT_THROW(E.add_hessian(x, T, true), InvalidInput);
  EXPECT_THROW(E.element_hessian(x, E.num_triangles(), false), InvalidInput);
  EXPECT_THROW(E.element_value(x.head(3), 0), InvalidInput);
  EXPECT_THROW(E.add_gradient(x, g), InvalidInput);
  EXPECT_THROW(E.strains(x), InvalidInput);
}

// -------------------------------------------------------------------- performance ---------

TEST(MembranePerf, Rectangle100x100Timing) {
  const ClothMesh mesh = make_rectangle(1.0, 1.0, 100, 100, 0.3);
  const MembraneEnergy E(mesh, {cotton1_C()});
  // Slightly compressed and rough, so the PSD projection has indefinite elements to treat.
  const Eigen::VectorXd x = noisy(0.99 * rest_sheet(mesh), 0.002, 51);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  Triplets T;
  using clock = std::chrono::steady_clock;
  auto ms_per_call = [](clock::time_point t0, int reps) {
    return std::chrono::duration<double, std::milli>(clock::now() - t0).count() / reps;
  };
  double sink = 0;
  const int reps = 20;
  auto t0 = clock::now();
  for (int r = 0; r < reps; ++r) sink += E.value(x);
  const double t_val = ms_per_call(t0, reps);
  t0 = clock::now();
  for (int r = 0; r < reps; ++r) E.add_gradient(x, g);
  const double t_grad = ms_per_call(t0, reps);
  t0 = clock::now();
  for (int r = 0; r < reps; ++r) {
    T.clear();
    E.add_hessian(x, T, false);
  }
  const double t_hess = ms_per_call(t0, reps);
  t0 = clock::now();
  for (int r = 0; r < reps; ++r) {
    T.clear();
    E.add_hessian(x, T, true);
  }
  const double t_psd = ms_per_call(t0, reps);
  // The element kernel alone (no triplet output), to tell compute from memory traffic.
  t0 = clock::now();
  for (int r = 0; r < reps; ++r)
    for (int f = 0; f < mesh.num_triangles(); ++f) sink += E.element_hessian(x, f, false)(0, 0);
  const double t_kernel = ms_per_call(t0, reps);
  int indefinite = 0;  // not timed
  for (int f = 0; f < mesh.num_triangles(); ++f)
    if (Eigen::SelfAdjointEigenSolver<MembraneEnergy::ElementHessian>(
            E.element_hessian(x, f, false), Eigen::EigenvaluesOnly)
            .eigenvalues()
            .minCoeff() < 0)
      ++indefinite;
  const int nf = mesh.num_triangles();
  std::printf("  [perf] 100x100 nodes, %d triangles: value %.3f ms, gradient %.3f ms, "
              "hessian %.3f ms (element kernels alone %.3f ms), hessian+psd %.3f ms "
              "(%d elements indefinite); value+gradient+hessian %.3f ms = %.0f ns/triangle\n",
              nf, t_val, t_grad, t_hess, t_kernel, t_psd, indefinite, t_val + t_grad + t_hess,
              1e6 * (t_val + t_grad + t_hess) / nf);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(T.size(), 81u * nf);
}

// The strain-rate damping force: FD of its v-Jacobian, zero for rigid velocities, and it
// dissipates (v . F_d <= 0).
TEST(MembraneDamping, JacobianDissipationAndRigidInvariance) {
  using namespace fabricdrape;
  const ClothMesh mesh = make_rectangle(0.3, 0.2, 5, 4, 0.4);
  Eigen::Matrix3d C;
  C << 3000, 300, 0, 300, 2500, 0, 0, 0, 50;
  const MembraneEnergy E(mesh, {C});
  const int n = 3 * mesh.num_nodes();
  Eigen::VectorXd x(n);
  const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.0);
  std::srand(7);
  for (int i = 0; i < mesh.num_nodes(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  x += 0.01 * Eigen::VectorXd::Random(n);
  const Eigen::VectorXd v = Eigen::VectorXd::Random(n);
  const double beta = 1e-3;
  Triplets t;
  E.add_strain_rate_damping_jacobian(x, beta, t);
  Eigen::SparseMatrix<double> J(n, n);
  J.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd F0 = Eigen::VectorXd::Zero(n);
  E.add_strain_rate_damping(x, v, beta, F0);
  // The force is linear in v: F(v) = J v exactly (up to rounding).
  EXPECT_LT((Eigen::VectorXd(J * v) - F0).norm(), 1e-12 * F0.norm());
  for (int j = 0; j < n; j += 5) {  // central differences in v
    Eigen::VectorXd vp = v, vm = v, Fp = Eigen::VectorXd::Zero(n), Fm = Eigen::VectorXd::Zero(n);
    vp(j) += 1e-4;
    vm(j) -= 1e-4;
    E.add_strain_rate_damping(x, vp, beta, Fp);
    E.add_strain_rate_damping(x, vm, beta, Fm);
    const Eigen::VectorXd col = (Fp - Fm) / 2e-4;
    EXPECT_LT((col - Eigen::VectorXd(J.col(j))).norm(), 1e-8 * (1 + col.norm())) << j;
  }
  // Position Jacobian against central differences in x.
  Triplets tx;
  E.add_strain_rate_damping_jacobian_x(x, v, beta, tx);
  Eigen::SparseMatrix<double> Jx(n, n);
  Jx.setFromTriplets(tx.begin(), tx.end());
  for (int j = 0; j < n; j += 3) {
    Eigen::VectorXd xp = x, xm = x, Fp = Eigen::VectorXd::Zero(n), Fm = Eigen::VectorXd::Zero(n);
    xp(j) += 1e-7;
    xm(j) -= 1e-7;
    E.add_strain_rate_damping(xp, v, beta, Fp);
    E.add_strain_rate_damping(xm, v, beta, Fm);
    const Eigen::VectorXd col = (Fp - Fm) / 2e-7;
    EXPECT_LT((col - Eigen::VectorXd(Jx.col(j))).norm(), 1e-6 * (1e-6 + col.norm())) << j;
  }
  EXPECT_LT(v.dot(F0), 0.0);  // dissipative
  Eigen::VectorXd vr(n);      // a rigid translation + rotation about y has no strain rate
  const Eigen::Vector3d w(0.0, 2.0, 0.0), u(0.3, -1.0, 0.2);
  for (int i = 0; i < mesh.num_nodes(); ++i)
    vr.segment<3>(3 * i) = u + w.cross(Eigen::Vector3d(x.segment<3>(3 * i)));
  Eigen::VectorXd Fr = Eigen::VectorXd::Zero(n);
  E.add_strain_rate_damping(x, vr, beta, Fr);
  EXPECT_LT(Fr.norm(), 1e-10 * F0.norm() * vr.norm() / v.norm());
}

TEST(MembranePsd, NewtonHessianDropsOnlyTheCompressiveGeometricStiffness) {
  // On partly compressed, partly stretched states: every element_newton_hessian is PSD; on
  // a triangle whose stress is PSD it equals the exact Hessian; on the others it is the
  // exact Hessian minus A0 (G (S - S+) G^T) (x) I3, with S+ computed here from a numerical
  // 2 x 2 eigendecomposition (the reference), to 1e-12 of the Hessian's scale.
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 6, 5, 0.7);
  const Eigen::Matrix3d C = cotton1_C();
  const MembraneEnergy E(mesh, {C});
  int compressed = 0, total = 0;
  for (unsigned seed : {41u, 42u, 43u}) {
    const Eigen::VectorXd x = noisy(0.85 * rest_sheet(mesh), 0.3 * 0.02, seed);
    const MembraneStrains st = E.strains(x);
    for (int f = 0; f < mesh.num_triangles(); ++f, ++total) {
      const MembraneEnergy::ElementHessian H = E.element_hessian(x, f, false);
      const MembraneEnergy::ElementHessian N = E.element_newton_hessian(x, f);
      const Eigen::SelfAdjointEigenSolver<MembraneEnergy::ElementHessian> eh(H), en(N);
      const double scale = eh.eigenvalues().cwiseAbs().maxCoeff();
      EXPECT_GE(en.eigenvalues().minCoeff(), -1e-12 * scale) << "triangle " << f;
      // The reference: S from the strains, its negative part by Eigen's 2 x 2 solver.
      const Eigen::Vector3d e = st.green.row(f).transpose();
      const Eigen::Vector3d s = C * e;
      Eigen::Matrix2d S;
      S << s(0), s(2), s(2), s(1);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
      const Eigen::Matrix2d Sneg =
          es.eigenvectors() * es.eigenvalues().cwiseMin(0.0).asDiagonal() * es.eigenvectors().transpose();
      const Eigen::Matrix2d Dinv = E.rest_inverse(f);
      Eigen::Matrix<double, 3, 2> G;
      G.row(1) = Dinv.row(0);
      G.row(2) = Dinv.row(1);
      G.row(0) = -(G.row(1) + G.row(2));
      const Eigen::Matrix3d Kneg = mesh.rest_area_m2()(f) * G * Sneg * G.transpose();
      MembraneEnergy::ElementHessian ref = H;
      for (int n = 0; n < 3; ++n)
        for (int m = 0; m < 3; ++m) ref.block<3, 3>(3 * n, 3 * m).diagonal().array() -= Kneg(n, m);
      EXPECT_LE((N - ref).cwiseAbs().maxCoeff(), 1e-12 * scale) << "triangle " << f;
      if (es.eigenvalues().minCoeff() < 0) ++compressed;
      else EXPECT_LE((N - H).cwiseAbs().maxCoeff(), 1e-12 * scale) << "triangle " << f;
    }
  }
  std::printf("  [newton] %d of %d triangles had a compressive principal stress\n", compressed, total);
  EXPECT_GT(compressed, 0);
  EXPECT_LT(compressed, total);
}
