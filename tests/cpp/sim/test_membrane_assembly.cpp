// MembraneAssembly (and the fused MembraneEnergy::element_newton_jacobians it uses) against
// the triplet route it replaces: add_newton_hessian (PSD by the tensile stress), add_strain_rate_damping_
// jacobian and its _x variant, summed by Eigen's setFromTriplets into K = -H + Dx, C = Dv.
// Relative tolerance 1e-12 of the largest entry (the same arithmetic, reordered).
#include "fabricdrape/sim/membrane_assembly.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "fabricdrape/fabric/fabric.hpp"
#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

struct Case {
  Eigen::VectorXd x, v;
};

// A sheet under random stretch, compression (so that the PSD projection acts) and
// out-of-plane noise; random velocities.
Case random_case(const ClothMesh& mesh, unsigned seed, double noise_m) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.3);
  Case c;
  c.x.resize(3 * X.rows());
  c.v.resize(3 * X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    // 5 % stretch along x, 10 % compression along z, plus noise.
    c.x.segment<3>(3 * i) << 1.05 * X(i, 0) + noise_m * u(rng), X(i, 1) + noise_m * u(rng),
        0.9 * X(i, 2) + noise_m * u(rng);
    c.v.segment<3>(3 * i) << u(rng), u(rng), u(rng);
  }
  return c;
}

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

// `nonzero`: the reference must have a non-zero entry (false for a collapsed sheet, where
// H projects to 0; the values must then still be finite and equal).
// `damping_dx`: whether the damping's position Jacobian is included (MembraneAssembly::add).
void expect_equal_to_triplet_route(const ClothMesh& mesh, const Case& c, double beta_s,
                                   bool nonzero = true, bool damping_dx = true) {
  const MembraneEnergy W(mesh, {Fabric(test::seed_table1()).C_membrane()});
  const BlockPattern P(mesh);
  const MembraneAssembly A(W, P);
  Eigen::SparseMatrix<double> K, C;
  P.set_zero(K);
  P.set_zero(C);
  A.add(c.x, c.v, beta_s, true, damping_dx, K, C);

  Triplets H, Dv, Dx;
  W.add_newton_hessian(c.x, H);
  if (beta_s > 0) {
    W.add_strain_rate_damping_jacobian(c.x, beta_s, Dv);
    if (damping_dx) W.add_strain_rate_damping_jacobian_x(c.x, c.v, beta_s, Dx);
  }
  Triplets Kt = Dx;
  for (const auto& t : H) Kt.emplace_back(t.row(), t.col(), -t.value());
  Eigen::SparseMatrix<double> Kr(P.size(), P.size()), Cr(P.size(), P.size());
  Kr.setFromTriplets(Kt.begin(), Kt.end());
  Cr.setFromTriplets(Dv.begin(), Dv.end());
  const Eigen::MatrixXd Kd(K), Krd(Kr), Cd(C), Crd(Cr);
  ASSERT_TRUE(Kd.allFinite() && Cd.allFinite());
  if (nonzero) ASSERT_GT(max_abs(Krd), 0.0);
  EXPECT_LE(max_abs(Kd - Krd), 1e-12 * max_abs(Krd));
  if (beta_s > 0) {
    if (nonzero) ASSERT_GT(max_abs(Crd), 0.0);
    EXPECT_LE(max_abs(Cd - Crd), 1e-12 * max_abs(Crd));
  } else {
    EXPECT_EQ(max_abs(Cd), 0.0);
  }
}

}  // namespace

TEST(MembraneAssembly, EqualsTheTripletRouteOnAStretchedAndCompressedSheet) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 7, 5, 0.3);
  expect_equal_to_triplet_route(mesh, random_case(mesh, 1, 2e-3), 1e-4);
}

// The Newton form without the damping's position Jacobian: K = -H only (the reference then
// leaves Dx out too; with Dx included the two would differ, Dx is non-zero at random v).
TEST(MembraneAssembly, LeavesOutTheDampingPositionJacobianWhenAsked) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 7, 5, 0.3);
  expect_equal_to_triplet_route(mesh, random_case(mesh, 4, 2e-3), 1e-4, true, false);
}

TEST(MembraneAssembly, EqualsTheTripletRouteWithoutDamping) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 7, 5);
  expect_equal_to_triplet_route(mesh, random_case(mesh, 2, 2e-3), 0.0);
}

TEST(MembraneAssembly, EqualsTheTripletRouteOnFlatAndCollapsedTriangles) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 4, 3);
  // Flat at rest, zero velocity: only the material stiffness is non-zero.
  Case flat = random_case(mesh, 3, 0.0);
  flat.x = [&] {
    const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.3);
    Eigen::VectorXd x(3 * X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
    return x;
  }();
  expect_equal_to_triplet_route(mesh, flat, 1e-4);
  // Every node at one point (coincident corners: F = 0, all compressive, PSD projection).
  Case collapsed = random_case(mesh, 4, 0.0);
  for (int i = 0; i < mesh.num_nodes(); ++i) collapsed.x.segment<3>(3 * i) << 0.01, 0.3, -0.02;
  expect_equal_to_triplet_route(mesh, collapsed, 1e-4, false);
}

// With the air drag, C gains exactly the drag's dF/dv (the triplet route: AirDrag's own
// add_jacobian_v), with and without the membrane's damping.
TEST(MembraneAssembly, AddsTheAirDragsVelocityJacobianToC) {
  const ClothMesh mesh = make_rectangle(0.1, 0.08, 5, 4, 0.3);
  const Case c = random_case(mesh, 21, 2e-3);
  const MembraneEnergy W(mesh, {Fabric(test::seed_table1()).C_membrane()});
  const AirDrag D(mesh);
  const BlockPattern P(mesh);
  const MembraneAssembly A(W, P);
  for (const double beta_s : {0.0, 1e-4}) {
    Eigen::SparseMatrix<double> K, C, K0, C0;
    P.set_zero(K);
    P.set_zero(C);
    P.set_zero(K0);
    P.set_zero(C0);
    A.add(c.x, c.v, beta_s, true, false, K, C, &D);
    A.add(c.x, c.v, beta_s, true, false, K0, C0);
    Triplets Dv;
    D.add_jacobian_v(c.x, c.v, Dv);
    Eigen::SparseMatrix<double> Dr(P.size(), P.size());
    Dr.setFromTriplets(Dv.begin(), Dv.end());
    const Eigen::MatrixXd Drd(Dr);
    ASSERT_GT(max_abs(Drd), 0.0);
    EXPECT_EQ(Eigen::MatrixXd(K), Eigen::MatrixXd(K0));  // K untouched
    EXPECT_LE(max_abs(Eigen::MatrixXd(C) - Eigen::MatrixXd(C0) - Drd), 1e-12 * max_abs(Drd));
  }
}
