// Tests of the body-edge / cloth-edge barrier: central finite differences of the gradient and
// Hessian (random states, each edge-edge distance type, nearly parallel edges inside the
// mollifier's range, a tiny gap), the body-point forces against finite differences in the
// points and Newton's third law, the support's cut-off, zero-length body edges, refusal of
// inadmissible states, bad inputs, broad-phase completeness against brute force, and CCD of a
// body edge cutting through a cloth edge within one step (moving body and moving cloth).
#include "fabricdrape/contact/body_edge_contact.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/fd_check.hpp"
#include "support/one_triangle.hpp"

using namespace fabricdrape;

namespace {

constexpr double kRho = 0.125;  // kg/m^2, Table I cotton
using Points = BodyEdgeContact::Points;
using test::one_triangle;

using test::dense_hessian;
using test::fd_errors;
using test::FdError;
using test::gradient;

// Relative error of point_forces_N against -dE/dp by central differences in every body
// point's coordinates (a new barrier per shifted point), against the largest point force.
double point_force_fd_error(const ClothMesh& mesh, const Eigen::VectorXd& mass, const Points& pts,
                            const Eigen::MatrixX2i& edges, const BodyVertexContactParameters& prm,
                            const Eigen::VectorXd& x, double h) {
  const Points F = BodyEdgeContact(mesh, mass, pts, edges, prm).point_forces_N(x);
  double Fmax = 0, err = 0;
  for (int j = 0; j < pts.rows(); ++j) Fmax = std::max(Fmax, F.row(j).norm());
  for (int j = 0; j < pts.rows(); ++j) {
    Eigen::Vector3d f_fd;
    for (int k = 0; k < 3; ++k) {
      Points pp = pts, pm = pts;
      pp(j, k) += h;
      pm(j, k) -= h;
      f_fd[k] = -(BodyEdgeContact(mesh, mass, pp, edges, prm).value(x) -
                  BodyEdgeContact(mesh, mass, pm, edges, prm).value(x)) /
                (pp(j, k) - pm(j, k));
    }
    err = std::max(err, (f_fd - F.row(j).transpose()).norm() / std::max(F.row(j).norm(), 1e-4 * Fmax));
  }
  return err;
}

// Brute-force smallest gap of the body edges to the cloth's edges, m.
double brute_min_gap(const Eigen::MatrixX2i& E, const Eigen::VectorXd& x, const Points& P,
                     const Eigen::MatrixX2i& Q, double thickness) {
  double g = std::numeric_limits<double>::infinity();
  for (Eigen::Index q = 0; q < Q.rows(); ++q)
    for (Eigen::Index e = 0; e < E.rows(); ++e)
      g = std::min(g, std::sqrt(edge_edge_distance2(
                          x.segment<3>(3 * E(e, 0)), x.segment<3>(3 * E(e, 1)),
                          P.row(Q(q, 0)).transpose(), P.row(Q(q, 1)).transpose())) -
                          thickness);
  return g;
}

// A make_rectangle cloth laid horizontally at y = 0 and displaced randomly (vertical
// noise_y, in-plane noise_xz), with nq body edges: each crosses a random cloth edge near a
// random point of it, at a random direction, 1-3 cm long, offset along y (either side) by
// thickness + U(0.1, 1.5) dhat; kept only if its brute-force gap to every cloth edge is
// > 0.05 dhat. Each body edge has its own two points.
struct Scene {
  ClothMesh mesh;
  Eigen::VectorXd x, mass;
  Points pts;
  Eigen::MatrixX2i edges;
};
Scene random_scene(unsigned seed, int nx, double size_m, double noise_y, double noise_xz, int nq,
                   const BodyVertexContactParameters& prm) {
  Scene s{make_rectangle(size_m, size_m, nx, nx), {}, {}, {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  const Eigen::MatrixX3d X0 = horizontal_sheet(s.mesh.pattern_uv_m(), 0.0);
  s.x.resize(3 * s.mesh.num_nodes());
  for (int i = 0; i < s.mesh.num_nodes(); ++i)
    s.x.segment<3>(3 * i) = X0.row(i).transpose() +
                            Eigen::Vector3d(noise_xz * U(rng), noise_y * U(rng), noise_xz * U(rng));
  s.mass = s.mesh.lumped_masses_kg({kRho});
  const Eigen::MatrixX2i& E = s.mesh.edges();
  std::uniform_int_distribution<int> Ue(0, s.mesh.num_edges() - 1);
  std::vector<Eigen::Vector3d> kept;
  while (static_cast<int>(kept.size()) < 2 * nq) {
    const int e = Ue(rng);
    const Eigen::Vector3d a = s.x.segment<3>(3 * E(e, 0)), b = s.x.segment<3>(3 * E(e, 1));
    const Eigen::Vector3d m = a + U01(rng) * (b - a);
    const double ang = M_PI * U(rng), half = 0.5 * (0.01 + 0.02 * U01(rng));
    const Eigen::Vector3d dir(std::cos(ang), 0.3 * U(rng), std::sin(ang));
    const Eigen::Vector3d c =
        m + Eigen::Vector3d(0, (U(rng) < 0 ? -1.0 : 1.0) *
                                   (prm.thickness_m + (0.1 + 1.4 * U01(rng)) * prm.dhat_m), 0);
    Points P(2, 3);
    P.row(0) = (c - half * dir.normalized()).transpose();
    P.row(1) = (c + half * dir.normalized()).transpose();
    Eigen::MatrixX2i Q(1, 2);
    Q << 0, 1;
    if (brute_min_gap(E, s.x, P, Q, prm.thickness_m) > 0.05 * prm.dhat_m) {
      kept.push_back(P.row(0).transpose());
      kept.push_back(P.row(1).transpose());
    }
  }
  s.pts.resize(2 * nq, 3);
  s.edges.resize(nq, 2);
  for (int j = 0; j < 2 * nq; ++j) s.pts.row(j) = kept[j].transpose();
  for (int q = 0; q < nq; ++q) s.edges.row(q) << 2 * q, 2 * q + 1;
  return s;
}

// One tilted triangle (nodes 0, 1, 2) for the hand-placed cases; returns x (9).
Eigen::VectorXd tilted_triangle(Eigen::Vector3d (&t)[3]) {
  t[0] = Eigen::Vector3d(0.010, 0.020, -0.005);
  t[1] = Eigen::Vector3d(0.060, 0.028, 0.004);
  t[2] = Eigen::Vector3d(0.022, 0.031, 0.047);
  Eigen::VectorXd x(9);
  x << t[0], t[1], t[2];
  return x;
}

Eigen::MatrixX2i one_edge() {
  Eigen::MatrixX2i Q(1, 2);
  Q << 0, 1;
  return Q;
}

}  // namespace

TEST(BodyEdgeContact, GradientAndHessianFiniteDifferencesRandomStates) {
  // Three random states of a 4 x 4 node, 12 cm cloth (vertical noise +-2 mm, in-plane
  // +-3 mm) with 40 body edges crossing cloth edges at gaps > 0.05 dhat. Step h = 1e-8 m,
  // per-node relative tolerance 1e-5 (gradient and Hessian rows).
  const BodyVertexContactParameters prm;
  std::set<int> types;
  for (unsigned seed : {1u, 2u, 3u}) {
    const Scene s = random_scene(seed, 4, 0.12, 2e-3, 3e-3, 40, prm);
    const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges, prm);
    ASSERT_TRUE(B.admissible(s.x));
    std::vector<BodyEdgePair> pairs;
    B.active_pairs(s.x, pairs);
    ASSERT_GT(pairs.size(), 20u);
    for (const auto& p : pairs) types.insert(p.type);
    const FdError e = fd_errors(B, s.x, 1e-8);
    EXPECT_LE(e.grad, 1e-5) << "seed " << seed;
    EXPECT_LE(e.hess, 1e-5) << "seed " << seed;
    const Eigen::MatrixXd H = dense_hessian(B, s.x, false);
    EXPECT_LE((H - H.transpose()).norm(), 1e-12 * H.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(dense_hessian(B, s.x, true));
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * es.eigenvalues().maxCoeff());
    std::printf("[ measured ] seed %u: %zu pairs, max rel. FD error gradient %.2e, Hessian %.2e\n",
                seed, pairs.size(), e.grad, e.hess);
  }
  EXPECT_GE(types.size(), 2u);  // line-line and endpoint types at least (all in the next test)
}

TEST(BodyEdgeContact, EachDistanceTypeAndTheMollifierMatchFiniteDifferences) {
  // Cloth edge 0-1 of a tilted triangle; one body edge placed so that the closest features
  // are: both interiors (line-line), the body edge's endpoint and the cloth edge's interior,
  // the cloth edge's endpoint and the body edge's interior, two endpoints; and a body edge
  // nearly parallel to the cloth edge (c < eps: the mollifier acts). Each at distance
  // thickness + dhat/2 from edge 0-1 (an endpoint case also meets the node's other edge).
  // h = 1e-8 m (1e-9 for the parallel case, whose
  // mollifier varies on the scale of sqrt(eps)), relative tolerance 1e-6; the point
  // forces against -dE/dp to 1e-6 (unmollified cases: see the parallel case's comment).
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d(2e-4, 3e-4, 2.5e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t[3];
  const Eigen::VectorXd x = tilted_triangle(t);
  const Eigen::Vector3d e = (t[1] - t[0]).normalized();
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d out = e.cross(n) * (e.cross(n).dot(t[2] - t[0]) > 0 ? -1.0 : 1.0);
  const double dist = prm.thickness_m + 0.5 * prm.dhat_m;
  const Eigen::Vector3d mid = 0.5 * (t[0] + t[1]);
  // A unit direction across the edge, leaning out of the triangle's plane.
  const Eigen::Vector3d across = (0.6 * out + 0.8 * n).normalized();
  const Eigen::Vector3d perp = e.cross(across).normalized();  // normal of both lines
  struct Case {
    EdgeEdgeDistanceType type;
    Eigen::Vector3d q0, q1;
    double h;
    bool mollified;
  };
  std::vector<Case> cases;
  // Line-line: a body edge along `across`, centred at mid + dist * perp.
  cases.push_back({EdgeEdgeDistanceType::kEA_EB, mid + dist * perp - 0.01 * across,
                   mid + dist * perp + 0.01 * across, 1e-8, false});
  // The body edge's endpoint q0 nearest the cloth edge's interior (body edge pointing away).
  const Eigen::Vector3d away = (0.7 * out + 0.7 * n).normalized();
  cases.push_back({EdgeEdgeDistanceType::kEA_EB0, mid + dist * away,
                   mid + dist * away + 0.01 * (away + 0.3 * e).normalized(), 1e-8, false});
  // The cloth edge's endpoint t1 (EA1) nearest the body edge's interior: a body edge
  // through t1 + dist * v, along a direction perpendicular to both v and e.
  const Eigen::Vector3d v = (e + 0.5 * out - 0.5 * n).normalized();
  const Eigen::Vector3d w = v.cross(e).normalized();
  cases.push_back({EdgeEdgeDistanceType::kEA1_EB, t[1] + dist * v - 0.01 * w,
                   t[1] + dist * v + 0.01 * w, 1e-8, false});
  // Endpoints t0 and q0.
  const Eigen::Vector3d u = (-e + 0.4 * out + 0.3 * n).normalized();
  cases.push_back({EdgeEdgeDistanceType::kEA0_EB0, t[0] + dist * u,
                   t[0] + dist * u + 0.01 * (u + 0.2 * n).normalized(), 1e-8, false});
  // Nearly parallel: 1e-3 rad from the cloth edge, offset along out-and-up.
  const Eigen::Vector3d off = (out + n).normalized();
  const Eigen::Vector3d dir = (e + 1e-3 * off.cross(e)).normalized();
  cases.push_back({EdgeEdgeDistanceType::kEA_EB, mid + dist * off - 0.015 * dir,
                   mid + dist * off + 0.015 * dir, 1e-9, true});
  for (const Case& c : cases) {
    Points P(2, 3);
    P.row(0) = c.q0.transpose();
    P.row(1) = c.q1.transpose();
    const BodyEdgeContact B(mesh, mass, P, one_edge(), prm);
    std::vector<BodyEdgePair> pairs;
    B.active_pairs(x, pairs);
    // The pair with cloth edge 0-1 (a body edge nearest a cloth node also meets that node's
    // other edge: one pair more for the endpoint cases).
    const auto it = std::find_if(pairs.begin(), pairs.end(), [&](const BodyEdgePair& p) {
      return mesh.edges()(p.cloth_edge, 0) == 0 && mesh.edges()(p.cloth_edge, 1) == 1;
    });
    ASSERT_NE(it, pairs.end()) << "type " << static_cast<int>(c.type);
    ASSERT_LE(pairs.size(), 2u);
    const BodyEdgePair p = *it;
    if (!c.mollified) {
      EXPECT_EQ(p.type, static_cast<int>(c.type));
      EXPECT_NEAR(p.gap_m, 0.5 * prm.dhat_m, 1e-12);
      EXPECT_EQ(p.mollifier, 1.0);
    } else {
      EXPECT_GT(p.mollifier, 0.0);
      EXPECT_LT(p.mollifier, 1.0);
    }
    EXPECT_NEAR(p.weight_kg, 2.5e-4, 1e-18);
    const FdError fe = fd_errors(B, x, c.h);
    EXPECT_LE(fe.grad, 1e-6) << "type " << static_cast<int>(c.type);
    EXPECT_LE(fe.hess, 1e-6) << "type " << static_cast<int>(c.type);
    if (!c.mollified) {
      EXPECT_LE(point_force_fd_error(mesh, mass, P, one_edge(), prm, x, c.h), 1e-6);
    } else {
      // Shifting one point changes the body edge's length and so eps, which a rigid body
      // holds fixed: check the balance with the cloth's force instead (exact, 1e-12).
      const Points Fp = B.point_forces_N(x);
      const Eigen::VectorXd fc = -gradient(B, x);
      const Eigen::Vector3d sum = Fp.row(0).transpose() + Fp.row(1).transpose() +
                                  fc.segment<3>(0) + fc.segment<3>(3) + fc.segment<3>(6);
      EXPECT_LE(sum.norm(), 1e-12 * Fp.norm());
      EXPECT_GT(Fp.norm(), 0.0);
    }
    std::printf("[ measured ] type %d mollifier %.3f: FD error gradient %.2e, Hessian %.2e\n",
                p.type, p.mollifier, fe.grad, fe.hess);
  }
}

TEST(BodyEdgeContact, TinyGapFiniteDifferences) {
  // Line-line pairs at gaps 1e-3 and 1e-5 dhat (1 um, 10 nm): the barrier's derivatives grow
  // like 1/gap; central differences with h = gap / 100 must still match to 1e-4.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t[3];
  const Eigen::VectorXd x = tilted_triangle(t);
  const Eigen::Vector3d e = (t[1] - t[0]).normalized(), n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d across = n.cross(e).normalized();
  const Eigen::Vector3d perp = e.cross((0.6 * across + 0.8 * n).normalized()).normalized();
  const Eigen::Vector3d mid = 0.5 * (t[0] + t[1]);
  for (double s : {1e-3, 1e-5}) {
    const double dist = prm.thickness_m + s * prm.dhat_m;
    const Eigen::Vector3d dir = (0.6 * across + 0.8 * n).normalized();
    Points P(2, 3);
    P.row(0) = (mid + dist * perp - 0.01 * dir).transpose();
    P.row(1) = (mid + dist * perp + 0.01 * dir).transpose();
    const BodyEdgeContact B(mesh, mass, P, one_edge(), prm);
    ASSERT_TRUE(B.admissible(x));
    EXPECT_NEAR(B.min_gap_m(x), s * prm.dhat_m, 1e-3 * s * prm.dhat_m);
    const FdError fe = fd_errors(B, x, s * prm.dhat_m / 100.0);
    EXPECT_LE(fe.grad, 1e-4) << s;
    EXPECT_LE(fe.hess, 1e-4) << s;
  }
}

TEST(BodyEdgeContact, PointForcesObeyNewtonsThirdLaw) {
  // A random state (seed 4, 120 body edges): the forces on the body points sum to minus the
  // forces on the cloth and the torques balance, each to 1e-12 of the sum of magnitudes.
  const BodyVertexContactParameters prm;
  const Scene s = random_scene(4, 5, 0.16, 2e-3, 3e-3, 120, prm);
  const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges, prm);
  const Eigen::VectorXd fc = -gradient(B, s.x);
  const Points fp = B.point_forces_N(s.x);
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
  double scale = 0, tscale = 0;
  const auto add = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& r) {
    F += f;
    T += r.cross(f);
    scale += f.norm();
    tscale += r.norm() * f.norm();
  };
  for (int i = 0; i < s.mesh.num_nodes(); ++i) add(fc.segment<3>(3 * i), s.x.segment<3>(3 * i));
  for (int j = 0; j < s.pts.rows(); ++j) add(fp.row(j).transpose(), s.pts.row(j).transpose());
  ASSERT_GT(scale, 0.0);
  EXPECT_LE(F.norm(), 1e-12 * scale);
  EXPECT_LE(T.norm(), 1e-12 * tscale);
}

TEST(BodyEdgeContact, NothingBeyondTheSupportOrOnZeroLengthEdges) {
  // A line-line pair at thickness + 1.01 dhat has no energy; at 0.99 dhat it has. A
  // zero-length body edge (both ends at one point) and an empty edge list give nothing.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t[3];
  const Eigen::VectorXd x = tilted_triangle(t);
  const Eigen::Vector3d e = (t[1] - t[0]).normalized(), n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d dir = n.cross(e).normalized(), mid = 0.5 * (t[0] + t[1]);
  const Eigen::Vector3d perp = e.cross(dir).normalized();  // = +-n
  const auto body = [&](double s) {
    Points P(2, 3);
    const double dist = prm.thickness_m + s * prm.dhat_m;
    // Outside the triangle: offset along the normal, edge crossing 0-1 outwards only.
    P.row(0) = (mid + dist * perp).transpose();
    P.row(1) = (mid + dist * perp - 0.02 * dir * (dir.dot(t[2] - mid) > 0 ? 1.0 : -1.0)).transpose();
    return P;
  };
  EXPECT_EQ(BodyEdgeContact(mesh, mass, body(1.01), one_edge(), prm).value(x), 0.0);
  EXPECT_GT(BodyEdgeContact(mesh, mass, body(0.99), one_edge(), prm).value(x), 0.0);
  Points P0(2, 3);
  P0.row(0) = P0.row(1) = (mid + 0.5 * prm.dhat_m * perp).transpose();  // inside the thickness
  const BodyEdgeContact Z(mesh, mass, P0, one_edge(), prm);
  EXPECT_TRUE(Z.admissible(x));
  EXPECT_EQ(Z.value(x), 0.0);
  const BodyEdgeContact none(mesh, mass, Points(0, 3), Eigen::MatrixX2i(0, 2), prm);
  EXPECT_EQ(none.value(x), 0.0);
  EXPECT_EQ(none.max_safe_fraction(x, x), 1.0);
}

TEST(BodyEdgeContact, InadmissibleStatesAreRefused) {
  // A body edge crossing cloth edge 0-1 at 0.9 x thickness and exactly at it; a NaN node.
  const ClothMesh mesh = one_triangle();
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::Vector3d t[3];
  const Eigen::VectorXd x = tilted_triangle(t);
  const Eigen::Vector3d e = (t[1] - t[0]).normalized(), n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
  const Eigen::Vector3d dir = (n.cross(e).normalized() + n).normalized();
  const Eigen::Vector3d perp = e.cross(dir).normalized(), mid = 0.5 * (t[0] + t[1]);
  for (double frac : {0.9, 1.0}) {
    Points P(2, 3);
    P.row(0) = (mid + frac * prm.thickness_m * perp - 0.01 * dir).transpose();
    P.row(1) = (mid + frac * prm.thickness_m * perp + 0.01 * dir).transpose();
    const BodyEdgeContact B(mesh, mass, P, one_edge(), prm);
    EXPECT_FALSE(B.admissible(x)) << frac;
    EXPECT_EQ(B.value(x), std::numeric_limits<double>::infinity());
    EXPECT_NEAR(B.min_gap_m(x), (frac - 1.0) * prm.thickness_m, 1e-12);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(9);
    try {
      B.add_gradient(x, g);
      ADD_FAILURE() << "no SimulationError";
    } catch (const SimulationError& err) {
      EXPECT_NE(std::string(err.what()).find("body edge 0"), std::string::npos) << err.what();
    }
    Triplets tr;
    EXPECT_THROW(B.add_hessian(x, tr, true), SimulationError);
    EXPECT_THROW(B.point_forces_N(x), SimulationError);
    EXPECT_THROW(B.max_safe_fraction(x, x), SimulationError);
  }
  Points P(2, 3);
  P.row(0) = (mid + 0.5e-2 * perp - 0.01 * dir).transpose();
  P.row(1) = (mid + 0.5e-2 * perp + 0.01 * dir).transpose();
  const BodyEdgeContact B(mesh, mass, P, one_edge(), prm);
  Eigen::VectorXd y = x;
  y[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(B.admissible(y));
  EXPECT_EQ(B.value(y), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(B.min_gap_m(y)));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(9);
  EXPECT_THROW(B.add_gradient(y, g), InvalidInput);
  EXPECT_THROW(B.value(Eigen::VectorXd::Zero(5)), InvalidInput);
}

TEST(BodyEdgeContact, BadInputsThrowNamingTheField) {
  const ClothMesh mesh = one_triangle();
  Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  Points P = Points::Zero(2, 3);
  P(1, 0) = 0.01;
  Eigen::MatrixX2i Q(2, 2);
  Q << 0, 1, 1, 7;
  P(0, 2) = std::numeric_limits<double>::quiet_NaN();
  mass[1] = -1.0;
  BodyVertexContactParameters bad;
  bad.dhat_m = 0.0;
  try {
    BodyEdgeContact(mesh, mass, P, Q, bad);
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    for (const char* field : {"node_mass_kg[1]", "points_W_m(0, 2)", "body_edges(1, 1)", "params.dhat_m"})
      EXPECT_NE(m.find(field), std::string::npos) << field << " in " << m;
  }
}

TEST(BodyEdgeContact, BroadPhaseCompleteAgainstBruteForce) {
  // Every (body edge, cloth edge) pair within thickness + dhat by brute force is among the
  // active pairs, and every active pair is within it: random scene of 300 body edges, and
  // the same body edges lengthened 5x (each spans many grid cells).
  const BodyVertexContactParameters prm;
  for (double stretch : {1.0, 5.0}) {
    Scene s = random_scene(7, 6, 0.2, 3e-3, 3e-3, 300, prm);
    for (Eigen::Index q = 0; q < s.edges.rows(); ++q) {
      const Eigen::RowVector3d c = 0.5 * (s.pts.row(2 * q) + s.pts.row(2 * q + 1));
      const Eigen::RowVector3d d = 0.5 * stretch * (s.pts.row(2 * q + 1) - s.pts.row(2 * q));
      s.pts.row(2 * q) = c - d;
      s.pts.row(2 * q + 1) = c + d;
    }
    const BodyEdgeContact B(s.mesh, s.mass, s.pts, s.edges, prm);
    if (!B.admissible(s.x)) continue;  // a stretched edge may now cross the cloth
    std::set<std::pair<int, int>> found, brute;
    std::vector<BodyEdgePair> pairs;
    B.active_pairs(s.x, pairs);
    for (const auto& p : pairs) found.insert({p.body_edge, p.cloth_edge});
    const auto& E = s.mesh.edges();
    for (int q = 0; q < s.edges.rows(); ++q)
      for (int e = 0; e < E.rows(); ++e) {
        const double d = std::sqrt(edge_edge_distance2(
            s.x.segment<3>(3 * E(e, 0)), s.x.segment<3>(3 * E(e, 1)),
            s.pts.row(s.edges(q, 0)).transpose(), s.pts.row(s.edges(q, 1)).transpose()));
        if (d - prm.thickness_m < prm.dhat_m) brute.insert({q, e});
      }
    EXPECT_EQ(found, brute) << "stretch " << stretch;
    EXPECT_GT(brute.size(), 100u);
  }
}

TEST(BodyEdgeContact, CcdStopsABodyEdgeCuttingThroughAClothEdge) {
  // Cloth edge 0-1 along x at y = 0 (a flat triangle). (a) A moving body edge along z that
  // starts 5 mm above the cloth edge and ends 5 mm below it: both end states are admissible
  // (no pair within the thickness) but the path crosses the edge; the safe fraction must
  // be < 1 and leave a positive gap at that fraction. (b) The same with the body fixed and
  // the cloth moving up by 1 cm. (c) A step that stays 5 mm clear is safe (fraction 1).
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 2;
  ClothMesh::Corners R(1, 6);
  R << 0, 0, 0.05, 0, 0, 0.05;
  const ClothMesh mesh(3, F, R, {0}, {Panel{"t", 0}});
  const Eigen::VectorXd mass = Eigen::Vector3d::Constant(2e-4);
  const BodyVertexContactParameters prm;
  Eigen::VectorXd x(9);
  x << 0, 0, 0, 0.05, 0, 0, 0, 0, 0.05;
  const auto edge_at = [](double y) {
    Points P(2, 3);
    P << 0.025, y, -0.02, 0.025, y, 0.02;  // crosses the edge x in [0, 0.05] at z = 0
    return P;
  };
  const Points start = edge_at(0.005), end = edge_at(-0.005);
  const BodyEdgeContact B(mesh, mass, end, one_edge(), prm);
  ASSERT_TRUE(B.admissible(x));
  ASSERT_TRUE(BodyEdgeContact(mesh, mass, start, one_edge(), prm).admissible(x));
  std::array<int, 2> limiting;
  const double t = B.max_safe_fraction(x, x, &start, &limiting);
  EXPECT_LT(t, 1.0);
  // The limiting pair is named: body edge 0 and the cloth edge 0-1.
  EXPECT_EQ(limiting[0], 0);
  ASSERT_GE(limiting[1], 0);
  EXPECT_EQ(mesh.edges()(limiting[1], 0), 0);
  EXPECT_EQ(mesh.edges()(limiting[1], 1), 1);
  const Points at_t = start + t * (end - start);
  EXPECT_GT(BodyEdgeContact(mesh, mass, at_t, one_edge(), prm).min_gap_m(x), 0.0);
  // (b) Fixed body at y = 0.005, cloth moving from y = 0 to y = 0.01.
  const BodyEdgeContact Bf(mesh, mass, start, one_edge(), prm);
  Eigen::VectorXd x1 = x;
  for (int i = 0; i < 3; ++i) x1[3 * i + 1] += 0.01;
  ASSERT_TRUE(Bf.admissible(x1));
  const double tf = Bf.max_safe_fraction(x, x1);
  EXPECT_LT(tf, 1.0);
  EXPECT_GT(Bf.min_gap_m(x + tf * (x1 - x)), 0.0);
  // (c) Cloth moving down 1 cm, away from the edge above it: safe, no limiting pair.
  EXPECT_EQ(Bf.max_safe_fraction(x, x - (x1 - x), nullptr, &limiting), 1.0);
  EXPECT_EQ(limiting[0], -1);
  std::printf("[ measured ] safe fractions: moving body %.3f, moving cloth %.3f\n", t, tf);
}

TEST(BodyEdgeContact, AGridBuiltInTheBodyFrameGivesTheSameBarrier) {
  // The body's edges given with a grid built once in a rotated, shifted body frame S (as a
  // MeshShape's edge_grid()) must give the same pairs, energy, gradient and CCD fraction as
  // the barrier that builds its own world grid, and so must the body-vertex barrier with a
  // PointGrid in S. Random scene of test 1 (seed 5, 200 edges), a rotation of 0.7 rad about
  // (1, 2, 3) and a 0.3 m shift; energies and gradients to 1e-12 relative.
  const BodyVertexContactParameters prm;
  const Scene s = random_scene(5, 5, 0.16, 2e-3, 3e-3, 200, prm);
  Pose pose;
  pose.R_WS = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.p_WS = Eigen::Vector3d(0.3, -0.1, 0.2);
  const Points pts_S = (s.pts.rowwise() - pose.p_WS.transpose()) * pose.R_WS;  // R^T (p - o)
  const BodyEdgeContact own(s.mesh, s.mass, s.pts, s.edges, prm);
  const BodyEdgeContact framed(s.mesh, s.mass, s.pts, s.edges,
                               std::make_shared<const SegmentGrid>(pts_S, s.edges, 0.0), pose, prm);
  std::vector<BodyEdgePair> a, b;
  own.active_pairs(s.x, a);
  framed.active_pairs(s.x, b);
  ASSERT_GT(a.size(), 50u);
  std::set<std::pair<int, int>> sa, sb;
  for (const auto& p : a) sa.insert({p.body_edge, p.cloth_edge});
  for (const auto& p : b) sb.insert({p.body_edge, p.cloth_edge});
  EXPECT_EQ(sa, sb);
  EXPECT_NEAR(own.value(s.x), framed.value(s.x), 1e-12 * own.value(s.x));
  EXPECT_LE((gradient(own, s.x) - gradient(framed, s.x)).norm(), 1e-12 * gradient(own, s.x).norm());
  // A step lifting the cloth by 3 mm: the same CCD fraction.
  Eigen::VectorXd x1 = s.x;
  for (int i = 0; i < s.mesh.num_nodes(); ++i) x1[3 * i + 1] += 3e-3;
  EXPECT_EQ(own.max_safe_fraction(s.x, x1), framed.max_safe_fraction(s.x, x1));
  // The vertex barrier over those of the points that are admissible as vertices (an edge's
  // end may lie within the thickness of a triangle it does not cross).
  std::vector<int> keep;
  for (int j = 0; j < s.pts.rows(); ++j)
    if (BodyVertexContact(s.mesh, s.mass, s.pts.row(j), prm).admissible(s.x)) keep.push_back(j);
  Points vp(static_cast<Eigen::Index>(keep.size()), 3), vp_S(vp.rows(), 3);
  for (size_t k = 0; k < keep.size(); ++k) {
    vp.row(static_cast<Eigen::Index>(k)) = s.pts.row(keep[k]);
    vp_S.row(static_cast<Eigen::Index>(k)) = pts_S.row(keep[k]);
  }
  const BodyVertexContact vown(s.mesh, s.mass, vp, prm);
  const BodyVertexContact vframed(s.mesh, s.mass, vp, std::make_shared<const PointGrid>(vp_S, 0.0),
                                  pose, prm);
  std::vector<BodyVertexPair> va, vb;
  vown.active_pairs(s.x, va);
  vframed.active_pairs(s.x, vb);
  ASSERT_GT(va.size(), 10u);
  EXPECT_EQ(va.size(), vb.size());
  EXPECT_NEAR(vown.value(s.x), vframed.value(s.x), 1e-12 * vown.value(s.x));
  EXPECT_EQ(vown.max_safe_fraction(s.x, x1), vframed.max_safe_fraction(s.x, x1));
  // A grid of the wrong size is refused by name.
  EXPECT_THROW(BodyEdgeContact(s.mesh, s.mass, s.pts, s.edges,
                               std::make_shared<const SegmentGrid>(), pose, prm),
               InvalidInput);
}
