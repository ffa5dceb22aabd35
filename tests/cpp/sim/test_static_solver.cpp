// Tests of the static equilibrium solver: a nonlinear problem with a known minimiser (with
// an external force and prescribed dofs), an affine membrane patch, a strip under gravity
// with load stepping (reactions balance the weight), failure reporting and input checks.
#include "fabricdrape/sim/static_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;

namespace {

// E = sum_i k_i [ (x_i - a_i)^4 / 4 + (x_i - a_i)^2 / 2 ] + c (x_0 - x_1)^2 / 2: nonlinear,
// convex, with an exact Hessian.
class QuarticTerm : public EnergyTerm {
 public:
  QuarticTerm(Eigen::VectorXd a, Eigen::VectorXd k, double c) : a_(a), k_(k), c_(c) {}
  std::string name() const override { return "quartic"; }
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override {
    const Eigen::ArrayXd d = (x - a_).array();
    return (k_.array() * (d.pow(4) / 4 + d.square() / 2)).sum() +
           0.5 * c_ * std::pow(x(0) - x(1), 2);
  }
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> g) const override {
    const Eigen::ArrayXd d = (x - a_).array();
    g.array() += k_.array() * (d.cube() + d);
    g(0) += c_ * (x(0) - x(1));
    g(1) -= c_ * (x(0) - x(1));
  }
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& h,
                   bool) const override {
    const Eigen::ArrayXd d = (x - a_).array();
    for (int i = 0; i < x.size(); ++i) h.emplace_back(i, i, k_(i) * (3 * d(i) * d(i) + 1));
    h.emplace_back(0, 0, c_);
    h.emplace_back(1, 1, c_);
    h.emplace_back(0, 1, -c_);
    h.emplace_back(1, 0, -c_);
  }

 private:
  Eigen::VectorXd a_, k_;
  double c_;
};

}  // namespace

TEST(StaticSolver, FindsKnownMinimiserOfNonlinearProblem) {
  // Six dofs (two "nodes"); dofs 0, 1 coupled by c. Choose the answer d_i = x_i - a_i for
  // the dofs 2..5 and the force that makes it an equilibrium: f_i = k_i (d^3 + d). Dof 5
  // is prescribed at a_5 + 0.7; dofs 0, 1 have no force: their minimiser is x = a.
  Eigen::VectorXd a(6), k(6);
  a << 0.1, 0.1, 0.3, 1.0, -1.0, 2.0;
  k << 1.0, 2.0, 3.0, 0.5, 10.0, 1.0;
  const QuarticTerm E(a, k, 5.0);
  const Eigen::Vector3d d(1.5, -2.0, 0.25);  // large: far into the quartic regime
  StaticProblem p;
  p.internal = {&E};
  p.external_force_N = Eigen::VectorXd::Zero(6);
  for (int i = 0; i < 3; ++i) p.external_force_N(2 + i) = k(2 + i) * (std::pow(d(i), 3) + d(i));
  p.prescribed_dofs = {5};
  p.prescribed_values_m = Eigen::VectorXd::Constant(1, a(5) + 0.7);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  const StaticResult r = solve_static(p, x0);
  ASSERT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 2);
  EXPECT_NEAR(r.x(0), a(0), 1e-9);
  EXPECT_NEAR(r.x(1), a(1), 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.x(2 + i), a(2 + i) + d(i), 1e-9) << i;
  EXPECT_NEAR(r.x(5), a(5) + 0.7, 0.0);
  // Reaction on the prescribed dof: k (d^3 + d) - f_5 (f_5 = 0).
  EXPECT_NEAR(r.reaction_N(0), k(5) * (std::pow(0.7, 3) + 0.7), 1e-12);
  EXPECT_LE(r.residual, 1e-9);
}

TEST(StaticSolver, AffineBoundaryGivesAffineMembraneState) {
  // A patch whose boundary is moved by an affine map: for linear triangles and a homogeneous
  // material the interior's equilibrium is that affine map (a known minimiser).
  const Fabric f = labtest::reciprocal_cotton1();
  const Specimen sp(f, 0.05, 0.04, 9, 7, 0.4);
  Eigen::Matrix3d F;
  F << 1.02, 0.01, 0.0, 0.0, 1.0, 0.0, -0.005, 0.0, 0.99;
  const Eigen::VectorXd& X = sp.rest_positions_m();
  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  Eigen::VectorXd expected = X;
  for (int v = 0; v < sp.mesh().num_nodes(); ++v)
    expected.segment<3>(3 * v) = F * X.segment<3>(3 * v);
  std::vector<double> vals;
  for (int v = 0; v < sp.mesh().num_nodes(); ++v) {
    const bool boundary = sp.mesh().boundary_node()[v];
    for (int c = 0; c < 3; ++c)
      if (boundary || c == 1) {
        p.prescribed_dofs.push_back(3 * v + c);
        vals.push_back(expected(3 * v + c));
      }
  }
  p.prescribed_values_m = Eigen::Map<Eigen::VectorXd>(vals.data(), vals.size());
  StaticSolverOptions o;
  o.load_steps = 3;  // ramps the prescribed displacement from the rest state
  const StaticResult r = solve_static(p, X, o);
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.load_steps, 3);
  EXPECT_LT((r.x - expected).lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(StaticSolver, StripUnderGravityConvergesAndReactionsCarryTheWeight) {
  const Fabric f = labtest::reciprocal_cotton1();
  const Specimen sp(f, 0.12, 0.02, 31, 4, 0.0);  // w = rho g L^3 / H1 ~ 40: large sag
  const GravityEnergy g(sp.mesh().lumped_masses_kg({f.moduli().rho}));
  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.loads = {&g};
  const Eigen::VectorXd& X = sp.rest_positions_m();
  for (int j = 0; j < sp.ny(); ++j)
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 3; ++c) {
        p.prescribed_dofs.push_back(3 * sp.node(i, j) + c);
      }
  p.prescribed_values_m.resize(p.prescribed_dofs.size());
  for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k)
    p.prescribed_values_m(k) = X(p.prescribed_dofs[k]);
  StaticSolverOptions o;
  o.load_steps = 8;
  const StaticResult r = solve_static(p, X, o);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.residual, 1e-7);  // tolerance 1e-9 or the rounding floor (see the .hpp)
  // Tip well below the clamp, the strip nearly inextensible.
  const double tip_y = r.x(3 * sp.node(sp.nx() - 1, 0) + 1);
  EXPECT_LT(tip_y, -0.05);
  // Vertical support forces sum to the weight (global balance), to the tolerance.
  double ry = 0.0;
  for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k)
    if (p.prescribed_dofs[k] % 3 == 1) ry += r.reaction_N(k);
  const double weight = g.total_mass_kg() * kStandardGravity_m_s2;
  // reaction_N is the force of the supports on the cloth: upwards, equal to the weight.
  EXPECT_NEAR(ry, weight, 1e-6 * weight);
}

TEST(StaticSolver, ReportsNonConvergence) {
  const Fabric f = labtest::reciprocal_cotton1();
  const Specimen sp(f, 0.12, 0.02, 31, 4, 0.0);
  const GravityEnergy g(sp.mesh().lumped_masses_kg({f.moduli().rho}));
  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.loads = {&g};
  const Eigen::VectorXd& X = sp.rest_positions_m();
  for (int j = 0; j < sp.ny(); ++j)
    for (int c = 0; c < 3; ++c) p.prescribed_dofs.push_back(3 * sp.node(0, j) + c);
  p.prescribed_values_m.resize(p.prescribed_dofs.size());
  for (std::size_t k = 0; k < p.prescribed_dofs.size(); ++k)
    p.prescribed_values_m(k) = X(p.prescribed_dofs[k]);
  StaticSolverOptions o;
  o.max_iterations = 1;
  try {
    solve_static(p, X, o);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("load step 1"), std::string::npos) << e.what();
  }
  o.throw_on_failure = false;
  const StaticResult r = solve_static(p, X, o);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.residual, o.relative_tolerance);
  EXPECT_EQ(r.iterations, 1);
}

TEST(StaticSolver, RefusesBadInputsListingEachOne) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(6), k = Eigen::VectorXd::Ones(6);
  const QuarticTerm E(a, k, 1.0);
  StaticProblem p;
  p.internal = {&E};
  p.external_force_N = Eigen::VectorXd::Zero(5);
  p.prescribed_dofs = {1, 1, 9};
  p.prescribed_values_m = Eigen::VectorXd::Zero(2);
  StaticSolverOptions o;
  o.load_steps = 0;
  o.relative_tolerance = -1;
  try {
    solve_static(p, Eigen::VectorXd::Zero(6), o);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    std::vector<std::string> fields;
    for (const auto& v : e.violations()) fields.push_back(v.field);
    for (const char* want : {"external_force_N", "prescribed_values_m", "prescribed_dofs[1]",
                             "prescribed_dofs[2]", "load_steps", "relative_tolerance"})
      EXPECT_NE(std::find(fields.begin(), fields.end(), want), fields.end()) << want;
  }
}
