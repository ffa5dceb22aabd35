// ClothModel's Jacobians: the exact ones against finite differences of forces(), and the
// Newton approximation (JacobianKind::newton) against what it promises.
#include "fabricdrape/sim/cloth_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <limits>
#include <random>

#include "fabricdrape/collision/self_intersection.hpp"
#include "support/folded_sheet.hpp"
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

Eigen::VectorXd flat_x(const ClothModel& m) {
  const Eigen::MatrixX3d X = horizontal_sheet(m.mesh().pattern_uv_m(), 0.0);
  Eigen::VectorXd x(3 * X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  return x;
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
  // differs from the exact (Gauss-Newton) one in the bending blocks between different nodes
  // and in the membrane's form (its tensile-stress Hessian, add_newton_hessian, in place of
  // the PSD-projected one): node-diagonal blocks equal once the membrane's are swapped,
  // off-diagonal blocks those of the membrane's Newton form alone.
  const ClothModel m = cloth(6, 0.1);
  State s = contact_state(m, 7);
  s.v.setZero();
  const Eigen::Index n = s.x.size();
  Triplets Ke, Kn, C;
  m.jacobians(s.x, s.v, s.obstacles, Ke, C, JacobianKind::exact);
  m.jacobians(s.x, s.v, s.obstacles, Kn, C, JacobianKind::newton);
  const Eigen::MatrixXd E = dense(Ke, n), N = dense(Kn, n);
  Triplets Hm, Hmn;
  m.membrane().add_hessian(s.x, Hm, true);
  m.membrane().add_newton_hessian(s.x, Hmn);
  const Eigen::MatrixXd Mem = -dense(Hm, n), MemN = -dense(Hmn, n);
  double off_scale = 0.0, bending_off = 0.0;
  for (int a = 0; a < m.num_nodes(); ++a)
    for (int b = 0; b < m.num_nodes(); ++b) {
      const auto e = E.block<3, 3>(3 * a, 3 * b), nn = N.block<3, 3>(3 * a, 3 * b);
      if (a == b) {
        const Eigen::Matrix3d swapped = e - Mem.block<3, 3>(3 * a, 3 * b) + MemN.block<3, 3>(3 * a, 3 * b);
        EXPECT_LE((swapped - nn).norm(), 1e-12 * e.norm() + 1e-300) << "node " << a;
      } else {
        EXPECT_LE((nn - MemN.block<3, 3>(3 * a, 3 * b)).norm(), 1e-12 * (nn.norm() + 1e-30));
        off_scale = std::max(off_scale, e.norm());
        // what the exact K has beyond its membrane part: the bending couplings
        bending_off = std::max(bending_off, (e - Mem.block<3, 3>(3 * a, 3 * b)).norm());
      }
    }
  EXPECT_GT(bending_off, 0.0);  // the exact one really has bending couplings
  EXPECT_GT(off_scale, 0.0);
}

// ---- self-collision -----------------------------------------------------------------------

TEST(ClothModel, ExactJacobiansWithSelfContactMatchFiniteDifferences) {
  // A sheet folded onto itself with the layers inside the self-contact barrier's support:
  // K includes the self-contact pair Hessians (12 x 12 blocks between distant nodes).
  ClothModelOptions o;
  o.project_psd = false;
  o.self_contact_damping_1_s = kDefaultContactDamping_1_s;  // the pairs' dissipation on (C)
  o.self_friction_mu.reset();                               // the fabric's coefficient
  const ClothModel m(make_rectangle(0.08, 0.04, 5, 3), {Fabric(test::seed_table1())}, o);
  ASSERT_NE(m.self_contact(), nullptr);
  const double th = m.self_contact()->thickness_m(), dhat = m.self_contact()->dhat_m();
  Eigen::VectorXd x = test::folded_sheet(m.mesh(), th + 0.4 * dhat, 0.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 5e-5 * u(rng);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(x.size());
  ASSERT_TRUE(m.admissible(x, {}));
  std::vector<SelfContactPair> pairs;
  m.self_contact()->active_pairs(x, pairs);
  ASSERT_GT(pairs.size(), 10u);  // the test must exercise the term
  const Eigen::Index n = x.size();
  Triplets Kt, Ct;
  m.jacobians(x, v, {}, Kt, Ct, JacobianKind::exact);
  const Eigen::MatrixXd K = dense(Kt, n);
  Eigen::MatrixXd Kfd(n, n);
  const double h = 1e-9;
  Eigen::VectorXd Fp(n), Fm(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    m.forces(xp, v, {}, Fp);
    m.forces(xm, v, {}, Fm);
    Kfd.col(j) = (Fp - Fm) / (2 * h);
  }
  EXPECT_LE((K - Kfd).norm(), 1e-5 * Kfd.norm());
  // and the forces contain the barrier: without self-collision they differ by its gradient
  ClothModelOptions off = o;
  off.self_collision = false;
  const ClothModel m0(make_rectangle(0.08, 0.04, 5, 3), {Fabric(test::seed_table1())}, off);
  Eigen::VectorXd F(n), F0(n), g = Eigen::VectorXd::Zero(n);
  m.forces(x, v, {}, F);
  m0.forces(x, v, {}, F0);
  m.self_contact()->add_gradient(x, g);
  EXPECT_LE((F - F0 + g).norm(), 1e-12 * g.norm());
  EXPECT_GT(g.norm(), 0.0);
  // With the layers moving relative to each other, C includes the pairs' damping and
  // friction (self_contact_damping.hpp): dF/dv against central differences in v.
  Eigen::VectorXd w(n);
  for (Eigen::Index i = 0; i < n; ++i) w[i] = 0.05 * u(rng);
  m.jacobians(x, w, {}, Kt, Ct, JacobianKind::exact);
  const Eigen::MatrixXd C = dense(Ct, n);
  Eigen::MatrixXd Cfd(n, n);
  const double hv = 1e-7;
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd wp = w, wm = w;
    wp[j] += hv;
    wm[j] -= hv;
    m.forces(x, wp, {}, Fp);
    m.forces(x, wm, {}, Fm);
    Cfd.col(j) = (Fp - Fm) / (wp[j] - wm[j]);
  }
  EXPECT_LE((C - Cfd).norm(), 1e-6 * Cfd.norm());
  // and the pairs' dissipation is in the forces: it differs from the model without it
  ClothModelOptions nodamp = o;
  nodamp.self_contact_damping_1_s = 0.0;
  nodamp.self_friction_mu = 0.0;
  const ClothModel m1(make_rectangle(0.08, 0.04, 5, 3), {Fabric(test::seed_table1())}, nodamp);
  Eigen::VectorXd Fw(n), Fw1(n);
  m.forces(x, w, {}, Fw);
  m1.forces(x, w, {}, Fw1);
  EXPECT_GT((Fw - Fw1).norm(), 1e-3 * g.norm());
  EXPECT_LT((Fw - Fw1).dot(w), 0.0);  // dissipative
}

TEST(ClothModel, TunnellingStepIsRefusedByCcdThoughBothEndsAreAdmissible) {
  const ClothModel m(make_rectangle(0.16, 0.08, 9, 5), {Fabric(test::seed_table1())});
  const double sep = 0.01;
  const Eigen::VectorXd x0 = test::folded_sheet(m.mesh(), sep, 0.0);
  // The upper half, except its column next to the fold, moved 2 sep down: through the lower
  // half, 1 cm below it (the crossing triangles share no node with the ones they cross, so
  // the exact intersection test sees them).
  // They are also shifted 6 mm sideways, so that no crossing edge runs exactly through an
  // edge of the lower half (the mirrored grid lines coincide).
  Eigen::VectorXd x1 = x0;
  const Eigen::MatrixX2d& uv = m.mesh().pattern_uv_m();
  const double next_to_fold_u = 0.5 * (uv.col(0).minCoeff() + uv.col(0).maxCoeff()) + 0.02;
  for (Eigen::Index i = 0; i < m.num_nodes(); ++i)
    if (uv(i, 0) > next_to_fold_u + 1e-9) {
      x1[3 * i + 1] -= 2 * sep;
      x1[3 * i + 2] += 0.006;
    }
  ASSERT_TRUE(m.admissible(x0, {}));
  EXPECT_TRUE(m.admissible(x1, {}));  // every pair gap > 0 at the end state ...
  EXPECT_GT(count_self_intersections(m.mesh(), x1), 0);  // ... yet it crosses itself
  EXPECT_FALSE(m.path_admissible(x0, x1, {}));
  // The refusal names the cloth pair that stops the step, and the fraction where.
  const std::string why = m.path_refusal(x0, x1, {}, {});
  EXPECT_NE(why.find("cloth "), std::string::npos) << why;
  EXPECT_NE(why.find(" of the step"), std::string::npos) << why;
  // A 2 mm step down (gap 9 -> 7 mm) is fine; the same steps with self-collision off pass.
  Eigen::VectorXd x2 = x0;
  for (Eigen::Index i = 0; i < m.num_nodes(); ++i)
    if (test::in_upper_half(m.mesh(), i)) x2[3 * i + 1] -= 0.002;
  EXPECT_TRUE(m.path_admissible(x0, x2, {}));
  EXPECT_EQ(m.path_refusal(x0, x2, {}, {}), "");
  ClothModelOptions off;
  off.self_collision = false;
  const ClothModel m0(make_rectangle(0.16, 0.08, 9, 5), {Fabric(test::seed_table1())}, off);
  EXPECT_TRUE(m0.path_admissible(x0, x1, {}));
}

TEST(ClothModel, TunnellingThroughAThinObstacleIsRefusedByCcd) {
  const ClothModel m(make_rectangle(0.04, 0.04, 3, 3), {Fabric(test::seed_table1())});
  const std::vector<PosedObstacle> plate{PosedObstacle(Box{Eigen::Vector3d(1, 0.001, 1)}, Pose{})};
  Eigen::VectorXd x0(3 * 9), x1(3 * 9);
  for (int i = 0; i < 9; ++i) {
    x0.segment<3>(3 * i) << 0.02 * (i % 3), 0.01, 0.02 * (i / 3);
    x1.segment<3>(3 * i) << 0.02 * (i % 3), -0.01, 0.02 * (i / 3);
  }
  ASSERT_TRUE(m.admissible(x0, plate));
  ASSERT_TRUE(m.admissible(x1, plate));
  EXPECT_FALSE(m.path_admissible(x0, x1, plate));
  const std::string why = m.path_refusal(x0, x1, plate, plate);
  EXPECT_NE(why.find("the path of node 0 enters obstacle 0 (box)"), std::string::npos) << why;
}

TEST(ClothModel, SelfCollisionRefusesRestMeshFinerThanTheContactReach) {
  try {  // 1 mm spacing: altitude 0.7 mm < thickness + dhat = 2 mm
    ClothModel(make_rectangle(0.01, 0.01, 11, 11), {Fabric(test::seed_table1())});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("self_collision"), std::string::npos) << e.what();
  }
  ClothModelOptions off;
  off.self_collision = false;
  EXPECT_NO_THROW(ClothModel(make_rectangle(0.01, 0.01, 11, 11), {Fabric(test::seed_table1())}, off));
}

TEST(ClothModel, RefusesANegativeOrNonFiniteFrictionSecantSpeed) {
  for (double bad : {-0.01, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    ClothModelOptions o;
    o.friction_secant_speed_m_s = bad;
    try {
      ClothModel(make_rectangle(0.04, 0.04, 3, 3), {Fabric(test::seed_table1())}, o);
      FAIL() << "expected InvalidInput for " << bad;
    } catch (const InvalidInput& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("friction_secant_speed_m_s"), std::string::npos) << what;
      EXPECT_NE(what.find(">= 0"), std::string::npos) << what;
    }
  }
}

TEST(ClothModel, EvaluationsWithAHelperThreadAreBitIdenticalToSerial) {
  // Bending on the helper lane, the rest on the caller: forces, both Jacobian forms and the
  // energies must not depend on whether the helper exists (same values bit for bit, same
  // triplet order), on a crumpled contact state with self-collision on.
  const ClothModel m = cloth(9, 0.3);
  const State s = contact_state(m, 7);
  ASSERT_TRUE(m.admissible(s.x, s.obstacles));
  TaskPair lanes(2);
  const Eigen::Index n = s.x.size();
  Eigen::VectorXd F1(n), F2(n), fc1, fc2;
  m.forces(s.x, s.v, s.obstacles, F1, &fc1);
  m.forces(s.x, s.v, s.obstacles, F2, &fc2, nullptr, &lanes);
  EXPECT_EQ(F1, F2);
  EXPECT_EQ(fc1, fc2);
  EXPECT_GT(fc1.norm(), 0.0);  // the state is in contact
  for (JacobianKind kind : {JacobianKind::exact, JacobianKind::newton, JacobianKind::newton_without_membrane}) {
    Triplets K1, C1, K2, C2;
    m.jacobians(s.x, s.v, s.obstacles, K1, C1, kind);
    m.jacobians(s.x, s.v, s.obstacles, K2, C2, kind, nullptr, &lanes);
    ASSERT_EQ(K1.size(), K2.size());
    ASSERT_EQ(C1.size(), C2.size());
    for (size_t i = 0; i < K1.size(); ++i) {
      ASSERT_EQ(K1[i].row(), K2[i].row());
      ASSERT_EQ(K1[i].col(), K2[i].col());
      ASSERT_EQ(K1[i].value(), K2[i].value()) << i;
    }
    for (size_t i = 0; i < C1.size(); ++i) ASSERT_EQ(C1[i].value(), C2[i].value()) << i;
  }
  const ClothEnergies e1 = m.energies(s.x, s.obstacles), e2 = m.energies(s.x, s.obstacles, nullptr, &lanes);
  EXPECT_EQ(e1.bending_J, e2.bending_J);
  EXPECT_EQ(e1.total_J(), e2.total_J());
  EXPECT_GT(e1.bending_J, 0.0);  // the crumpled state exercises the helper's term
}

TEST(ClothModel, AnErrorOnTheHelperThreadReachesTheCaller) {
  // A collapsed hinge (two nodes at one point) makes bending throw on the helper lane; the
  // caller sees the same SimulationError as without lanes, and the lanes stay usable.
  const ClothModel m = cloth(5, 0.1);
  Eigen::VectorXd x = flat_x(m);
  x.segment<3>(3 * 6) = x.segment<3>(3 * 7);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(x.size());
  TaskPair lanes(2);
  Eigen::VectorXd F(x.size());
  std::string serial, parallel;
  try {
    m.forces(x, v, {}, F);
  } catch (const SimulationError& e) {
    serial = e.what();
  }
  try {
    m.forces(x, v, {}, F, nullptr, nullptr, &lanes);
  } catch (const SimulationError& e) {
    parallel = e.what();
  }
  EXPECT_FALSE(serial.empty());
  EXPECT_EQ(serial, parallel);
  const Eigen::VectorXd x0 = flat_x(m);
  Eigen::VectorXd F1(x.size()), F2(x.size());
  m.forces(x0, v, {}, F1);
  m.forces(x0, v, {}, F2, nullptr, nullptr, &lanes);
  EXPECT_EQ(F1, F2);
}

TEST(ClothModel, PerObstacleContactForcesFromSharedContactsEqualSeparateEvaluations) {
  // A crumpled state on a sphere with a floor just under its lowest nodes: every obstacle's
  // force from the shared node contacts (what the reactions use) equals contact_forces()
  // against that obstacle alone, bit for bit, and the forces that hand out those parts
  // equal those that do not, and hand out exactly these parts.
  const ClothModel m = cloth(9, 0.3);
  State s = contact_state(m, 9);
  double y_min = 1e9;
  for (Eigen::Index i = 0; i < s.x.size() / 3; ++i) y_min = std::min(y_min, s.x[3 * i + 1]);
  Pose floor;
  floor.p_WS = Eigen::Vector3d(0, y_min - m.contact_parameters().thickness_m -
                                      0.5 * m.contact_parameters().dhat_m, 0);
  s.obstacles.emplace_back(Plane{}, floor);
  ASSERT_TRUE(m.admissible(s.x, s.obstacles));
  std::vector<NodeContact> cs;
  m.barrier(s.obstacles).contacts(s.x, cs);
  int on[2] = {0, 0};
  for (const NodeContact& c : cs) ++on[c.obstacle];
  ASSERT_GT(on[0], 10);
  ASSERT_GT(on[1], 0);  // the floor takes part
  const std::vector<Eigen::VectorXd> by = m.contact_forces_by_obstacle(s.x, s.v, s.obstacles, cs);
  ASSERT_EQ(by.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd alone;
    m.contact_forces(s.x, s.v, {s.obstacles[k]}, alone);
    EXPECT_EQ(by[k], alone) << "obstacle " << k;
    EXPECT_GT(alone.norm(), 0.0);
  }
  const Eigen::Index n = s.x.size();
  Eigen::VectorXd F1(n), F2(n);
  m.forces(s.x, s.v, s.obstacles, F1);
  std::vector<Eigen::VectorXd> parts;
  m.forces(s.x, s.v, s.obstacles, F2, nullptr, nullptr, nullptr, &parts);
  EXPECT_EQ(F1, F2);
  ASSERT_EQ(parts.size(), 2u);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(parts[k], by[k]) << "obstacle " << k;
}
