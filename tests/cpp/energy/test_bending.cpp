#include "fabricdrape/energy/bending.hpp"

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

// Seed Table II "cotton 1" (H in uN*m -> N*m), bending Poisson ratios neglected (mu = 0)
// as in the seed; nu2 made reciprocal so that the fabric validates.
Eigen::Matrix3d cotton1_C_B() { return Fabric(test::seed_cotton1_reciprocal()).C_bending(); }

// Pattern coordinates placed flat in the z = 0 plane, packed.
Eigen::VectorXd flat_state(const ClothMesh& mesh) {
  const auto& uv = mesh.pattern_uv_m();
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) x.segment<3>(3 * i) << uv(i, 0), uv(i, 1), 0.0;
  return x;
}

using test::dense_hessian;  // support/fd_check.hpp
using test::gradient;

// Central-difference check of gradient (from value) and Hessian (from gradient), both with
// relative Frobenius-norm tolerance `rel_tol`. Step h = 1e-6 * `length_m`.
void expect_fd_match(const BendingEnergy& E, const Eigen::VectorXd& x, double length_m,
                     double rel_tol, const std::string& what) {
  const double h = 1e-6 * length_m;
  const Eigen::VectorXd g = gradient(E, x);
  const Eigen::MatrixXd H = dense_hessian(E, x, false);
  Eigen::VectorXd g_fd(x.size());
  Eigen::MatrixXd H_fd(x.size(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp(k) += h;
    xm(k) -= h;
    g_fd(k) = (E.value(xp) - E.value(xm)) / (2 * h);
    H_fd.col(k) = (gradient(E, xp) - gradient(E, xm)) / (2 * h);
  }
  ASSERT_GT(g.norm(), 0.0) << what;
  EXPECT_LE((g - g_fd).norm(), rel_tol * g.norm()) << what << ": |g| = " << g.norm();
  EXPECT_LE((H - H_fd).norm(), rel_tol * H.norm()) << what << ": |H| = " << H.norm();
  EXPECT_LE((H - H.transpose()).norm(), 1e-12 * H.norm()) << what;
}

// All-same-diagonal nx x ny rectangle (every cell split along a-d), grain 0: the
// alternative to make_rectangle's alternating diagonals.
ClothMesh same_diagonal_rectangle(double sx, double sy, int nx, int ny) {
  Eigen::MatrixX2d uv(nx * ny, 2);
  const double dx = sx / (nx - 1), dy = sy / (ny - 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) uv.row(j * nx + i) << i * dx, j * dy;
  Eigen::MatrixX3i F(2 * (nx - 1) * (ny - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      F.row(f++) << a, b, d;
      F.row(f++) << a, d, c;
    }
  ClothMesh::Corners rest(F.rows(), 6);
  for (int t = 0; t < F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      rest(t, 2 * k) = uv(F(t, k), 0);
      rest(t, 2 * k + 1) = uv(F(t, k), 1);
    }
  const int nf = static_cast<int>(F.rows());
  return ClothMesh(nx * ny, F, rest, std::vector<int>(nf, 0), {Panel{"same-diagonal", 0.0}}, uv);
}

// An unstructured n x n mesh on [0, L]^2: interior nodes jittered by up to +-`jitter` of the
// spacing, each quad split along a random diagonal; material frame at `grain`.
ClothMesh jittered_mesh(double L, int n, double jitter, double grain, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixX2d uv(n * n, 2);
  const double d = L / (n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool inner = i > 0 && i < n - 1 && j > 0 && j < n - 1;
      uv.row(j * n + i) << i * d + (inner ? jitter * d * u(rng) : 0.0),
          j * d + (inner ? jitter * d * u(rng) : 0.0);
    }
  Eigen::MatrixX3i F(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, dd = c + 1;
      if (u(rng) > 0.0) {
        F.row(f++) << a, b, dd;
        F.row(f++) << a, dd, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, dd, c;
      }
    }
  const double cs = std::cos(grain), sn = std::sin(grain);
  ClothMesh::Corners rest(F.rows(), 6);
  for (int t = 0; t < F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = uv.row(F(t, k));
      rest(t, 2 * k) = cs * p.x() + sn * p.y();
      rest(t, 2 * k + 1) = -sn * p.x() + cs * p.y();
    }
  const int nf = static_cast<int>(F.rows());
  return ClothMesh(n * n, F, rest, std::vector<int>(nf, 0), {Panel{"jittered", grain}}, uv);
}

// Maps the pattern plane isometrically onto a cylinder of radius R whose axis lies along
// pattern direction beta (through the sheet centre); the sheet bends towards +z, the side of
// its normal.
Eigen::VectorXd on_cylinder(const ClothMesh& mesh, double R, double beta) {
  const auto& uv = mesh.pattern_uv_m();
  const Eigen::Vector2d c = 0.5 * (uv.colwise().minCoeff() + uv.colwise().maxCoeff()).transpose();
  const Eigen::Vector2d a(std::cos(beta), std::sin(beta)), d(-std::sin(beta), std::cos(beta));
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    const Eigen::Vector2d p = uv.row(i).transpose() - c;
    const double t = p.dot(a), s = p.dot(d);
    const Eigen::Vector2d xy = t * a + R * std::sin(s / R) * d;
    x.segment<3>(3 * i) << xy.x(), xy.y(), R * (1.0 - std::cos(s / R));
  }
  return x;
}

// Voigt [k11, k22, 2 k12] in the material frame of a panel with grain `gamma` of a pattern
// curvature tensor Kp (2x2, 1/m).
Eigen::Vector3d material_voigt(const Eigen::Matrix2d& Kp, double gamma) {
  const Eigen::Vector2d w(std::cos(gamma), std::sin(gamma)), f(-std::sin(gamma), std::cos(gamma));
  return Eigen::Vector3d(w.dot(Kp * w), f.dot(Kp * f), 2.0 * w.dot(Kp * f));
}

Eigen::VectorXd random_curved_state(const ClothMesh& mesh, double amp_z, double amp_xy,
                                    unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x = flat_state(mesh);
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    x(3 * i) += amp_xy * u(rng);
    x(3 * i + 1) += amp_xy * u(rng);
    x(3 * i + 2) += amp_z * u(rng);
  }
  return x;
}

const HingeFunction kAllHinges[] = {HingeFunction::kAngle, HingeFunction::kSin,
                                    HingeFunction::kTan};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Finite differences. Relative tolerance 1e-6 (Frobenius norm) for gradient and Hessian;
// central differences with h = 1e-6 * mesh size have truncation ~1e-12 and round-off ~1e-10.

TEST(BendingEnergy, FiniteDifferencesRandomStates) {
  for (double grain : {0.0, 0.6})
    for (HingeFunction hf : kAllHinges) {
      const ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 4, grain);
      const BendingEnergy E(mesh, {cotton1_C_B()}, hf);
      for (unsigned seed : {1u, 2u}) {
        const Eigen::VectorXd x = random_curved_state(mesh, 0.01, 0.004, seed);
        expect_fd_match(E, x, 0.1, 1e-6,
                        "random, grain " + std::to_string(grain) + " hinge " +
                            std::to_string(static_cast<int>(hf)));
      }
    }
}

TEST(BendingEnergy, FiniteDifferencesNearlyFlat) {
  // Out-of-plane noise of 1e-4 * edge length: dihedrals ~1e-4.
  for (double grain : {0.0, 0.6}) {
    const ClothMesh mesh = make_rectangle(0.1, 0.1, 4, 4, grain);
    const BendingEnergy E(mesh, {cotton1_C_B()});
    const Eigen::VectorXd x = random_curved_state(mesh, 0.033 * 1e-4, 0.002, 7);
    expect_fd_match(E, x, 0.1, 1e-6, "nearly flat");
  }
}

TEST(BendingEnergy, FiniteDifferencesSharplyFolded) {
  // A 5 x 3 strip folded about the middle column line by 170 degrees (dihedral 170 deg at the
  // fold hinges), plus noise.
  for (double grain : {0.0, 0.6})
    for (HingeFunction hf : kAllHinges) {
      const ClothMesh mesh = make_rectangle(0.1, 0.05, 5, 3, grain);
      const BendingEnergy E(mesh, {cotton1_C_B()}, hf);
      Eigen::VectorXd x = random_curved_state(mesh, 0.0005, 0.0005, 3);
      const double fold = 170.0 * kPi / 180.0, x0 = 0.05;
      for (int i = 0; i < mesh.num_nodes(); ++i) {
        const double px = x(3 * i) - x0;
        if (px > 0) {
          x(3 * i) = x0 + px * std::cos(fold);
          x(3 * i + 2) += px * std::sin(fold);
        }
      }
      // The fold really is sharp: some triangle sees a large curvature.
      EXPECT_GT(E.curvatures(x).cwiseAbs().maxCoeff(), 20.0);
      expect_fd_match(E, x, 0.1, 1e-6, "folded, hinge " + std::to_string(static_cast<int>(hf)));
    }
}

TEST(BendingEnergy, FiniteDifferencesNearDegenerateAndBoundary) {
  // Four triangles around a sliver: corner 4 sits 1e-3 of the edge length off edge 0-1, so
  // triangle (0, 1, 4) has aspect 1e-3. Every triangle has boundary edges.
  Eigen::MatrixX2d uv(5, 2);
  uv << 0, 0, 0.02, 0, 0.01, 0.015, 0.01, -0.012, 0.01, 2e-5;
  Eigen::MatrixX3i F(4, 3);
  F << 0, 4, 2, 4, 1, 2, 0, 3, 4, 4, 3, 1;
  ClothMesh::Corners rest(4, 6);
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) rest.block<1, 2>(t, 2 * k) = uv.row(F(t, k));
  const ClothMesh mesh(5, F, rest, {0, 0, 0, 0}, {Panel{"sliver", 0.0}}, uv);
  for (HingeFunction hf : kAllHinges) {
    const BendingEnergy E(mesh, {cotton1_C_B()}, hf);
    const Eigen::VectorXd x = random_curved_state(mesh, 0.002, 0.0, 11);
    expect_fd_match(E, x, 0.02, 1e-6, "sliver");
  }
  // Two triangles only (one interior edge, four boundary edges).
  const ClothMesh two = make_rectangle(0.03, 0.02, 2, 2, 0.6);
  const BendingEnergy E2(two, {cotton1_C_B()});
  expect_fd_match(E2, random_curved_state(two, 0.003, 0.001, 5), 0.03, 1e-6, "two triangles");
}

TEST(BendingEnergy, FiniteDifferencesUnstructuredValence3AndSeam) {
  // (i) A jittered mesh with random diagonals. (ii) A triangle split at its centroid (an
  // interior node of valence 3: two neighbours of a triangle share an edge, so one hinge
  // enters the stencil twice) with one more triangle on each outer edge; the outer three are
  // a second panel with another grain (a seam: only scalar slopes cross it).
  for (HingeFunction hf : kAllHinges) {
    const ClothMesh mesh = jittered_mesh(0.05, 5, 0.3, 0.4, 21);
    const BendingEnergy E(mesh, {cotton1_C_B()}, hf);
    expect_fd_match(E, random_curved_state(mesh, 0.004, 0.001, 13), 0.05, 1e-6, "jittered");
  }
  Eigen::MatrixX2d uv(7, 2);
  uv << 0, 0, 0.03, 0, 0.012, 0.025, 0.014, 0.008, 0.018, -0.02, 0.03, 0.024, -0.012, 0.018;
  Eigen::MatrixX3i F(6, 3);
  F << 0, 1, 3, 1, 2, 3, 2, 0, 3, 0, 4, 1, 1, 5, 2, 2, 6, 0;
  const double g2 = 0.9;
  ClothMesh::Corners rest(6, 6);
  for (int t = 0; t < 6; ++t)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = uv.row(F(t, k));
      const double g = t < 3 ? 0.0 : g2;
      rest(t, 2 * k) = std::cos(g) * p.x() + std::sin(g) * p.y();
      rest(t, 2 * k + 1) = -std::sin(g) * p.x() + std::cos(g) * p.y();
    }
  const ClothMesh fan(7, F, rest, {0, 0, 0, 1, 1, 1}, {Panel{"in", 0.0}, Panel{"out", g2}}, uv);
  Eigen::Matrix3d C2 = cotton1_C_B();
  C2(2, 2) *= 3.0;
  for (HingeFunction hf : kAllHinges) {
    const BendingEnergy E(fan, {cotton1_C_B(), C2}, hf);
    expect_fd_match(E, random_curved_state(fan, 0.004, 0.001, 17), 0.03, 1e-6, "valence 3");
  }
}

TEST(BendingEnergy, PsdProjectionGivesPsdBlocks) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 5, 5, 0.6);
  const BendingEnergy E(mesh, {cotton1_C_B()}, HingeFunction::kSin);
  const Eigen::VectorXd x = random_curved_state(mesh, 0.03, 0.005, 9);
  const Eigen::MatrixXd H = dense_hessian(E, x, false);
  const Eigen::MatrixXd Hp = dense_hessian(E, x, true);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eh(H), ep(Hp);
  EXPECT_LT(eh.eigenvalues().minCoeff(), -1e-9 * eh.eigenvalues().maxCoeff());  // not convex
  EXPECT_GT(ep.eigenvalues().minCoeff(), -1e-10 * ep.eigenvalues().maxCoeff());
}

TEST(BendingEnergy, GaussNewtonHessianIsPsdAndExactWhereMomentsVanish) {
  // project_psd gives J^T K J: PSD by construction; equal to the exact Hessian at a flat
  // (stretched) state, where every psi and hence every dE/dpsi is 0; close to it for a gentle
  // bend (the dropped term is O(moment * theta)).
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 6, 6, 0.6);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  const Eigen::VectorXd xf = random_curved_state(mesh, 0.0, 0.003, 3);
  const Eigen::MatrixXd Hf = dense_hessian(E, xf, false), Gf = dense_hessian(E, xf, true);
  EXPECT_LE((Hf - Gf).norm(), 1e-12 * Hf.norm());
  const Eigen::VectorXd xc = on_cylinder(mesh, 0.5, 0.3);  // dihedrals ~0.04
  const Eigen::MatrixXd H = dense_hessian(E, xc, false), G = dense_hessian(E, xc, true);
  EXPECT_LE((H - G).norm(), 0.05 * H.norm());
  EXPECT_GT((H - G).norm(), 1e-6 * H.norm());  // really the Gauss-Newton part, not exact
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-10 * es.eigenvalues().maxCoeff());
}

TEST(BendingEnergy, NodeBlocksAreTheDiagonalBlocksOfTheGaussNewtonHessian) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 6, 6, 0.6);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  const Eigen::VectorXd x = random_curved_state(mesh, 0.03, 0.005, 4);
  const Eigen::MatrixXd G = dense_hessian(E, x, true);
  Triplets t;
  E.add_hessian_node_blocks(x, t);
  EXPECT_EQ(t.size(), 9u * mesh.num_nodes());
  Eigen::SparseMatrix<double> B(x.size(), x.size());
  B.setFromTriplets(t.begin(), t.end());
  const Eigen::MatrixXd Bd(B);
  Eigen::MatrixXd Gd = Eigen::MatrixXd::Zero(x.size(), x.size());
  for (int i = 0; i < mesh.num_nodes(); ++i)
    Gd.block<3, 3>(3 * i, 3 * i) = G.block<3, 3>(3 * i, 3 * i);
  EXPECT_LE((Bd - Gd).norm(), 1e-12 * Gd.norm());
  EXPECT_GT(Gd.norm(), 0.0);
}

TEST(BendingEnergy, CoincidentPointsThrowInsteadOfNaN) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 3, 3);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  Eigen::VectorXd x = flat_state(mesh);
  x.segment<3>(3 * 4) = x.segment<3>(3 * 0);  // centre node onto a corner node
  EXPECT_THROW(E.value(x), SimulationError);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  EXPECT_THROW(E.add_gradient(x, g), SimulationError);
  x = flat_state(mesh);
  x(5) = std::nan("");
  EXPECT_THROW(E.value(x), SimulationError);
  EXPECT_THROW(E.value(Eigen::VectorXd::Zero(5)), InvalidInput);
}

TEST(BendingEnergy, BadTensorsAreRefusedWithNames) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 3, 3);
  Eigen::Matrix3d bad = cotton1_C_B();
  bad(0, 0) = -1e-5;
  try {
    BendingEnergy E(mesh, {bad, cotton1_C_B()});
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("C_B_per_panel[0]"), std::string::npos) << w;
    EXPECT_NE(w.find("one bending tensor per panel"), std::string::npos) << w;
  }
}

// ---------------------------------------------------------------------------------------------
// Zero energy states.

TEST(BendingEnergy, FlatAndRigidStatesHaveZeroEnergyAndForce) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 8, 5, 0.6);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  Eigen::VectorXd x = random_curved_state(mesh, 0.0, 0.004, 2);  // flat but stretched
  EXPECT_EQ(E.value(x), 0.0);
  EXPECT_EQ(gradient(E, x).norm(), 0.0);
  // A rigid motion of the flat rest state.
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const Eigen::Vector3d t(0.3, -1.0, 2.0);
  const Eigen::VectorXd x0 = flat_state(mesh);
  Eigen::VectorXd xr(x0.size());
  for (int i = 0; i < mesh.num_nodes(); ++i) xr.segment<3>(3 * i) = Q * x0.segment<3>(3 * i) + t;
  // Bending energy scale of this sheet at 1/R = 10 1/m: 0.02 m^2 * 1e-4 N*m * 100 = 2e-4 J.
  EXPECT_LT(E.value(xr), 1e-24);
  EXPECT_LT(gradient(E, xr).norm(), 1e-9);  // force scale H/L^2 * curvature ~ 1e-3 N
  // Rigid motion of a curved state: same energy, rotated gradient, no net force or torque.
  const Eigen::VectorXd xc = random_curved_state(mesh, 0.01, 0.002, 4);
  Eigen::VectorXd xcr(xc.size());
  for (int i = 0; i < mesh.num_nodes(); ++i) xcr.segment<3>(3 * i) = Q * xc.segment<3>(3 * i) + t;
  const double Ec = E.value(xc);
  EXPECT_GT(Ec, 0.0);
  EXPECT_NEAR(E.value(xcr), Ec, 1e-11 * Ec);
  const Eigen::VectorXd g = gradient(E, xc), gr = gradient(E, xcr);
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  double err = 0.0;
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    force += g.segment<3>(3 * i);
    torque += xc.segment<3>(3 * i).cross(g.segment<3>(3 * i));
    err = std::max(err, (gr.segment<3>(3 * i) - Q * g.segment<3>(3 * i)).norm());
  }
  EXPECT_LT(err, 1e-9 * g.norm());
  EXPECT_LT(force.norm(), 1e-10 * g.norm());
  EXPECT_LT(torque.norm(), 1e-10 * g.norm() * 0.2);
}

// ---------------------------------------------------------------------------------------------
// Physics against analytic curvature: 30 x 30 nodes on 0.2 m, R = 0.1 m, cotton 1.

namespace {

struct CylinderCase {
  double grain, beta;  // panel grain and cylinder axis in the pattern plane, rad
};

double analytic_cylinder_energy(const Eigen::Matrix3d& C, double area, double R, double phi) {
  // Axis at phi from the warp: bending direction at phi + 90 deg in the material frame.
  const Eigen::Vector2d d(-std::sin(phi), std::cos(phi));
  const Eigen::Vector3d k(d.x() * d.x() / R, d.y() * d.y() / R, 2.0 * d.x() * d.y() / R);
  return area * 0.5 * k.dot(C * k);
}

}  // namespace

// Energy of the interior triangles (no boundary node) from curvatures(), and their area.
static void interior_energy(const ClothMesh& mesh, const BendingEnergy& E, const Eigen::Matrix3d& C,
                     const Eigen::VectorXd& x, double* energy, double* area) {
  const Eigen::MatrixX3d k = E.curvatures(x);
  *energy = *area = 0.0;
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    bool interior = true;
    for (int i = 0; i < 3; ++i) interior &= !mesh.boundary_node()[mesh.triangles()(f, i)];
    if (!interior) continue;
    const Eigen::Vector3d kf = k.row(f).transpose();
    *energy += mesh.rest_area_m2()(f) * 0.5 * kf.dot(C * kf);
    *area += mesh.rest_area_m2()(f);
  }
}

// Total energy of the whole sheet: the free-edge rows carry an O(h) boundary layer (see
// bending.cpp), so the 2 % bound is met from 90 x 90 nodes on 0.2 m (h = 2.2 mm, R / h = 45);
// at 30 x 30 the totals are 2.5-4.4 % low, and the interior triangles are checked to 1 %.
TEST(BendingEnergy, CylinderMatchesAnalyticEnergyForAllAxisAngles) {
  const Eigen::Matrix3d C = cotton1_C_B();
  const double R = 0.1, L = 0.2;
  for (double phi_deg : {0.0, 45.0, 90.0}) {
    const double phi = phi_deg * kPi / 180.0;
    // Either the panel grain or the cylinder axis turns; both put the axis at phi from warp.
    for (CylinderCase cs : {CylinderCase{0.0, phi}, CylinderCase{-phi, 0.0},
                            CylinderCase{0.6, 0.6 + phi}}) {
      const double density = analytic_cylinder_energy(C, 1.0, R, phi);  // J/m^2
      for (int n : {30, 90}) {
        const ClothMesh mesh = make_rectangle(L, L, n, n, cs.grain);
        const Eigen::VectorXd x = on_cylinder(mesh, R, cs.beta);
        for (HingeFunction hf : kAllHinges) {
          if (n == 90 && hf != HingeFunction::kAngle) continue;
          const BendingEnergy E(mesh, {C}, hf);
          const double got = E.value(x), expected = density * L * L;
          double Ei, Ai;
          interior_energy(mesh, E, C, x, &Ei, &Ai);
          std::printf("cylinder %2dx%2d phi %2.0f deg grain %5.2f hinge %d: E = %.5e J, analytic "
                      "%.5e J, rel err %+.4f; interior rel err %+.5f\n",
                      n, n, phi_deg, cs.grain, static_cast<int>(hf), got, expected,
                      got / expected - 1, Ei / (density * Ai) - 1);
          EXPECT_NEAR(Ei, density * Ai, 0.01 * density * Ai) << phi_deg << " " << cs.grain;
          if (n == 90) EXPECT_NEAR(got, expected, 0.02 * expected) << phi_deg << " " << cs.grain;
        }
      }
    }
  }
}

TEST(BendingEnergy, CylinderEnergyIndependentOfDiagonalDirection) {
  const Eigen::Matrix3d C = cotton1_C_B();
  const double R = 0.1, L = 0.2;
  const ClothMesh alt = make_rectangle(L, L, 30, 30, 0.0);
  const ClothMesh same = same_diagonal_rectangle(L, L, 30, 30);
  const BendingEnergy Ea(alt, {C}), Es(same, {C});
  for (double beta_deg : {0.0, 45.0, 90.0, 135.0}) {
    const double beta = beta_deg * kPi / 180.0;
    const double a = Ea.value(on_cylinder(alt, R, beta)), s = Es.value(on_cylinder(same, R, beta));
    std::printf("diagonals: axis %5.0f deg: alternating %.6e J, same %.6e J, rel diff %+.4f\n",
                beta_deg, a, s, s / a - 1);
    EXPECT_NEAR(s, a, 0.02 * a) << beta_deg;  // measured: < 0.1 %
  }
}

TEST(BendingEnergy, TwistedSaddleMeasuresHs) {
  // z = k x y about the centre: kappa = [0, 0, 2k] in the pattern frame (to O((k L)^2)).
  const Eigen::Matrix3d C = cotton1_C_B();
  const double L = 0.2, k = 0.5;  // k L / 2 = 0.05: metric change and slope ~2.5e-3
  for (double grain : {0.0, 0.6}) {
    const ClothMesh alt = make_rectangle(L, L, 30, 30, grain);
    for (int variant = 0; variant < 2; ++variant) {
      const ClothMesh mesh = variant == 0 ? alt : same_diagonal_rectangle(L, L, 30, 30);
      if (variant == 1 && grain != 0.0) continue;
      Eigen::VectorXd x = flat_state(mesh);
      for (int i = 0; i < mesh.num_nodes(); ++i) {
        const double px = x(3 * i) - L / 2, py = x(3 * i + 1) - L / 2;
        x(3 * i + 2) = k * px * py;
      }
      Eigen::Matrix2d Kp;
      Kp << 0, k, k, 0;
      const Eigen::Vector3d kv = material_voigt(Kp, grain);
      const double expected = L * L * 0.5 * kv.dot(C * kv);
      const BendingEnergy E(mesh, {C});
      const double got = E.value(x);
      std::printf("saddle grain %.2f %s: E = %.6e J, analytic %.6e J, rel err %+.4f\n", grain,
                  variant == 0 ? "alternating" : "same-diagonal", got, expected, got / expected - 1);
      EXPECT_NEAR(got, expected, 0.02 * expected);
      if (grain == 0.0) {
        // Pure twist in the material frame: only Hs acts, and the value is 1/2 Hs (2k)^2 A.
        EXPECT_NEAR(expected, L * L * 0.5 * 11.42e-6 * 4 * k * k, 1e-12 * expected);
        const BendingEnergy no_twist(mesh, {Eigen::Vector3d(87.7e-6, 61.4e-6, 0.0).asDiagonal()});
        EXPECT_LT(no_twist.value(x), 0.02 * got);  // H1, H2 carry (almost) nothing here
      }
    }
  }
}

TEST(BendingEnergy, CurvatureSignFollowsTheNormal) {
  const ClothMesh mesh = make_rectangle(0.2, 0.2, 12, 12, 0.0);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  Eigen::VectorXd x = on_cylinder(mesh, 0.1, kPi / 2);  // axis along weft: bends the warp
  const Eigen::MatrixX3d k = E.curvatures(x);
  const int centre = mesh.num_triangles() / 2;
  EXPECT_NEAR(k(centre, 0), 10.0, 0.2);
  EXPECT_NEAR(k(centre, 1), 0.0, 0.2);
  for (int i = 0; i < mesh.num_nodes(); ++i) x(3 * i + 2) *= -1.0;  // bend away from normal
  EXPECT_NEAR(E.curvatures(x)(centre, 0), -10.0, 0.2);
}

// The spurious-mode diagnosis as a test. Flat state, out-of-plane block of the Hessian (the
// linearised plate): hold the four outer node rings on a quadratic surface w and let the
// interior relax. A consistent and conservative operator keeps w exactly (w is a discrete
// equilibrium: interior forces 0, energy ratio 1). Four rings, because the free-edge rules
// are not exact for quadratics and reach three rings in (rows 0-1 of triangles, stencil of
// two rings); on the regular meshes two rings already pass (measured). The former patch
// curvature failed on make_rectangle's alternating mesh (two rings held, 13 x 13): interior
// forces 25 % of the force scale, energy ratio 0.67 (x^2), 0.77 (y^2), the checkerboard-twist
// fluctuation relaxing the bend.
TEST(BendingEnergy, QuadraticSurfacesAreDiscreteEquilibriaOnAnyMesh) {
  const double L = 0.14;
  const int n = 15, ring = 4;
  const ClothMesh meshes[] = {make_rectangle(L, L, n, n, 0.0), same_diagonal_rectangle(L, L, n, n),
                              make_rectangle(L, L, n, n, 0.7), jittered_mesh(L, n, 0.3, 0.2, 5)};
  const char* names[] = {"alternating", "same-diagonal", "alternating grain 0.7", "jittered"};
  for (int mi = 0; mi < 4; ++mi) {
    const ClothMesh& mesh = meshes[mi];
    const BendingEnergy E(mesh, {cotton1_C_B()});
    const Eigen::MatrixXd H = dense_hessian(E, flat_state(mesh), false);
    const int nv = mesh.num_nodes();
    Eigen::MatrixXd Hz(nv, nv);
    for (int a = 0; a < nv; ++a)
      for (int b = 0; b < nv; ++b) Hz(a, b) = H(3 * a + 2, 3 * b + 2);
    std::vector<int> in, out;
    for (int v = 0; v < nv; ++v) {
      const int i = v % n, j = v / n;
      (i >= ring && i < n - ring && j >= ring && j < n - ring ? in : out).push_back(v);
    }
    Eigen::MatrixXd Hii(in.size(), in.size()), Hio(in.size(), out.size());
    for (size_t a = 0; a < in.size(); ++a) {
      for (size_t b = 0; b < in.size(); ++b) Hii(a, b) = Hz(in[a], in[b]);
      for (size_t b = 0; b < out.size(); ++b) Hio(a, b) = Hz(in[a], out[b]);
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hii);
    for (int q = 0; q < 3; ++q) {
      Eigen::VectorXd w(nv);
      for (int v = 0; v < nv; ++v) {
        const double px = mesh.pattern_uv_m()(v, 0) - L / 2, py = mesh.pattern_uv_m()(v, 1) - L / 2;
        w(v) = q == 0 ? 0.5 * px * px : q == 1 ? 0.5 * py * py : px * py;
      }
      Eigen::VectorXd wo(out.size());
      for (size_t b = 0; b < out.size(); ++b) wo(b) = w(out[b]);
      const Eigen::VectorXd wi = ldlt.solve(-Hio * wo);
      Eigen::VectorXd wm = w;
      for (size_t a = 0; a < in.size(); ++a) wm(in[a]) = wi(a);
      const Eigen::VectorXd force = Hz * w;
      double fmax = 0.0, scale = 0.0;
      for (int v : in) fmax = std::max(fmax, std::abs(force(v)));
      for (int v = 0; v < nv; ++v) scale = std::max(scale, std::abs(Hz(v, v)) * (w.cwiseAbs().maxCoeff()));
      const double ratio = wm.dot(Hz * wm) / w.dot(Hz * w);
      std::printf("quadratic %d on %s: relaxed/prescribed energy %.8f, interior force %.2e of "
                  "scale\n", q, names[mi], ratio, fmax / scale);
      EXPECT_GT(ratio, 1.0 - 1e-9) << names[mi] << " " << q;
      EXPECT_LT(fmax, 1e-10 * scale) << names[mi] << " " << q;
    }
  }
}

TEST(BendingEnergy, CylinderAndSaddleOnJitteredMesh) {
  // Exactness for quadratics on an unstructured mesh: interior triangles of a jittered,
  // random-diagonal mesh see the analytic curvature of a cylinder and a saddle.
  const Eigen::Matrix3d C = cotton1_C_B();
  const double L = 0.2;
  const ClothMesh mesh = jittered_mesh(L, 30, 0.3, 0.5, 9);
  const BendingEnergy E(mesh, {C});
  for (double phi_deg : {0.0, 45.0, 90.0}) {
    const double phi = phi_deg * kPi / 180.0;
    const Eigen::VectorXd x = on_cylinder(mesh, 0.1, 0.5 + phi);
    double Ei, Ai;
    interior_energy(mesh, E, C, x, &Ei, &Ai);
    const double density = analytic_cylinder_energy(C, 1.0, 0.1, phi);
    std::printf("jittered cylinder phi %2.0f: interior rel err %+.5f\n", phi_deg,
                Ei / (density * Ai) - 1);
    EXPECT_NEAR(Ei, density * Ai, 0.01 * density * Ai);
  }
  Eigen::VectorXd x = flat_state(mesh);
  const double k = 0.5;
  for (int i = 0; i < mesh.num_nodes(); ++i)
    x(3 * i + 2) = k * (x(3 * i) - L / 2) * (x(3 * i + 1) - L / 2);
  Eigen::Matrix2d Kp;
  Kp << 0, k, k, 0;
  const Eigen::Vector3d kv = material_voigt(Kp, 0.5);
  double Ei, Ai;
  interior_energy(mesh, E, C, x, &Ei, &Ai);
  const double density = 0.5 * kv.dot(C * kv);
  std::printf("jittered saddle: interior rel err %+.5f\n", Ei / (density * Ai) - 1);
  EXPECT_NEAR(Ei, density * Ai, 0.02 * density * Ai);
}

TEST(BendingEnergy, TimingOn100x100) {
  const ClothMesh mesh = make_rectangle(1.0, 1.0, 100, 100, 0.3);
  const BendingEnergy E(mesh, {cotton1_C_B()});
  const Eigen::VectorXd x = random_curved_state(mesh, 0.003, 0.001, 1);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  Triplets t;
  const int reps = 3;
  double tv = 0, tg = 0, th = 0, thp = 0, Ev = 0;
  using clock = std::chrono::steady_clock;
  for (int r = 0; r < reps; ++r) {
    auto t0 = clock::now();
    Ev += E.value(x);
    auto t1 = clock::now();
    E.add_gradient(x, g);
    auto t2 = clock::now();
    t.clear();
    E.add_hessian(x, t, false);
    auto t3 = clock::now();
    t.clear();
    E.add_hessian(x, t, true);
    auto t4 = clock::now();
    tv += std::chrono::duration<double>(t1 - t0).count();
    tg += std::chrono::duration<double>(t2 - t1).count();
    th += std::chrono::duration<double>(t3 - t2).count();
    thp += std::chrono::duration<double>(t4 - t3).count();
  }
  auto t5 = clock::now();
  Eigen::SparseMatrix<double> S(x.size(), x.size());
  S.setFromTriplets(t.begin(), t.end());
  const double ts = std::chrono::duration<double>(clock::now() - t5).count();
  // project_psd is the Gauss-Newton part (no eigen-decomposition): cheaper than the exact one.
  std::printf("100x100 (%d triangles): value %.2f ms, gradient %.2f ms, hessian %.2f ms, "
              "hessian+PSD (Gauss-Newton) %.2f ms, %zu triplets, setFromTriplets %.2f ms, "
              "%ld nonzeros\n",
              mesh.num_triangles(), 1e3 * tv / reps, 1e3 * tg / reps, 1e3 * th / reps,
              1e3 * thp / reps, t.size(), 1e3 * ts, static_cast<long>(S.nonZeros()));
  EXPECT_TRUE(std::isfinite(Ev));
}
