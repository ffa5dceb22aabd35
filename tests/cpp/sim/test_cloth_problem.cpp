// ClothProblem: a trial state at which the model cannot be evaluated is refused (the
// integrator retries smaller) with its reason kept for the failure message.
#include "fabricdrape/sim/cloth_problem.hpp"

#include <gtest/gtest.h>

#include <string>

#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

struct Fixture {
  std::shared_ptr<ClothModel> model;
  std::unique_ptr<Scene> scene;
  std::unique_ptr<ClothProblem> problem;
  Eigen::VectorXd x0;

  explicit Fixture(bool self_collision = false) {
    ClothModelOptions o;
    o.self_collision = self_collision;
    model = std::make_shared<ClothModel>(make_rectangle(0.2, 0.2, 4, 4),
                                         std::vector<Fabric>{Fabric(test::seed_table1())}, o);
    const Eigen::MatrixX3d X = horizontal_sheet(model->mesh().pattern_uv_m(), 0.15);
    x0.resize(3 * X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) x0.segment<3>(3 * i) = X.row(i).transpose();
    scene = std::make_unique<Scene>(model, x0);
    scene->add_fixed_obstacle(Sphere{0.1}, Pose{});
    problem = std::make_unique<ClothProblem>(*scene, scene->initial_state());
  }
};

}  // namespace

TEST(ClothProblem, CollapsedTriangleIsARefusalWithItsReason) {
  Fixture f;
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(f.x0.size());
  Eigen::VectorXd F(f.x0.size());
  ASSERT_EQ(f.problem->forces(0.0, f.x0, v, F), ForceStatus::ok);
  EXPECT_TRUE(f.problem->last_refusal().empty());
  // Node 5 onto node 0 collapses the triangles between them (zero area): the bending angle
  // is undefined there, which the model reports with a SimulationError.
  Eigen::VectorXd x = f.x0;
  x.segment<3>(3 * 5) = x.segment<3>(0);
  const long before = f.problem->inadmissible_states();
  EXPECT_EQ(f.problem->forces(0.0, x, v, F), ForceStatus::inadmissible);
  EXPECT_NE(f.problem->last_refusal().find("collapsed"), std::string::npos)
      << f.problem->last_refusal();
  Eigen::SparseMatrix<double> K, C;
  EXPECT_EQ(f.problem->force_jacobians(0.0, x, v, K, C), ForceStatus::inadmissible);
  EXPECT_EQ(f.problem->inadmissible_states(), before + 2);
  // The admissible state still evaluates afterwards (the work State recovered).
  EXPECT_EQ(f.problem->forces(0.0, f.x0, v, F), ForceStatus::ok);
}

TEST(ClothProblem, PenetratingStateIsARefusalWithItsReason) {
  Fixture f;
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(f.x0.size());
  Eigen::VectorXd x = f.x0;
  x.segment<3>(0) = Eigen::Vector3d(0.0, 0.05, 0.0);  // node 0 inside the sphere
  EXPECT_FALSE(f.problem->admissible(0.0, x, v));
  EXPECT_NE(f.problem->last_refusal().find("contact offset"), std::string::npos)
      << f.problem->last_refusal();
}

// forces() and force_jacobians() leave the self-contact pairs to the evaluation itself
// (one narrow phase, cloth_problem.cpp): a state with a cloth pair at a gap <= 0 must still
// be refused by both, naming the pair, and by admissible().
TEST(ClothProblem, SelfIntersectingStateIsARefusalInEveryEvaluation) {
  Fixture f(true);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(f.x0.size());
  Eigen::VectorXd F(f.x0.size());
  ASSERT_EQ(f.problem->forces(0.0, f.x0, v, F), ForceStatus::ok);
  // The far corner (node 15) onto the centroid of the first triangle (far from it, not
  // adjacent): point-triangle distance 0 < thickness, so the pair's gap is negative.
  const Eigen::Vector3i t = f.model->mesh().triangles().row(0).transpose();
  ASSERT_TRUE(t(0) != 15 && t(1) != 15 && t(2) != 15);
  Eigen::VectorXd x = f.x0;
  x.segment<3>(3 * 15) =
      (f.x0.segment<3>(3 * t(0)) + f.x0.segment<3>(3 * t(1)) + f.x0.segment<3>(3 * t(2))) / 3.0;
  const long before = f.problem->inadmissible_states();
  EXPECT_EQ(f.problem->forces(0.0, x, v, F), ForceStatus::inadmissible);
  EXPECT_NE(f.problem->last_refusal().find("SelfContactBarrier"), std::string::npos)
      << f.problem->last_refusal();
  Eigen::SparseMatrix<double> K, C;
  EXPECT_EQ(f.problem->force_jacobians(0.0, x, v, K, C), ForceStatus::inadmissible);
  EXPECT_NE(f.problem->last_refusal().find("SelfContactBarrier"), std::string::npos)
      << f.problem->last_refusal();
  EXPECT_FALSE(f.problem->admissible(0.0, x, v));
  EXPECT_EQ(f.problem->inadmissible_states(), before + 3);
  EXPECT_EQ(f.problem->forces(0.0, f.x0, v, F), ForceStatus::ok);
}
