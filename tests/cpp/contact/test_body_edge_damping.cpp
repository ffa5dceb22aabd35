// BodyEdgeDamping: the velocity Jacobian against central differences (normal damping and
// friction, sliding and sticking), symmetry and negative semi-definiteness, the power of the
// pairs' forces (never positive), the balance of the forces on the cloth and on the body,
// one pair against the formula written out here, and bad inputs.
#include "fabricdrape/contact/body_edge_damping.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <random>

#include "fabricdrape/common/error.hpp"
#include "support/one_triangle.hpp"

using namespace fabricdrape;

namespace {

using Points = BodyEdgeContact::Points;

// Cloth: one tilted triangle; body: `n` edges crossing cloth edge 0-1 near its middle at
// gaps dhat * (0.2 .. 0.8) above the triangle's plane (line-line pairs).
struct Scene {
  ClothMesh mesh = test::one_triangle();
  Eigen::VectorXd x = Eigen::VectorXd(9), mass = Eigen::Vector3d(2e-4, 3e-4, 2.5e-4);
  Points pts;
  Eigen::MatrixX2i edges;
};
Scene scene(int n, unsigned seed) {
  Scene s;
  const Eigen::Vector3d t0(0.010, 0.020, -0.005), t1(0.060, 0.028, 0.004), t2(0.022, 0.031, 0.047);
  s.x << t0, t1, t2;
  const BodyVertexContactParameters prm;
  const Eigen::Vector3d e = (t1 - t0).normalized(), nrm = (t1 - t0).cross(t2 - t0).normalized();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  s.pts.resize(2 * n, 3);
  s.edges.resize(n, 2);
  for (int q = 0; q < n; ++q) {
    const Eigen::Vector3d across = (nrm.cross(e) + (U(rng) - 0.5) * e).normalized();
    const Eigen::Vector3d perp = e.cross(across).normalized();
    const Eigen::Vector3d c = t0 + (0.35 + 0.3 * U(rng)) * (t1 - t0) +
                              (prm.thickness_m + (0.2 + 0.6 * U(rng)) * prm.dhat_m) * perp *
                                  (perp.dot(nrm) > 0 ? 1.0 : -1.0);
    s.pts.row(2 * q) = (c - 0.01 * across).transpose();
    s.pts.row(2 * q + 1) = (c + 0.01 * across).transpose();
    s.edges.row(q) << 2 * q, 2 * q + 1;
  }
  return s;
}

Eigen::VectorXd force(const BodyEdgeDamping& D, const BodyEdgeContact& B, const Eigen::VectorXd& x,
                      const Eigen::VectorXd& v) {
  std::vector<BodyEdgePair> pairs;
  B.active_pairs(x, pairs);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(x.size());
  D.add_force(x, v, pairs, f);
  return f;
}

}  // namespace

TEST(BodyEdgeDamping, VelocityJacobianMatchesFiniteDifferencesAndIsSymmetricNsd) {
  // Random node velocities of 0.1 m/s (sliding, beyond the friction mollifier's 1 cm/s) and
  // 1 mm/s (sticking), moving body points: central differences with h = 1e-7 m/s, relative
  // tolerance 1e-6 of the largest entry.
  const Scene s = scene(6, 3);
  const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges);
  std::vector<BodyEdgePair> pairs;
  B.active_pairs(s.x, pairs);
  ASSERT_EQ(pairs.size(), 6u);
  std::mt19937 rng(5);
  std::normal_distribution<double> N01;
  for (double speed : {0.1, 1e-3}) {
    Eigen::VectorXd v(9);
    for (int i = 0; i < 9; ++i) v[i] = speed * N01(rng);
    Points vp(s.pts.rows(), 3);
    for (int i = 0; i < vp.rows(); ++i) vp.row(i) = 0.3 * speed * Eigen::RowVector3d(N01(rng), N01(rng), N01(rng));
    const BodyEdgeDamping D(B, vp, kDefaultContactDamping_1_s, FrictionParameters{0.4, 1e-2});
    Triplets t;
    D.add_jacobian_v(s.x, v, pairs, t);
    Eigen::SparseMatrix<double> J(9, 9);
    J.setFromTriplets(t.begin(), t.end());
    const Eigen::MatrixXd Jd(J);
    Eigen::MatrixXd Jfd(9, 9);
    const double h = 1e-7;
    for (int k = 0; k < 9; ++k) {
      Eigen::VectorXd vp1 = v, vm = v;
      vp1[k] += h;
      vm[k] -= h;
      Jfd.col(k) = (force(D, B, s.x, vp1) - force(D, B, s.x, vm)) / (2 * h);
    }
    const double scale = Jd.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    EXPECT_LE((Jd - Jfd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "speed " << speed;
    EXPECT_LE((Jd - Jd.transpose()).cwiseAbs().maxCoeff(), 1e-12 * scale);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Jd);
    EXPECT_LE(es.eigenvalues().maxCoeff(), 1e-12 * scale);
    // Only nodes 0 and 1 (the cloth edge) take part.
    EXPECT_EQ(Jd.row(6).norm() + Jd.row(7).norm() + Jd.row(8).norm(), 0.0);
    // Power of the pairs' forces on the cloth and on the body: never positive.
    const Eigen::VectorXd f = force(D, B, s.x, v);
    const Points fp = D.point_forces_N(s.x, v, pairs);
    double power = f.dot(v);
    for (int i = 0; i < vp.rows(); ++i) power += fp.row(i).dot(vp.row(i));
    EXPECT_LT(power, 0.0) << "speed " << speed;
    // Balance: the forces on the body are minus those on the cloth.
    Eigen::Vector3d sum = fp.colwise().sum().transpose();
    for (int i = 0; i < 3; ++i) sum += f.segment<3>(3 * i);
    EXPECT_LE(sum.norm(), 1e-12 * f.norm());
  }
}

TEST(BodyEdgeDamping, OnePairMatchesTheNormalDampingFormula) {
  // One pair, no friction, cloth nodes 0 and 1 moving at v0, v1 towards a body at rest: the
  // force on the cloth's contact point is -c w m w(g) (n . u) n with u = (1 - s) v0 + s v1,
  // w = (m0 + m1)/2, w(g) = (1 - (g/dhat)^4)^2, spread as (1 - s), s; written out here.
  const Scene s = scene(1, 9);
  const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges);
  std::vector<BodyEdgePair> pairs;
  B.active_pairs(s.x, pairs);
  ASSERT_EQ(pairs.size(), 1u);
  const BodyEdgePair& p = pairs[0];
  const double c = 100.0;
  const BodyEdgeDamping D(B, Points(0, 3), c, FrictionParameters{0.0, 1e-2});
  Eigen::VectorXd v = Eigen::VectorXd::Zero(9);
  v.segment<3>(0) = Eigen::Vector3d(0.01, 0.05, -0.02);
  v.segment<3>(3) = Eigen::Vector3d(-0.03, 0.02, 0.01);
  const Eigen::Vector3d a0 = s.x.segment<3>(0), a1 = s.x.segment<3>(3);
  const Eigen::Vector3d b0 = s.pts.row(0).transpose(), b1 = s.pts.row(1).transpose();
  // Closest points of the two lines (line-line pair): solve the 2 x 2 normal equations.
  const Eigen::Vector3d d1 = a1 - a0, d2 = b1 - b0, r0 = a0 - b0;
  Eigen::Matrix2d A;
  A << d1.dot(d1), -d1.dot(d2), -d1.dot(d2), d2.dot(d2);
  const Eigen::Vector2d st = A.inverse() * Eigen::Vector2d(-d1.dot(r0), d2.dot(r0));
  const double sp = st[0];
  const Eigen::Vector3d n = ((b0 + st[1] * d2) - (a0 + sp * d1)).normalized();
  const Eigen::Vector3d u = (1 - sp) * v.segment<3>(0) + sp * v.segment<3>(3);
  const double g = p.gap_m / B.dhat_m(), wg = std::pow(1 - std::pow(g, 4), 2);
  const Eigen::Vector3d fc = -c * 0.5 * (s.mass[0] + s.mass[1]) * p.mollifier * wg * n.dot(u) * n;
  const Eigen::VectorXd f = force(D, B, s.x, v);
  EXPECT_LE((f.segment<3>(0) - (1 - sp) * fc).norm(), 1e-10 * fc.norm());
  EXPECT_LE((f.segment<3>(3) - sp * fc).norm(), 1e-10 * fc.norm());
  EXPECT_EQ(f.segment<3>(6).norm(), 0.0);
}

TEST(BodyEdgeDamping, BadInputsAreNamed) {
  const Scene s = scene(1, 1);
  const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges);
  try {
    BodyEdgeDamping(B, Points::Zero(5, 3), -1.0, FrictionParameters{-0.1, 0.0});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    for (const char* field : {"point_velocity_W_m_s", "damping_1_s", "friction.mu", "friction.eps_v_m_s"})
      EXPECT_NE(w.find(field), std::string::npos) << field << " in " << w;
  }
  const BodyEdgeDamping D(B, Points(0, 3));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(9);
  EXPECT_THROW(D.add_force(s.x, Eigen::VectorXd::Zero(4), {}, f), InvalidInput);
}
