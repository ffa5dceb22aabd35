// ClothProblem: a trial state at which the model cannot be evaluated is refused (the
// integrator retries smaller) with its reason kept for the failure message.
#include "fabricdrape/sim/cloth_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

struct Fixture {
  std::shared_ptr<ClothModel> model;
  std::unique_ptr<Scene> scene;
  std::unique_ptr<ClothProblem> problem;
  Eigen::VectorXd x0;

  explicit Fixture(bool self_collision = false, double energy_growth_limit = 0.0,
                   const Eigen::Vector3d& sphere_velocity_m_s = Eigen::Vector3d::Zero()) {
    ClothModelOptions o;
    o.self_collision = self_collision;
    model = std::make_shared<ClothModel>(make_rectangle(0.2, 0.2, 4, 4),
                                         std::vector<Fabric>{Fabric(test::seed_table1())}, o);
    const Eigen::MatrixX3d X = horizontal_sheet(model->mesh().pattern_uv_m(), 0.15);
    x0.resize(3 * X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) x0.segment<3>(3 * i) = X.row(i).transpose();
    scene = std::make_unique<Scene>(model, x0);
    if (sphere_velocity_m_s.isZero())
      scene->add_fixed_obstacle(Sphere{0.1}, Pose{});
    else
      scene->add_moving_obstacle(Sphere{0.1}, Pose{}, sphere_velocity_m_s);
    problem = std::make_unique<ClothProblem>(*scene, scene->initial_state(), energy_growth_limit);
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

// The energy guard against free fall (the reference): the flat sheet at rest 5 cm above the
// sphere (no contact; membrane, bending and kinetic energy 0) dropped rigidly by d = 1 cm.
// At the free-fall speed sqrt(2 g d) the total energy is unchanged; the guard allows a growth
// of limit x S with S = M g kEnergyGuardFloorHeight_m here, and is tested at half and twice
// that allowance.
TEST(ClothProblem, EnergyGuardRefusesAStepThatAddsEnergyAgainstFreeFall) {
  const double limit = 1e-2, d = 0.01;
  Fixture f(false, limit);
  const double g = kStandardGravity_m_s2;
  const double allowed_J_per_kg = limit * g * kEnergyGuardFloorHeight_m;  // / M
  Eigen::VectorXd x = f.x0;
  for (Eigen::Index i = 0; i < x.size() / 3; ++i) x(3 * i + 1) -= d;
  auto falling = [&](double kinetic_J_per_kg) {  // uniform downward velocity
    Eigen::VectorXd v = Eigen::VectorXd::Zero(x.size());
    for (Eigen::Index i = 0; i < v.size() / 3; ++i) v(3 * i + 1) = -std::sqrt(2 * kinetic_J_per_kg);
    return v;
  };
  EXPECT_TRUE(f.problem->admissible(0.001, x, falling(g * d))) << f.problem->last_refusal();
  EXPECT_TRUE(f.problem->admissible(0.001, x, falling(g * d + 0.5 * allowed_J_per_kg)))
      << f.problem->last_refusal();
  EXPECT_EQ(f.problem->energy_refusals(), 0);
  EXPECT_FALSE(f.problem->admissible(0.001, x, falling(g * d + 2.0 * allowed_J_per_kg)));
  EXPECT_NE(f.problem->last_refusal().find("energy guard"), std::string::npos)
      << f.problem->last_refusal();
  EXPECT_EQ(f.problem->energy_refusals(), 1);
  // Off (limit 0), the same state passes.
  Fixture off(false, 0.0);
  EXPECT_TRUE(off.problem->admissible(0.001, x, falling(g * d + 2.0 * allowed_J_per_kg)));
}

// A moving obstacle does work on the cloth: the guard stands aside.
TEST(ClothProblem, EnergyGuardIsOffWhileAnObstacleMoves) {
  Fixture f(false, 1e-2, Eigen::Vector3d(0.0, -0.1, 0.0));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(f.x0.size());
  for (Eigen::Index i = 0; i < v.size() / 3; ++i) v(3 * i) = 1.0;  // 0.5 J/kg, no fall
  EXPECT_TRUE(f.problem->admissible(0.001, f.x0, v)) << f.problem->last_refusal();
  EXPECT_EQ(f.problem->energy_refusals(), 0);
}

TEST(ClothProblem, EnergyGuardLimitIsValidated) {
  for (double bad : {-1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      Fixture f(false, bad);
      ADD_FAILURE() << "accepted energy_growth_limit " << bad;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("energy_growth_limit"), std::string::npos) << e.what();
    }
  }
}
