// Tests of the body-vertex pairs' normal damping and friction: central finite differences
// of dF/dv against the force (face, edge and vertex closest features, zero tangential
// speed, sticking and sliding friction, moving points), symmetry and negative
// semi-definiteness of dF/dv, its 1-ring pattern, dissipation over random scenes, the
// normal damping and the sliding and sticking friction of one pair against hand-computed
// values, the reaction on the points, and bad inputs.
#include "fabricdrape/contact/body_vertex_damping.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "fabricdrape/collision/point_triangle.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/one_triangle.hpp"

using namespace fabricdrape;

namespace {

using Points = BodyVertexContact::Points;

using test::one_triangle;

// A tilted triangle t0, t1, t2 (5 cm) and its unit normal.
struct Tri {
  Eigen::Vector3d t0{0.010, 0.020, -0.005}, t1{0.060, 0.028, 0.004}, t2{0.022, 0.031, 0.047};
  Eigen::Vector3d normal() const { return (t1 - t0).cross(t2 - t0).normalized(); }
  Eigen::VectorXd x() const {
    Eigen::VectorXd x(9);
    x << t0, t1, t2;
    return x;
  }
};

const Eigen::VectorXd kMass = (Eigen::VectorXd(3) << 1.0e-3, 2.0e-3, 1.5e-3).finished();  // kg

Eigen::MatrixXd dense(const Triplets& t, Eigen::Index n) {
  Eigen::SparseMatrix<double> S(n, n);
  S.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(S);
}

Eigen::VectorXd force(const BodyVertexDamping& D, const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(x.size());
  D.add_force(x, v, f);
  return f;
}

// Relative error |J - J_fd|_F / |J|_F of dF/dv by central differences with step h (m/s).
double jacobian_v_fd_error(const BodyVertexDamping& D, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& v, double h) {
  Triplets t;
  D.add_jacobian_v(x, v, t);
  const Eigen::MatrixXd J = dense(t, x.size());
  Eigen::MatrixXd Jfd(x.size(), x.size());
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    Eigen::VectorXd vp = v, vm = v;
    vp[j] += h;
    vm[j] -= h;
    Jfd.col(j) = (force(D, x, vp) - force(D, x, vm)) / (vp[j] - vm[j]);
  }
  return (J - Jfd).norm() / J.norm();
}

// A point at distance thickness + s dhat from the triangle whose closest feature is `what`:
// "face" (above an interior point), "edge" (outside edge t0-t1, in the triangle's plane
// and above it), "vertex" (beyond t0).
Eigen::Vector3d point_near(const Tri& T, const std::string& what, double s,
                           const BodyVertexContactParameters& prm) {
  const Eigen::Vector3d n = T.normal();
  const double d = prm.thickness_m + s * prm.dhat_m;
  if (what == "face") return 0.2 * T.t0 + 0.5 * T.t1 + 0.3 * T.t2 + d * n;
  if (what == "edge") {
    const Eigen::Vector3d e = (T.t1 - T.t0).normalized();
    Eigen::Vector3d out = n.cross(e);  // in-plane, perpendicular to the edge
    if (out.dot(T.t2 - T.t0) > 0) out = -out;
    const Eigen::Vector3d dir = (0.6 * out + 0.8 * n).normalized();
    return 0.5 * (T.t0 + T.t1) + d * dir;
  }
  const Eigen::Vector3d away = (2.0 * T.t0 - T.t1 - T.t2).normalized();
  return T.t0 + d * (0.6 * away + 0.8 * n).normalized();
}

Points one_point(const Eigen::Vector3d& p) {
  Points P(1, 3);
  P.row(0) = p.transpose();
  return P;
}

}  // namespace

TEST(BodyVertexDamping, VelocityJacobianMatchesFiniteDifferences) {
  // One pair per case on the tilted triangle at s = gap/dhat = 0.5, c = 2e4 1/s, mu = 0.3,
  // eps_v = 1 mm/s. Cases: closest feature face / edge (one beta = 0) / vertex (beta =
  // (1, 0, 0)); velocities random with tangential relative speeds of 0.2-20 eps_v (sticking
  // and sliding), the point moving too; and a relative velocity along n only (u_t = 0, at
  // the mollifier's y = 0). Central differences in v with h = 1e-9 m/s; relative tolerance
  // |J - J_fd|_F / |J|_F <= 1e-6.
  const BodyVertexContactParameters prm;
  const Tri T;
  const Eigen::VectorXd x = T.x();
  std::mt19937 rng(7);
  std::normal_distribution<double> N01;
  FrictionParameters fr;
  double worst = 0.0;
  for (const std::string what : {"face", "edge", "vertex"}) {
    const Eigen::Vector3d p = point_near(T, what, 0.5, prm);
    const BodyVertexContact B(one_triangle(), kMass, one_point(p), prm);
    std::vector<BodyVertexPair> pairs;
    B.active_pairs(x, pairs);
    ASSERT_EQ(pairs.size(), 1u) << what;
    const PointTriangleClosest cl = closest_point_on_triangle(p, T.t0, T.t1, T.t2);
    const int zeros = (cl.barycentric.array() == 0.0).count();
    EXPECT_EQ(zeros, what == "face" ? 0 : what == "edge" ? 1 : 2) << what;
    for (double scale : {2e-4, 2e-3, 2e-2}) {  // m/s
      Points vp(1, 3);
      vp.row(0) = scale * Eigen::RowVector3d(N01(rng), N01(rng), N01(rng));
      const BodyVertexDamping D(B, vp, kDefaultContactDamping_1_s, fr);
      Eigen::VectorXd v(9);
      for (int k = 0; k < 9; ++k) v[k] = scale * N01(rng);
      const double e = jacobian_v_fd_error(D, x, v, 1e-9);
      worst = std::max(worst, e);
      EXPECT_LE(e, 1e-6) << what << " scale " << scale;
    }
    // Zero tangential speed: every node moves with the point plus 3 mm/s along n.
    const Eigen::Vector3d n = (p - cl.point).normalized();
    Points vp(1, 3);
    vp.row(0) << 0.001, -0.002, 0.0005;
    Eigen::VectorXd v(9);
    for (int k = 0; k < 3; ++k) v.segment<3>(3 * k) = vp.row(0).transpose() + 3e-3 * n;
    const BodyVertexDamping D(B, vp, kDefaultContactDamping_1_s, fr);
    Eigen::VectorXd f = force(D, x, v);
    Eigen::Vector3d ft = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) ft += f.segment<3>(3 * k);
    EXPECT_LE((ft - ft.dot(n) * n).norm(), 1e-9 * ft.norm()) << what;  // no friction
    const double e0 = jacobian_v_fd_error(D, x, v, 1e-9);
    worst = std::max(worst, e0);
    EXPECT_LE(e0, 1e-6) << what << " u_t = 0";
  }
  std::printf("[ fd ] worst relative error of dF/dv: %.2e\n", worst);
}

TEST(BodyVertexDamping, VelocityJacobianIsSymmetricNsdAndInsideTheOneRing) {
  // A 5 x 5 node cloth, 8 cm square, lying at y = 0 with +-1 mm vertical noise, and 40
  // points above and below it at gaps of 0.1-0.9 dhat: dF/dv must be symmetric (to 1e-12
  // of its largest entry), have no eigenvalue above 1e-12 of its largest magnitude, and
  // couple only nodes that share a triangle.
  const BodyVertexContactParameters prm;
  const ClothMesh mesh = make_rectangle(0.08, 0.08, 5, 5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const Eigen::MatrixX3d X0 = horizontal_sheet(mesh.pattern_uv_m(), 0.0);
  Eigen::VectorXd x(3 * mesh.num_nodes()), v(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    x.segment<3>(3 * i) = X0.row(i).transpose() + Eigen::Vector3d(0, 1e-3 * U(rng), 0);
    v.segment<3>(3 * i) = 5e-3 * Eigen::Vector3d(U(rng), U(rng), U(rng));
  }
  const Eigen::VectorXd mass = mesh.lumped_masses_kg({0.125});
  Points pts(40, 3);
  int kept = 0;
  while (kept < 40) {  // keep points whose true gap to the cloth is in (0.1, 0.9) dhat
    const Eigen::Vector3d p(0.08 * U(rng), 3e-3 * U(rng), 0.08 * U(rng));
    double d = 1e9;
    for (int f = 0; f < mesh.num_triangles(); ++f)
      d = std::min(d, (p - closest_point_on_triangle(p, x.segment<3>(3 * mesh.triangles()(f, 0)),
                                                     x.segment<3>(3 * mesh.triangles()(f, 1)),
                                                     x.segment<3>(3 * mesh.triangles()(f, 2)))
                                .point)
                          .norm());
    const double s = (d - prm.thickness_m) / prm.dhat_m;
    if (s > 0.1 && s < 0.9) pts.row(kept++) = p.transpose();
  }
  const BodyVertexContact B(mesh, mass, pts, prm);
  std::vector<BodyVertexPair> pairs;
  B.active_pairs(x, pairs);
  ASSERT_GE(pairs.size(), 40u);
  const BodyVertexDamping D(B, Points::Zero(40, 3), kDefaultContactDamping_1_s, FrictionParameters{});
  Triplets t;
  D.add_jacobian_v(x, v, t);
  std::set<std::pair<int, int>> ring;
  for (int f = 0; f < mesh.num_triangles(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ring.insert({mesh.triangles()(f, a), mesh.triangles()(f, b)});
  for (const auto& e : t) EXPECT_TRUE(ring.count({e.row() / 3, e.col() / 3})) << e.row() << " " << e.col();
  const Eigen::MatrixXd J = dense(t, x.size());
  const double big = J.cwiseAbs().maxCoeff();
  ASSERT_GT(big, 0.0);
  EXPECT_LE((J - J.transpose()).cwiseAbs().maxCoeff(), 1e-12 * big);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (J + J.transpose()));
  EXPECT_LE(es.eigenvalues().maxCoeff(), 1e-12 * es.eigenvalues().cwiseAbs().maxCoeff());
  EXPECT_LT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(BodyVertexDamping, DissipatesPowerInRandomScenes) {
  // Twenty random scenes of one tilted triangle and 12 points (every feature type) with
  // random cloth and point velocities: the total power of the pairs' forces, sum_k v_k.F_k
  // + sum_p v_p.F_p = sum over pairs of u.f, must be <= 0 (to 1e-14 of |v||F|), and < 0
  // in each scene (something moves relative to a contact).
  const BodyVertexContactParameters prm;
  const Tri T;
  const Eigen::VectorXd x = T.x();
  std::mt19937 rng(11);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U01(0.05, 0.95);
  for (int scene = 0; scene < 20; ++scene) {
    Points pts(12, 3), vp(12, 3);
    for (int j = 0; j < 12; ++j) {
      pts.row(j) = point_near(T, j % 3 == 0 ? "face" : j % 3 == 1 ? "edge" : "vertex", U01(rng), prm)
                       .transpose();
      vp.row(j) = 1e-2 * Eigen::RowVector3d(N01(rng), N01(rng), N01(rng));
    }
    Eigen::VectorXd v(9);
    for (int k = 0; k < 9; ++k) v[k] = 1e-2 * N01(rng);
    const BodyVertexDamping D(BodyVertexContact(one_triangle(), kMass, pts, prm), vp);
    const Eigen::VectorXd f = force(D, x, v);
    const Points fp = D.point_forces_N(x, v);
    double power = v.dot(f);
    for (int j = 0; j < 12; ++j) power += vp.row(j).dot(fp.row(j));
    const double scale = v.norm() * f.norm() + vp.norm() * fp.norm();
    EXPECT_LE(power, 1e-14 * scale) << "scene " << scene;
    EXPECT_LT(power, 0.0) << "scene " << scene;
    // Newton's third law: the reactions on the points balance the forces on the nodes.
    Eigen::Vector3d total = fp.colwise().sum().transpose();
    for (int k = 0; k < 3; ++k) total += f.segment<3>(3 * k);
    EXPECT_LE(total.norm(), 1e-12 * f.norm()) << "scene " << scene;
  }
}

TEST(BodyVertexDamping, OnePairMatchesHandComputedDampingAndFriction) {
  // A horizontal triangle at y = 0, corners (0,0,0), (0.04,0,0), (0,0,0.04) with masses
  // 1, 2, 1.5 g (w_T = 1.5 g), one body point at rest 0.5 mm (thickness) + 0.3 dhat above
  // its interior point (0.01, 0, 0.012), i.e. barycentric (0.45, 0.25, 0.3).
  // (1) Normal damping (mu = 0): every node falls at V = 5 mm/s; f_k = beta_k c w_T (1 -
  //     0.3^4)^2 V up, c = 2e4 1/s: total 0.14757... N, to 1e-12 relative.
  // (2) Sliding friction (c = 0): every node slides along +x at 20 mm/s (20 eps_v): f_k =
  //     -beta_k mu N x_hat with N = -kappa w_T b'(gap), the IPC barrier slope written out
  //     here, mu = 0.3; 1e-12 relative.
  // (3) Sticking (c = 0): 0.25 mm/s along +x: f = -mu N (2 - y/eps)/eps y x_hat, 1e-12.
  Eigen::VectorXd x(9);
  x << 0, 0, 0, 0.04, 0, 0, 0, 0, 0.04;
  const BodyVertexContactParameters prm;
  const double s = 0.3, gap = s * prm.dhat_m;
  const Eigen::Vector3d beta(0.45, 0.25, 0.3);
  const Eigen::Vector3d q = beta[1] * Eigen::Vector3d(0.04, 0, 0) + beta[2] * Eigen::Vector3d(0, 0, 0.04);
  const Points P = one_point(q + Eigen::Vector3d(0, prm.thickness_m + gap, 0));
  const BodyVertexContact B(one_triangle(), kMass, P, prm);
  const double wT = (1.0e-3 + 2.0e-3 + 1.5e-3) / 3.0;
  const double c = kDefaultContactDamping_1_s, V = 5e-3;
  {
    const BodyVertexDamping D(B, Points(0, 3), c, FrictionParameters{0.0, 1e-3});
    Eigen::VectorXd v(9);
    v << 0, -V, 0, 0, -V, 0, 0, -V, 0;
    const Eigen::VectorXd f = force(D, x, v);
    const double w = std::pow(1.0 - std::pow(s, 4), 2);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d expect(0, beta[k] * c * wT * w * V, 0);
      EXPECT_LE((f.segment<3>(3 * k) - expect).norm(), 1e-12 * expect.norm()) << k;
    }
    std::printf("[ damping ] one pair at s = 0.3, falling at 5 mm/s: %.6g N (analytic %.6g N)\n",
                f[1] + f[4] + f[7], c * wT * w * V);
    // The reaction pushes the point down by the same amount.
    EXPECT_NEAR(D.point_forces_N(x, v)(0, 1), -c * wT * w * V, 1e-12 * c * wT * w * V);
  }
  // IPC barrier b(d) = -(d - dhat)^2 ln(d/dhat): b'(d) = -2 (d - dhat) ln(d/dhat) - (d - dhat)^2/d.
  const double dh = prm.dhat_m;
  const double bprime = -2.0 * (gap - dh) * std::log(gap / dh) - (gap - dh) * (gap - dh) / gap;
  const double Nf = -B.kappa_1_s2() * wT * bprime;
  ASSERT_GT(Nf, 0.0);
  const double mu = 0.3, eps = 1e-3;
  for (const double speed : {20e-3, 0.25e-3}) {
    const BodyVertexDamping D(B, Points::Zero(1, 3), 0.0, FrictionParameters{mu, eps});
    Eigen::VectorXd v(9);
    v << speed, 0, 0, speed, 0, 0, speed, 0, 0;
    const Eigen::VectorXd f = force(D, x, v);
    const double mag = speed >= eps ? mu * Nf : mu * Nf * (2.0 - speed / eps) / eps * speed;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d expect(-beta[k] * mag, 0, 0);
      EXPECT_LE((f.segment<3>(3 * k) - expect).norm(), 1e-12 * expect.norm()) << k << " " << speed;
    }
  }
}

TEST(BodyVertexDamping, NothingOutsideTheSupportOrWithZeroCoefficients) {
  // A point 1.05 dhat beyond the thickness has no pair: no force and no Jacobian; c = 0 and
  // mu = 0 give no force either.
  const BodyVertexContactParameters prm;
  const Tri T;
  const Eigen::VectorXd x = T.x();
  Eigen::VectorXd v = Eigen::VectorXd::Constant(9, 0.01);
  const BodyVertexDamping far(
      BodyVertexContact(one_triangle(), kMass, one_point(point_near(T, "face", 1.05, prm)), prm),
      Points(0, 3));
  EXPECT_EQ(force(far, x, v).norm(), 0.0);
  Triplets t;
  far.add_jacobian_v(x, v, t);
  EXPECT_TRUE(t.empty());
  const BodyVertexContact near(one_triangle(), kMass, one_point(point_near(T, "face", 0.5, prm)), prm);
  EXPECT_EQ(force(BodyVertexDamping(near, Points(0, 3), 0.0, FrictionParameters{0.0, 1e-3}), x, v).norm(), 0.0);
  EXPECT_GT(force(BodyVertexDamping(near, Points(0, 3)), x, v).norm(), 0.0);
}

TEST(BodyVertexDamping, BadInputsThrowNamingTheField) {
  const BodyVertexContactParameters prm;
  const Tri T;
  const BodyVertexContact B(one_triangle(), kMass, one_point(point_near(T, "face", 0.5, prm)), prm);
  try {
    BodyVertexDamping(B, Points::Zero(2, 3), -1.0, FrictionParameters{-0.1, 0.0});
    FAIL() << "no throw";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    for (const char* f : {"point_velocity_W_m_s", "damping_1_s", "friction.mu", "friction.eps_v_m_s"})
      EXPECT_NE(m.find(f), std::string::npos) << f << " in " << m;
  }
  Points bad = Points::Zero(1, 3);
  bad(0, 1) = std::nan("");
  EXPECT_THROW(BodyVertexDamping(B, bad), InvalidInput);
  const BodyVertexDamping D(B, Points(0, 3));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(9);
  EXPECT_THROW(D.add_force(T.x(), Eigen::VectorXd::Zero(6), f), InvalidInput);
  Eigen::VectorXd inside = T.x();
  inside.segment<3>(0) = B.points_W_m().row(0).transpose();  // node on the point: gap < 0
  EXPECT_THROW(D.add_force(inside, Eigen::VectorXd::Zero(9), f), SimulationError);
}
