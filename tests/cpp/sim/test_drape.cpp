// Integration tests of a drape: a small cloth falls on a sphere through Simbody + CVODE.
#include "fabricdrape/sim/drape.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "fabricdrape/common/error.hpp"
#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

Fabric cotton_rayon() { return Fabric(test::seed_table1()); }

std::shared_ptr<ClothModel> small_cloth(int n, double size) {
  return std::make_shared<ClothModel>(make_rectangle(size, size, n, n), std::vector<Fabric>{cotton_rayon()});
}

Eigen::VectorXd flat(const ClothModel& model, double height) {
  const Eigen::MatrixX3d X = horizontal_sheet(model.mesh().pattern_uv_m(), height);
  Eigen::VectorXd x(3 * X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  return x;
}

Pose at(double x, double y, double z) {
  Pose p;
  p.p_WS = Eigen::Vector3d(x, y, z);
  return p;
}

}  // namespace

TEST(Drape, ClothComesToRestOnSphereAndSphereCarriesItsWeight) {
  auto model = small_cloth(13, 0.3);
  const double R = 0.1;
  Scene scene(model, flat(*model, R + 0.02));
  scene.add_fixed_obstacle(Sphere{R}, at(0, 0, 0));
  Drape drape(scene);
  double worst_penetration = 0;
  const ContactBarrier barrier = model->barrier({PosedObstacle(Sphere{R}, at(0, 0, 0))});
  // Drape to rest: the hanging flaps sway with little damping (alpha = 0.5 1/s), so allow
  // up to 8 s of simulated time.
  for (int k = 1; k <= 160 && !(drape.time_s() >= 1.0 && drape.at_rest()); ++k) {
    drape.advance_to(0.05 * k);
    worst_penetration = std::max(worst_penetration, barrier.max_penetration_m(drape.x()));
    EXPECT_TRUE(barrier.admissible(drape.x())) << "t = " << drape.time_s();
  }
  std::printf("at rest after %.2f s simulated\n", drape.time_s());
  EXPECT_EQ(worst_penetration, 0.0);
  const double weight = model->masses_kg().sum() * kStandardGravity_m_s2;
  // The 0.3 m cloth on a 0.1 m sphere hangs clear of everything else: at rest the sphere
  // carries exactly its weight (the reaction is computed from the contact forces alone).
  SimTK::State s = scene.initial_state();
  s.setTime(drape.time_s());
  scene.cloth().set_state(s, drape.x(), drape.v());
  scene.system().realize(s, SimTK::Stage::Velocity);
  const SimTK::SpatialVec r = scene.cloth().obstacle_reactions(s)[0];
  std::printf("rest check: rms speed %.3g m/s, max |F|/(m g) %.3g, reaction (%.4g, %.4g, %.4g) N, weight %.4g N\n",
              drape.rms_speed_m_s(), drape.max_relative_force(), r[1][0], r[1][1], r[1][2], weight);
  EXPECT_TRUE(drape.at_rest()) << drape.rms_speed_m_s() << " " << drape.max_relative_force();
  EXPECT_NEAR(-r[1][1], weight, 0.02 * weight);  // the sphere is pushed down by the weight
  EXPECT_NEAR(r[1][0], 0.0, 0.02 * weight);
  const IntegratorStats st = drape.stats();
  std::printf("stats: %ld steps, %ld rhs, %ld jac, %ld fact, %ld inadmissible\n", st.steps,
              st.rhs_evals, st.jacobian_evals, st.factorizations, drape.inadmissible_states());
}

TEST(Drape, IntersectingStartIsRefusedBeforeAnyTimeIsSpent) {
  auto model = small_cloth(5, 0.3);
  Scene scene(model, flat(*model, 0.05));
  scene.add_fixed_obstacle(Sphere{0.1}, at(0, 0, 0));
  try {
    Drape drape(scene);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("intersects"), std::string::npos) << w;
    EXPECT_NE(w.find("sphere"), std::string::npos) << w;
  }
}

TEST(Drape, MovingFloorLiftsTheCloth) {
  // A floor rising at 0.2 m/s under a cloth resting 1 cm above it: after 0.5 s the cloth
  // rides on it, 0.1 m higher, never inside it.
  auto model = small_cloth(5, 0.2);
  Scene scene(model, flat(*model, 0.01));
  scene.add_moving_obstacle(Plane{}, at(0, 0, 0), Eigen::Vector3d(0, 0.2, 0));
  Drape drape(scene);
  drape.advance_to(0.5);
  const Eigen::VectorXd x = drape.x();
  double ymin = 1e9;
  for (int i = 0; i < model->num_nodes(); ++i) ymin = std::min(ymin, x(3 * i + 1));
  EXPECT_GT(ymin, 0.1);           // above the plane at y = 0.1
  EXPECT_LT(ymin, 0.1 + 2e-3);    // and in contact with it (within dhat + offset)
}

TEST(Drape, ImplicitEulerBaselineRunsTheSameScene) {
  auto model = small_cloth(7, 0.2);
  Scene scene(model, flat(*model, 0.11));
  scene.add_fixed_obstacle(Sphere{0.1}, at(0, 0, 0));
  DrapeOptions opt;
  opt.integrator = IntegratorKind::implicit_euler;
  opt.implicit_euler.step_s = 2e-3;
  Drape drape(scene, opt);
  drape.advance_to(0.2);
  EXPECT_NEAR(drape.time_s(), 0.2, 1e-9);
  EXPECT_TRUE(model->admissible(drape.x(), {PosedObstacle(Sphere{0.1}, at(0, 0, 0))}));
}

namespace {

// A closed square pyramid, apex up: base half width `a` at y = 0, apex at height `h`,
// centred at (cx, cz). Faces wound counter-clockwise seen from outside.
MeshShape spike(double cx, double cz, double a, double h) {
  Eigen::MatrixX3d V(5, 3);
  V << cx - a, 0, cz - a,  cx + a, 0, cz - a,  cx + a, 0, cz + a,  cx - a, 0, cz + a,  cx, h, cz;
  Eigen::MatrixX3i F(6, 3);
  F << 0, 1, 2,  0, 2, 3,  0, 4, 1,  1, 4, 2,  2, 4, 3,  3, 4, 0;
  return MeshShape(V, F);
}

// Height of point p above the plane of the cloth triangle whose horizontal projection
// contains p's (normal taken upward), m; NaN if no triangle contains it.
double height_below_cloth(const ClothModel& model, const Eigen::VectorXd& x, const Eigen::Vector3d& p) {
  const Eigen::MatrixX3i& F = model.mesh().triangles();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = x.segment<3>(3 * F(f, 0)), b = x.segment<3>(3 * F(f, 1)),
                          c = x.segment<3>(3 * F(f, 2));
    // barycentric coordinates in the xz projection
    const Eigen::Vector2d A(a.x(), a.z()), B(b.x(), b.z()), C(c.x(), c.z()), P(p.x(), p.z());
    const double det = (B - A).x() * (C - A).y() - (B - A).y() * (C - A).x();
    const double u = ((P - A).x() * (C - A).y() - (P - A).y() * (C - A).x()) / det;
    const double v = ((B - A).x() * (P - A).y() - (B - A).y() * (P - A).x()) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    const Eigen::Vector3d on = a + u * (b - a) + v * (c - a);  // cloth point above/below p
    return on.y() - p.y();
  }
  return std::nan("");
}

// The spike scene of the body-vertex tests below: a 0.4 m cloth of 3 x 3 nodes (20 cm
// edges) 2 cm above the apex kSpikeApex of a 5 cm spike standing on a floor, with model
// options `o`.
const double kSpikeHeight_m = 0.05;
const Eigen::Vector3d kSpikeApex(-0.15, kSpikeHeight_m, -0.02);
struct SpikeScene {
  std::shared_ptr<ClothModel> model;
  std::unique_ptr<Scene> scene;
};
SpikeScene spike_scene(const ClothModelOptions& o) {
  SpikeScene out;
  out.model = std::make_shared<ClothModel>(make_rectangle(0.4, 0.4, 3, 3),
                                           std::vector<Fabric>{cotton_rayon()}, o);
  out.scene = std::make_unique<Scene>(out.model, flat(*out.model, kSpikeHeight_m + 0.02));
  out.scene->add_fixed_obstacle(spike(kSpikeApex.x(), kSpikeApex.z(), 0.02, kSpikeHeight_m),
                                at(0, 0, 0));
  out.scene->add_fixed_obstacle(Plane{}, at(0, 0, 0));
  return out;
}

}  // namespace

TEST(Drape, MeshBodyVertexCannotPierceACoarseClothTriangle) {
  // A 0.4 m cloth of 3 x 3 nodes (20 cm edges) falls from 2 cm above the apex of a 5 cm
  // spike standing on a floor; the apex is under the interior of a cloth triangle, 2 cm or
  // more from its edges, so no node ever touches the spike. With the body-vertex barrier the
  // triangle must stay above the apex by at least the contact offset at every output time;
  // without it (the node-only contact of earlier versions) the apex pierces the triangle.
  auto run = [&](bool vertex_contact) {
    ClothModelOptions o;
    o.self_collision = false;
    o.body_vertex_contact = vertex_contact;
    SpikeScene sc = spike_scene(o);
    Drape drape(*sc.scene);
    double lowest = 1e9;
    for (int k = 1; k <= 12; ++k) {
      drape.advance_to(0.05 * k);
      lowest = std::min(lowest, height_below_cloth(*sc.model, drape.x(), kSpikeApex));
    }
    return lowest;
  };
  const double with = run(true), without = run(false);
  std::printf("[ spike ] lowest cloth height above the apex over 0.6 s: with body-vertex contact "
              "%.3g mm, without %.3g mm\n", with * 1e3, without * 1e3);
  EXPECT_GE(with, kDefaultContactOffset_m * (1 - 1e-9));  // held above the apex
  EXPECT_LT(without, 0.0);                                 // pierced
}

TEST(Drape, BodyVertexReactionsBalanceThePairsForceOnTheNodes) {
  // The spike scene above, after the cloth has landed on the apex (0.3 s): the force the
  // cloth exerts on the body's vertices through the body-vertex pairs is exactly minus the
  // pairs' force on the cloth's nodes (Newton's third law), which is the difference between
  // contact_forces with and without the pairs. It must be non-zero and press the apex down.
  ClothModelOptions o;
  o.self_collision = false;
  o.body_vertex_contact = true;
  SpikeScene sc = spike_scene(o);
  const std::shared_ptr<ClothModel>& model = sc.model;
  Drape drape(*sc.scene);
  drape.advance_to(0.3);
  const std::vector<PosedObstacle> obst = drape.obstacles();
  Eigen::VectorXd all, nodes_only;
  model->contact_forces(drape.x(), drape.v(), obst, all, true);
  model->contact_forces(drape.x(), drape.v(), obst, nodes_only, false);
  const std::vector<BodyVertexContact::Points> R = model->body_vertex_reactions_N(drape.x(), drape.v(), obst);
  ASSERT_EQ(R.size(), 2u);
  EXPECT_EQ(R[1].rows(), 0);  // the plane has no vertices
  Eigen::Vector3d on_nodes = Eigen::Vector3d::Zero();
  const Eigen::VectorXd pair_part = all - nodes_only;
  for (Eigen::Index i = 0; i < pair_part.size() / 3; ++i) on_nodes += pair_part.segment<3>(3 * i);
  const Eigen::Vector3d on_body = R[0].colwise().sum().transpose();
  std::printf("[ reactions ] pairs' force on the nodes (%.4g, %.4g, %.4g) N, on the body (%.4g, %.4g, %.4g) N\n",
              on_nodes.x(), on_nodes.y(), on_nodes.z(), on_body.x(), on_body.y(), on_body.z());
  ASSERT_GT(on_nodes.y(), 0.0);  // the apex holds the cloth up
  EXPECT_LT(on_body.y(), 0.0);   // and the cloth presses the apex down
  EXPECT_LE((on_nodes + on_body).norm(), 1e-9 * on_nodes.norm());
}

TEST(Drape, ClothLandingOnAMeshVertexDoesNotBounce) {
  // The spike scene above: the interior of a coarse cloth triangle lands on one body vertex
  // (the apex) after a 2 cm fall (about 0.6 m/s). The body-vertex pairs' normal damping and
  // friction (body_vertex_damping.hpp) make the landing inelastic: after the first
  // approach to within 1.5 mm, the triangle's height above the apex (sampled every 2 ms
  // over 0.3 s) rises by less than 0.5 mm above its lowest value so far. The control run,
  // with contact damping and friction off (c = 0, mu = 0: the barrier alone, as before
  // body_vertex_damping; the floor's node contacts lose theirs too), must rebound by more
  // than 5 mm (measured 36.9 mm; 12.6 mm with only the pairs' dissipation removed), so the
  // check can fail.
  auto rebound = [&](bool dissipative) {
    ClothModelOptions o;
    o.self_collision = false;
    o.body_vertex_contact = true;
    if (!dissipative) {
      o.contact_damping_1_s = 0.0;
      o.friction = FrictionParameters{0.0, o.friction_eps_v_m_s};
    }
    SpikeScene sc = spike_scene(o);
    Drape drape(*sc.scene);
    double lowest = 1e9, worst = 0.0;
    bool touched = false;
    for (int k = 1; k <= 150; ++k) {
      drape.advance_to(0.002 * k);
      const double y = height_below_cloth(*sc.model, drape.x(), kSpikeApex);
      touched = touched || y < 1.5e-3;
      if (!touched) continue;
      lowest = std::min(lowest, y);
      worst = std::max(worst, y - lowest);
    }
    EXPECT_TRUE(touched);
    return worst;
  };
  const double with = rebound(true), without = rebound(false);
  std::printf("[ landing ] rebound above the lowest height after touching the apex: with damping "
              "and friction %.3f mm, barrier only %.3f mm\n", with * 1e3, without * 1e3);
  EXPECT_LT(with, 0.5e-3);
  EXPECT_GT(without, 5e-3);
}

// A start with the spike's apex 1 cm through the interior of a cloth triangle, every node
// outside the spike and above the floor (the node check passes, and the apex is beyond the
// body-vertex barrier's reach), is refused before any time is spent, naming the cloth
// triangle and the obstacle.
TEST(Drape, StartWithABodyThroughAClothTriangleIsRefused) {
  ClothModelOptions o;
  o.self_collision = false;
  auto model = std::make_shared<ClothModel>(make_rectangle(0.4, 0.4, 3, 3),
                                            std::vector<Fabric>{cotton_rayon()}, o);
  Scene scene(model, flat(*model, kSpikeHeight_m - 0.01));
  scene.add_fixed_obstacle(spike(kSpikeApex.x(), kSpikeApex.z(), 0.02, kSpikeHeight_m), at(0, 0, 0));
  try {
    Drape drape(scene);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("intersects a body"), std::string::npos) << w;
    EXPECT_NE(w.find("cloth triangle"), std::string::npos) << w;
    EXPECT_NE(w.find("obstacle 0 (mesh"), std::string::npos) << w;
  }
  // The same cloth 2 cm above the apex starts.
  Scene clear(model, flat(*model, kSpikeHeight_m + 0.02));
  clear.add_fixed_obstacle(spike(kSpikeApex.x(), kSpikeApex.z(), 0.02, kSpikeHeight_m), at(0, 0, 0));
  EXPECT_NO_THROW(Drape{clear});
}

// A start with a small box standing through the plane of a coarse cloth (3 x 3 nodes,
// 20 cm edges) inside one quad, every node outside the box: its four vertical edges pass
// through cloth triangles. The node check passes; the start check finds the edges' chords
// through the triangles (segment_cloth_intersections) and refuses, naming the triangle and
// the obstacle. The same cloth 2 cm above the box starts.
TEST(Drape, StartWithABoxEdgeThroughAClothTriangleIsRefused) {
  ClothModelOptions o;
  o.self_collision = false;
  auto model = std::make_shared<ClothModel>(make_rectangle(0.4, 0.4, 3, 3),
                                            std::vector<Fabric>{cotton_rayon()}, o);
  const Box box{Eigen::Vector3d(0.03, 0.03, 0.03)};
  Scene scene(model, flat(*model, 0.0));
  scene.add_fixed_obstacle(box, at(-0.1, 0.0, -0.1));
  try {
    Drape drape(scene);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("cloth triangle"), std::string::npos) << w;
    EXPECT_NE(w.find("sharp edge of obstacle 0 (box"), std::string::npos) << w;
  }
  Scene clear(model, flat(*model, 0.05));
  clear.add_fixed_obstacle(box, at(-0.1, 0.0, -0.1));
  EXPECT_NO_THROW(Drape{clear});
}

TEST(Drape, TrajectoryDoesNotDependOnTheThreadCount) {
  // The same drape (self-collision on, landing on a sphere) with threads = 1 and 2: every
  // accepted state and the step statistics are identical, bit for bit.
  auto model = small_cloth(9, 0.3);
  const Eigen::VectorXd x0 = flat(*model, 0.12);
  std::vector<Eigen::VectorXd> finals;
  std::vector<long> steps;
  for (int threads : {1, 2}) {
    Scene scene(model, x0);
    scene.add_fixed_obstacle(Sphere{0.1}, at(0, 0, 0));
    DrapeOptions opt;
    opt.threads = threads;
    Drape drape(scene, opt);
    drape.advance_to(0.3);
    ASSERT_EQ(scene.cloth().lanes() != nullptr, threads == 2);
    finals.push_back(drape.x());
    steps.push_back(drape.stats().steps);
  }
  EXPECT_GT(steps[0], 20);
  EXPECT_EQ(steps[0], steps[1]);
  EXPECT_EQ(finals[0], finals[1]);
  EXPECT_LT(finals[0].maxCoeff(), 0.3);  // it fell and is on the sphere
}

TEST(Drape, ThreadCountOtherThanAutomaticOneOrTwoIsRefused) {
  auto model = small_cloth(3, 0.2);
  Scene scene(model, flat(*model, 0.5));
  DrapeOptions opt;
  opt.threads = 3;
  try {
    Drape drape(scene, opt);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("threads = 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be 0 (automatic), 1 or 2"), std::string::npos) << e.what();
  }
}
