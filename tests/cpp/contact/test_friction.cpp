// Tests of regularised Coulomb friction: the mollifier, finite differences of dF/dx and
// dF/dv (tangential speeds across eps_v and near 0, curved, translating and rotating
// obstacles), symmetry and sign of dF/dv, and the force balance of a node on a tilted plane.
#include "fabricdrape/contact/friction.hpp"

#include <gtest/gtest.h>

#include "support/force_fd.hpp"
#include "support/seed_fabrics.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

using namespace fabricdrape;

namespace {

constexpr double kDhat = kDefaultBarrierSupport_m;
constexpr double kT = kDefaultContactOffset_m;
constexpr double kEps = kDefaultFrictionEpsV_m_s;

// A single node at `gap` outside `ob` in the direction `dir_S` from `surf_S` (shape frame),
// moving with the obstacle's material velocity plus a tangential slip of speed `slip` along
// `t_dir` (projected to the tangent plane) and a normal velocity `vn`.
struct NodeState {
  Eigen::VectorXd x, v;
};
NodeState node_near(const PosedObstacle& ob, const Eigen::Vector3d& surf_S,
                    const Eigen::Vector3d& dir_S, double gap, const Eigen::Vector3d& t_dir,
                    double slip, double vn) {
  const Eigen::Matrix3d& R = ob.pose().R_WS;
  const Eigen::Vector3d p = R * (surf_S + (kT + gap) * dir_S.normalized()) + ob.pose().p_WS;
  const Eigen::Vector3d n = ob.evaluate_world(p).normal;
  Eigen::Vector3d t = t_dir - n * n.dot(t_dir);
  t.normalize();
  NodeState s{p, ob.velocity_at(p) + slip * t + vn * n};
  return s;
}

Pose tilted_pose() {
  return Pose{Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.2, 0.4).normalized()).toRotationMatrix(),
              Eigen::Vector3d(0.1, 0.7, 0.0)};
}

}  // namespace

TEST(Friction, MollifierIsC1AndReachesOne) {
  EXPECT_EQ(friction_f1(0.0, kEps), 0.0);
  EXPECT_EQ(friction_f1(kEps, kEps), 1.0);
  EXPECT_EQ(friction_f1(5 * kEps, kEps), 1.0);
  EXPECT_DOUBLE_EQ(friction_f1(0.5 * kEps, kEps), 0.75);
  EXPECT_DOUBLE_EQ(friction_f1_over_y(0.0, kEps), 2.0 / kEps);
  EXPECT_DOUBLE_EQ(friction_f1_over_y(0.5 * kEps, kEps), 0.75 / (0.5 * kEps));
  // One-sided slopes at eps_v: both 0 (to 1e-6 of the slope 2/eps at 0).
  const double h = 1e-9;
  EXPECT_NEAR((friction_f1(kEps, kEps) - friction_f1(kEps - h, kEps)) / h, 0.0, 1e-6 * 2 / kEps);
  EXPECT_NEAR((friction_f1(kEps + h, kEps) - friction_f1(kEps, kEps)) / h, 0.0, 1e-12);
}

TEST(Friction, JacobiansMatchFiniteDifferences) {
  // Plane, sphere, box edge, cylinder rim, translating + rotating capsule; tangential slip
  // speeds from 0 to 100 eps_v, including 0.999 and 1.001 eps_v, and a normal velocity.
  // Central differences, hx = 1e-6 gap, hv = 1e-6 eps_v. Tolerance 1e-5 relative (Frobenius)
  // for both Jacobians, except slip exactly 0 where |u| u makes the central difference of
  // dF/dv off by hv/(2 eps_v) = 5e-7 (still within 1e-5).
  struct Case {
    ShapeGeometry g;
    Eigen::Vector3d surf, dir, lin, ang;
  };
  const std::vector<Case> cases = {
      {Plane{}, {0.1, 0, 0.2}, {0, 1, 0}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
      {Sphere{0.05}, {0, 0, 0}, {0.3, 0.8, -0.4}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
      {Box{Eigen::Vector3d(0.2, 0.02, 0.1)}, {0.05, 0.02, 0.1}, {0, 1, 0.7},
       Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
      {Cylinder{0.15, 0.015}, {0.15 * std::cos(1.0), 0.015, 0.15 * std::sin(1.0)},
       {std::cos(1.0), 0.8, std::sin(1.0)}, Eigen::Vector3d(0.02, -0.01, 0.03),
       Eigen::Vector3d(0.0, 0.5, 0.0)},
      {Capsule{0.03, 0.1}, Eigen::Vector3d(0.0, 0.05, 0.0) + 0.03 * Eigen::Vector3d(1, 0, 0.5).normalized(),
       {1, 0, 0.5}, Eigen::Vector3d(0.1, 0.0, -0.05),
       Eigen::Vector3d(0.3, -0.7, 1.1)},
  };
  double worst_x = 0, worst_v = 0;
  for (const Case& c : cases) {
    const PosedObstacle ob(c.g, tilted_pose(), c.lin, c.ang);
    for (double slip : {0.0, 1e-3 * kEps, 0.5 * kEps, 0.999 * kEps, 1.001 * kEps, 3 * kEps,
                        100 * kEps}) {
      for (double vn : {0.0, 0.02}) {
        const double gap = 0.3 * kDhat;
        // Sphere "surf" is the centre: move out to its surface first.
        Eigen::Vector3d surf = c.surf;
        if (std::holds_alternative<Sphere>(c.g)) surf = 0.05 * c.dir.normalized();
        const NodeState s = node_near(ob, surf, c.dir, gap, Eigen::Vector3d(1, 0.3, -0.6), slip, vn);
        const ContactBarrier B(Eigen::VectorXd::Constant(1, 2e-5), {ob});
        const CoulombFriction F(B, {0.4, kEps});
        const Eigen::Vector3d f = F.force_N(s.x, s.v);
        const double N = B.normal_force_N(s.x)[0];
        ASSERT_GT(N, 0);
        EXPECT_NEAR(f.norm(), 0.4 * N * friction_f1(slip, kEps), 1e-9 * N)
            << ob.shape().kind() << " slip " << slip;
        // Floor: 1e-3 of the scale mu N / gap of a position Jacobian.
        const test::ForceFdErrors e =
            test::force_fd_errors(F, s.x, s.v, 1e-6 * gap, 1e-6 * kEps, 1e-3 * 0.4 * N / gap);
        EXPECT_LE(e.jx, 1e-5) << ob.shape().kind() << " slip/eps " << slip / kEps << " vn " << vn;
        worst_x = std::max(worst_x, e.jx);
        EXPECT_LE(e.jv, 1e-5) << ob.shape().kind() << " slip/eps " << slip / kEps << " vn " << vn;
        worst_v = std::max(worst_v, e.jv);
      }
    }
  }
  std::cout << "[ measured ] friction FD: max rel. error dF/dx " << worst_x << ", dF/dv "
            << worst_v << "\n";
}

TEST(Friction, VelocityJacobianIsSymmetricDampingAndPositionJacobianIsNot) {
  const PosedObstacle ob(Sphere{0.05}, tilted_pose());
  const ContactBarrier B(Eigen::VectorXd::Constant(1, 2e-5), {ob});
  const CoulombFriction F(B);
  for (double slip : {0.0, 0.3 * kEps, 2 * kEps}) {
    const NodeState s =
        node_near(ob, Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d::UnitY(), 0.2 * kDhat,
                  Eigen::Vector3d(1, 0, 0.2), slip, 0.0);
    Triplets tv, tx;
    F.add_jacobian_v(s.x, s.v, tv);
    F.add_jacobian_x(s.x, s.v, tx);
    const Eigen::Matrix3d Jv = test::dense_matrix(tv, 3), Jx = test::dense_matrix(tx, 3);
    EXPECT_LE((Jv - Jv.transpose()).norm(), 1e-14 * Jv.norm());
    EXPECT_LE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Jv).eigenvalues().maxCoeff(),
              1e-12 * Jv.norm());
    if (slip > 0) EXPECT_GT((Jx - Jx.transpose()).norm(), 1e-3 * Jx.norm()) << slip;
  }
}

TEST(Friction, SecantVelocityJacobianIsTheChordThroughRest) {
  // The Newton matrix's secant S = -mu N g P (add_secant_jacobian_v): S w = F for the
  // relative velocity w (the chord from w = 0), symmetric negative semi-definite, equal to
  // dF/dv across the slip direction and stiffer than it along the slip; dF/dv itself for
  // contacts at or above the speed threshold.
  const PosedObstacle ob(Sphere{0.05}, tilted_pose());
  const ContactBarrier B(Eigen::VectorXd::Constant(1, 2e-5), {ob});
  const CoulombFriction F(B);
  for (double slip : {0.0, 0.3 * kEps, 2 * kEps, 20 * kEps}) {
    const NodeState s =
        node_near(ob, Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d::UnitY(), 0.2 * kDhat,
                  Eigen::Vector3d(1, 0, 0.2), slip, 0.0);
    std::vector<NodeContact> cs;
    B.contacts(s.x, cs);
    ASSERT_EQ(cs.size(), 1u);
    Triplets ts, tv, tsame;
    F.add_secant_jacobian_v(s.x, s.v, cs, std::numeric_limits<double>::infinity(), ts);
    F.add_jacobian_v(s.x, s.v, cs, tv);
    F.add_secant_jacobian_v(s.x, s.v, cs, 0.5 * slip, tsame);  // |u| = slip: not below
    const Eigen::Matrix3d S = test::dense_matrix(ts, 3), Jv = test::dense_matrix(tv, 3);
    EXPECT_LE((test::dense_matrix(tsame, 3) - Jv).norm(), 1e-14 * Jv.norm()) << slip;
    const Eigen::Vector3d f = F.force_N(s.x, s.v);
    EXPECT_LE((S * s.v - f).norm(), 1e-12 * std::max(f.norm(), 1e-30) + 1e-300) << slip;
    EXPECT_LE((S - S.transpose()).norm(), 1e-14 * S.norm());
    EXPECT_LE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues().maxCoeff(),
              1e-12 * S.norm());
    const Eigen::Vector3d n = cs[0].normal;
    EXPECT_LE((S * n).norm(), 1e-12 * S.norm());  // no normal stiffness
    if (slip > 0) {
      const Eigen::Vector3d uh = (s.v - n * n.dot(s.v)).normalized();
      const Eigen::Vector3d t2 = n.cross(uh);
      EXPECT_NEAR(t2.dot(S * t2), t2.dot(Jv * t2), 1e-12 * S.norm()) << slip;
      EXPECT_LT(uh.dot(S * uh), uh.dot(Jv * uh)) << slip;  // stiffer along the slip
    } else {
      EXPECT_LE((S - Jv).norm(), 1e-14 * Jv.norm());  // at rest both are -2 mu N / eps P
    }
  }
}

TEST(Friction, TiltedPlaneForceBalance) {
  // A floor tilted by alpha about z; the node rests at the gap where the barrier carries the
  // normal component of its weight, m g cos(alpha) (bisection on the scalar barrier).
  const double alpha = 0.35, mu = 0.5, m = 2e-5, g = kStandardGravity_m_s2;
  const Pose pose{Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                  Eigen::Vector3d(0, 0.3, 0)};
  const PosedObstacle plane(Plane{}, pose);
  const ContactBarrier B(Eigen::VectorXd::Constant(1, m), {plane});
  const CoulombFriction F(B, {mu, kEps});
  const Eigen::Vector3d n = pose.R_WS.col(1);
  const Eigen::Vector3d gravity(0, -m * g, 0);
  const Eigen::Vector3d downhill = (gravity - n * n.dot(gravity)).normalized();
  double lo = 1e-12, hi = kDhat * (1 - 1e-12);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (-m * B.kappa_1_s2() * ipc_barrier_d1(mid, kDhat) > m * g * std::cos(alpha) ? lo : hi) = mid;
  }
  const double gap = 0.5 * (lo + hi);
  const Eigen::VectorXd x = pose.p_WS + (kT + gap) * n + 0.2 * downhill;
  const double N = B.normal_force_N(x)[0];
  EXPECT_NEAR(N, m * g * std::cos(alpha), 1e-10 * m * g);
  // Barrier force + gravity has no normal component left.
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(3);
  B.add_gradient(x, grad);
  EXPECT_NEAR((-grad + gravity).dot(n), 0.0, 1e-10 * m * g);

  // Sliding fast (|v_t| = 100 eps_v, plus a normal velocity that must not matter):
  // |F| = mu N exactly, opposite to the slip, in the tangent plane.
  for (double speed : {100 * kEps, 1.0001 * kEps, 1.0}) {
    const Eigen::VectorXd v = speed * downhill + 0.01 * n;
    const Eigen::Vector3d f = F.force_N(x, v);
    EXPECT_NEAR(f.norm(), mu * N, 1e-12 * mu * N);
    EXPECT_NEAR(f.dot(n), 0.0, 1e-15 * mu * N);
    EXPECT_NEAR(f.normalized().dot(downhill), -1.0, 1e-14);
  }
  // Towards rest the force goes to 0 smoothly: |F|/(mu N) = f1(|v|) = 2 r - r^2, r = |v|/eps.
  for (double r : {0.5, 1e-2, 1e-4, 1e-8}) {
    const Eigen::Vector3d f = F.force_N(x, r * kEps * downhill);
    EXPECT_NEAR(f.norm() / (mu * N), 2 * r - r * r, 1e-12) << r;
  }
  EXPECT_EQ(F.force_N(x, Eigen::Vector3d::Zero()).norm(), 0.0);
  // tan(alpha) = 0.365 < mu: the node creeps at the speed where friction balances the
  // downhill pull, f1(y) = tan(alpha)/mu, i.e. y = eps (1 - sqrt(1 - tan(alpha)/mu)). The
  // total force (gravity + barrier + friction) vanishes there (relative 1e-10 of m g).
  const double tau = std::tan(alpha) / mu;
  const double creep = kEps * (1 - std::sqrt(1 - tau));
  const Eigen::Vector3d total = gravity - grad + F.force_N(x, creep * downhill);
  EXPECT_LE(total.norm(), 1e-10 * m * g);
  EXPECT_LT(creep, kEps);
  std::cout << "[ measured ] tilted plane alpha 0.35, mu 0.5: rest gap " << gap
            << " m, N = " << N << " N, creep speed " << creep << " m/s\n";
}

TEST(Friction, NodeMovingWithTheObstacleFeelsNoFriction) {
  // A node carried by a translating and spinning box (its material velocity at the node),
  // and a node only approaching the box along the normal: no tangential slip, F = 0.
  const PosedObstacle box(Box{Eigen::Vector3d(0.2, 0.02, 0.1)}, tilted_pose(),
                          Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d(1.0, 2.0, -0.5));
  const ContactBarrier B(Eigen::VectorXd::Constant(1, 2e-5), {box});
  const CoulombFriction F(B);
  const NodeState s = node_near(box, Eigen::Vector3d(0.05, 0.02, 0.03), Eigen::Vector3d::UnitY(),
                                0.4 * kDhat, Eigen::Vector3d::UnitX(), 0.0, 0.0);
  EXPECT_LE(F.force_N(s.x, s.v).norm(), 1e-15);
  const NodeState s2 = node_near(box, Eigen::Vector3d(0.05, 0.02, 0.03),
                                 Eigen::Vector3d::UnitY(), 0.4 * kDhat, Eigen::Vector3d::UnitX(),
                                 0.0, -0.05);
  EXPECT_LE(F.force_N(s2.x, s2.v).norm(), 1e-15);
  // Out of the barrier band: no normal force, no friction.
  const NodeState far = node_near(box, Eigen::Vector3d(0.05, 0.02, 0.03),
                                  Eigen::Vector3d::UnitY(), 2 * kDhat, Eigen::Vector3d::UnitX(),
                                  1.0, 0.0);
  EXPECT_EQ(F.force_N(far.x, far.v).norm(), 0.0);
}

TEST(Friction, ParametersFromFabricAndBadInput) {
  FabricModuli fm = test::seed_table1();
  fm.nu2 = fm.nu1 * fm.D2 / fm.D1;  // reciprocal, so the tensor is exact
  EXPECT_EQ(friction_parameters_for(Fabric(fm)).mu, kDefaultFrictionCoefficient);
  fm.friction = 0.42;
  EXPECT_EQ(friction_parameters_for(Fabric(fm)).mu, 0.42);
  const ContactBarrier B(Eigen::VectorXd::Constant(1, 1e-5), {PosedObstacle(Plane{}, Pose{})});
  try {
    CoulombFriction(B, {-0.1, 0.0});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 2u) << e.what();
  }
  const CoulombFriction F(B);
  Eigen::VectorXd x(3), v(2);
  x << 0, 0.5 * kT, 0;  // inside the offset: inadmissible
  EXPECT_THROW(F.force_N(x, Eigen::VectorXd::Zero(3)), SimulationError);
  EXPECT_THROW(F.force_N(x, v), InvalidInput);
}
