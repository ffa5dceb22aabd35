// Contact damping: FD of both Jacobians, normal-only action and dissipation.
#include "fabricdrape/contact/contact_damping.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCore>

using namespace fabricdrape;

namespace {
Eigen::MatrixXd dense(const Triplets& t, int n) {
  Eigen::SparseMatrix<double> S(n, n);
  S.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(S);
}
}  // namespace

TEST(ContactDamping, JacobiansMatchFiniteDifferencesOnMovingShapes) {
  Pose pose;
  pose.R_WS = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.p_WS = Eigen::Vector3d(0.1, -0.2, 0.05);
  const std::vector<ShapeGeometry> shapes = {Sphere{0.2}, Box{Eigen::Vector3d(0.2, 0.1, 0.3)},
                                             Cylinder{0.25, 0.05}, Plane{}};
  std::srand(3);
  for (const ShapeGeometry& g : shapes) {
    PosedObstacle ob(g, pose, Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d(0.5, 1.0, -2.0));
    ContactParameters cp;
    const int nodes = 6;
    Eigen::VectorXd x(3 * nodes), v = Eigen::VectorXd::Random(3 * nodes);
    for (int i = 0; i < nodes; ++i) {  // place each node at a gap in (0.1, 0.9) dhat
      Eigen::Vector3d p = pose.p_WS + 0.6 * Eigen::Vector3d::Random();
      for (int it = 0; it < 50; ++it) {
        const SdfSample s = ob.evaluate_world(p);
        const double target = cp.thickness_m + cp.dhat_m * (0.1 + 0.8 * (i + 0.5) / nodes);
        p -= (s.phi_m - target) * s.normal;
      }
      x.segment<3>(3 * i) = p;
    }
    const ContactBarrier b(Eigen::VectorXd::Constant(nodes, 0.01), {ob}, cp);
    const ContactDamping d(b, 2e4);
    Triplets jx, jv;
    d.add_jacobian_x(x, v, jx);
    d.add_jacobian_v(x, jv);
    const Eigen::MatrixXd Jx = dense(jx, 3 * nodes), Jv = dense(jv, 3 * nodes);
    auto force = [&](const Eigen::VectorXd& xx, const Eigen::VectorXd& vv) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * nodes);
      d.add_force(xx, vv, f);
      return f;
    };
    const double h = 1e-8;
    for (int j = 0; j < 3 * nodes; ++j) {
      Eigen::VectorXd xp = x, xm = x, vp = v, vm = v;
      xp(j) += h;
      xm(j) -= h;
      vp(j) += 1e-4;
      vm(j) -= 1e-4;
      const Eigen::VectorXd cx = (force(xp, v) - force(xm, v)) / (2 * h);
      const Eigen::VectorXd cv = (force(x, vp) - force(x, vm)) / 2e-4;
      EXPECT_LT((cx - Jx.col(j)).norm(), 1e-5 * (Jx.norm() + 1e-12)) << j;
      EXPECT_LT((cv - Jv.col(j)).norm(), 1e-9 * (Jv.norm() + 1e-12)) << j;
    }
    // Normal only, dissipative for the relative velocity.
    const Eigen::VectorXd f = force(x, v);
    for (int i = 0; i < nodes; ++i) {
      const SdfSample s = ob.evaluate_world(x.segment<3>(3 * i));
      const Eigen::Vector3d fi = f.segment<3>(3 * i);
      EXPECT_LT((fi - fi.dot(s.normal) * s.normal).norm(), 1e-12 * (1 + fi.norm()));
      const Eigen::Vector3d u = v.segment<3>(3 * i) - ob.velocity_at(x.segment<3>(3 * i));
      EXPECT_LE(fi.dot(u), 1e-15);
    }
  }
}

TEST(ContactDamping, NothingBeyondTheBarrierSupportAndBadInput) {
  const ContactBarrier b(Eigen::VectorXd::Constant(1, 0.01), {PosedObstacle(Plane{}, Pose{})});
  const ContactDamping d(b);
  Eigen::VectorXd x(3), v(3), f = Eigen::VectorXd::Zero(3);
  x << 0, 0.01, 0;  // 1 cm above the floor: beyond dhat + offset
  v << 0, -1, 0;
  d.add_force(x, v, f);
  EXPECT_EQ(f.norm(), 0.0);
  EXPECT_THROW(ContactDamping(b, -1.0), InvalidInput);
}
