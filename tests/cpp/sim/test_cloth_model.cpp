// ClothModel's Jacobians: the exact ones against finite differences of forces(), and the
// Newton approximation (JacobianKind::newton) against what it promises.
#include "fabricdrape/sim/cloth_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <random>

#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

ClothModel cloth(int n, double size) {
  return ClothModel(make_rectangle(size, size, n, n), {Fabric(test::seed_table1())});
}

// A crumpled state resting partly inside the barrier support of a sphere below it, with
// random velocities (so friction, contact damping and strain-rate damping all act).
struct State {
  Eigen::VectorXd x, v;
  std::vector<PosedObstacle> obstacles;
};

State contact_state(const ClothModel& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double R = 0.2;
  const Eigen::MatrixX3d X = horizontal_sheet(m.mesh().pattern_uv_m(), 0.0);
  State s;
  s.x.resize(3 * X.rows());
  s.v.resize(3 * X.rows());
  const double t = m.contact_parameters().thickness_m, dhat = m.contact_parameters().dhat_m;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    // on the sphere's surface at gap 0.2..0.9 dhat, with tangential jitter
    Eigen::Vector3d p(X(i, 0) + 1e-3 * u(rng), 0.0, X(i, 2) + 1e-3 * u(rng));
    const double r = R + t + dhat * (0.55 + 0.35 * u(rng));
    p.y() = std::sqrt(std::max(0.0, r * r - p.x() * p.x() - p.z() * p.z()));
    s.x.segment<3>(3 * i) = p.normalized() * r;
    for (int k = 0; k < 3; ++k) s.v(3 * i + k) = 0.05 * u(rng);
  }
  s.obstacles.emplace_back(Sphere{R}, Pose{});
  return s;
}

Eigen::MatrixXd dense(const Triplets& t, Eigen::Index n) {
  Eigen::SparseMatrix<double> S(n, n);
  S.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(S);
}

}  // namespace

TEST(ClothModel, ExactJacobiansMatchFiniteDifferencesOfForces) {
  ClothModelOptions o;
  o.project_psd = false;
  const ClothModel m(make_rectangle(0.06, 0.06, 4, 4), {Fabric(test::seed_table1())}, o);
  const State s = contact_state(m, 3);
  ASSERT_TRUE(m.admissible(s.x, s.obstacles));
  const Eigen::Index n = s.x.size();
  Triplets Kt, Ct;
  m.jacobians(s.x, s.v, s.obstacles, Kt, Ct, JacobianKind::exact);
  const Eigen::MatrixXd K = dense(Kt, n), C = dense(Ct, n);
  Eigen::MatrixXd Kfd(n, n), Cfd(n, n);
  const double h = 1e-8;
  Eigen::VectorXd Fp(n), Fm(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd xp = s.x, xm = s.x, vp = s.v, vm = s.v;
    xp[j] += h;
    xm[j] -= h;
    m.forces(xp, s.v, s.obstacles, Fp);
    m.forces(xm, s.v, s.obstacles, Fm);
    Kfd.col(j) = (Fp - Fm) / (2 * h);
    vp[j] += h;
    vm[j] -= h;
    m.forces(s.x, vp, s.obstacles, Fp);
    m.forces(s.x, vm, s.obstacles, Fm);
    Cfd.col(j) = (Fp - Fm) / (2 * h);
  }
  EXPECT_LE((K - Kfd).norm(), 1e-5 * Kfd.norm());
  EXPECT_LE((C - Cfd).norm(), 1e-5 * Cfd.norm());
}

TEST(ClothModel, NewtonMatrixIsSymmetricPositiveDefiniteForLargeSteps) {
  const ClothModel m = cloth(6, 0.1);
  const State s = contact_state(m, 5);
  ASSERT_TRUE(m.admissible(s.x, s.obstacles));
  const Eigen::Index n = s.x.size();
  Triplets Kt, Ct;
  m.jacobians(s.x, s.v, s.obstacles, Kt, Ct, JacobianKind::newton);
  Eigen::MatrixXd K = dense(Kt, n), C = dense(Ct, n);
  K = 0.5 * (K + K.transpose()).eval();  // as ClothProblem hands it to the integrators
  C = 0.5 * (C + C.transpose()).eval();
  Eigen::VectorXd M3(n);
  for (int i = 0; i < m.num_nodes(); ++i) M3.segment<3>(3 * i).setConstant(m.masses_kg()(i));
  for (double gamma : {1e-4, 1e-3, 2e-2, 0.1}) {
    const Eigen::MatrixXd A = Eigen::MatrixXd(M3.asDiagonal()) - gamma * C - gamma * gamma * K;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "gamma = " << gamma;
  }
}

TEST(ClothModel, NewtonMatrixKeepsMembraneAndContactAndDropsBendingCouplings) {
  // Without velocities, no strain-rate, friction or damping term acts on K, so the Newton K
  // differs from the exact (Gauss-Newton) one only in the bending blocks between different
  // nodes: node-diagonal blocks equal, off-diagonal blocks those of the membrane alone.
  const ClothModel m = cloth(6, 0.1);
  State s = contact_state(m, 7);
  s.v.setZero();
  const Eigen::Index n = s.x.size();
  Triplets Ke, Kn, C;
  m.jacobians(s.x, s.v, s.obstacles, Ke, C, JacobianKind::exact);
  m.jacobians(s.x, s.v, s.obstacles, Kn, C, JacobianKind::newton);
  const Eigen::MatrixXd E = dense(Ke, n), N = dense(Kn, n);
  Triplets Hm;
  m.membrane().add_hessian(s.x, Hm, true);
  const Eigen::MatrixXd Mem = -dense(Hm, n);
  double off_scale = 0.0, bending_off = 0.0;
  for (int a = 0; a < m.num_nodes(); ++a)
    for (int b = 0; b < m.num_nodes(); ++b) {
      const auto e = E.block<3, 3>(3 * a, 3 * b), nn = N.block<3, 3>(3 * a, 3 * b);
      if (a == b) {
        EXPECT_LE((e - nn).norm(), 1e-12 * e.norm() + 1e-300) << "node " << a;
      } else {
        EXPECT_LE((nn - Mem.block<3, 3>(3 * a, 3 * b)).norm(), 1e-12 * (nn.norm() + 1e-30));
        off_scale = std::max(off_scale, e.norm());
        bending_off = std::max(bending_off, (e - nn).norm());
      }
    }
  EXPECT_GT(bending_off, 0.0);  // the exact one really has bending couplings
  EXPECT_GT(off_scale, 0.0);
}
