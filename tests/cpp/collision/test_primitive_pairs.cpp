// Tests of the triangle-owned broad phase (primitive_pairs.hpp) against brute force over
// every node-triangle and edge-edge pair of a crumpled sheet, with and without a helper
// thread, and its checks of the boxes it is given.
#include "fabricdrape/collision/primitive_pairs.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <random>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"

using namespace fabricdrape;

namespace {

using Pairs = std::vector<std::array<int, 2>>;

// A 12 x 12 node sheet of 0.1 m crumpled by random moves of up to 12 mm per coordinate
// (the edges are 9 mm), and its node, edge and triangle boxes inflated by r.
struct Boxes {
  std::vector<Aabb> node, edge, triangle;
};
Boxes boxes_of(const ClothMesh& mesh, const Eigen::VectorXd& x, double r) {
  Boxes b{std::vector<Aabb>(mesh.num_nodes()), std::vector<Aabb>(mesh.num_edges()),
          std::vector<Aabb>(mesh.num_triangles())};
  for (int i = 0; i < mesh.num_nodes(); ++i) b.node[i].extend(x.segment<3>(3 * i));
  for (int e = 0; e < mesh.num_edges(); ++e)
    for (int k = 0; k < 2; ++k) b.edge[e].extend(x.segment<3>(3 * mesh.edges()(e, k)));
  for (int f = 0; f < mesh.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k) b.triangle[f].extend(x.segment<3>(3 * mesh.triangles()(f, k)));
  for (auto* v : {&b.node, &b.edge, &b.triangle})
    for (Aabb& a : *v) a.inflate(r);
  return b;
}

Eigen::VectorXd crumple(const ClothMesh& mesh, unsigned seed, double amount_m) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i)
    x.segment<3>(3 * i) = Eigen::Vector3d(mesh.pattern_uv_m()(i, 0) + amount_m * U(rng),
                                          amount_m * U(rng),
                                          mesh.pattern_uv_m()(i, 1) + amount_m * U(rng));
  return x;
}

void brute_force(const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E, const Boxes& b,
                 Pairs& pt, Pairs& ee) {
  for (int v = 0; v < static_cast<int>(b.node.size()); ++v)
    for (int f = 0; f < F.rows(); ++f)
      if (F(f, 0) != v && F(f, 1) != v && F(f, 2) != v && b.node[v].overlaps(b.triangle[f]))
        pt.push_back({v, f});
  for (int a = 0; a < E.rows(); ++a)
    for (int c = a + 1; c < E.rows(); ++c)
      if (E(a, 0) != E(c, 0) && E(a, 0) != E(c, 1) && E(a, 1) != E(c, 0) &&
          E(a, 1) != E(c, 1) && b.edge[a].overlaps(b.edge[c]))
        ee.push_back({a, c});
}

Pairs sorted(Pairs p) {
  std::sort(p.begin(), p.end());
  return p;
}

}  // namespace

TEST(PrimitivePairs, SameSetsAsBruteForceEachPairOnceAndTheSameListsWithAHelper) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 12, 12);
  const PrimitiveOwners owners(mesh);
  TaskPair lanes(2);
  for (unsigned seed : {1u, 2u, 3u}) {
    const Eigen::VectorXd x = crumple(mesh, seed, 12e-3);
    const Boxes b = boxes_of(mesh, x, 1e-3);
    Pairs pt, ee, pt_ref, ee_ref, pt2, ee2;
    overlapping_primitive_pairs(mesh.triangles(), mesh.edges(), owners, b.node, b.edge,
                                b.triangle, pt, ee, nullptr);
    brute_force(mesh.triangles(), mesh.edges(), b, pt_ref, ee_ref);
    ASSERT_GT(pt_ref.size(), 300u) << "a crumpled sheet has many pairs";
    ASSERT_GT(ee_ref.size(), 1000u);
    EXPECT_EQ(pt.size(), pt_ref.size()) << "seed " << seed;  // no pair twice
    EXPECT_EQ(ee.size(), ee_ref.size()) << "seed " << seed;
    EXPECT_EQ(sorted(pt), pt_ref) << "seed " << seed;
    EXPECT_EQ(sorted(ee), ee_ref) << "seed " << seed;
    overlapping_primitive_pairs(mesh.triangles(), mesh.edges(), owners, b.node, b.edge,
                                b.triangle, pt2, ee2, &lanes);
    EXPECT_EQ(pt2, pt) << "seed " << seed;  // same order too
    EXPECT_EQ(ee2, ee) << "seed " << seed;
  }
}

TEST(PrimitivePairs, BoxesThatBreakTheOwnershipRuleOrTheCountsAreNamed) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 4, 4);
  const PrimitiveOwners owners(mesh);
  const Eigen::VectorXd x = crumple(mesh, 5, 1e-3);
  const auto expect_named = [&](const Boxes& b, const std::string& field) {
    Pairs pt, ee;
    try {
      overlapping_primitive_pairs(mesh.triangles(), mesh.edges(), owners, b.node, b.edge,
                                  b.triangle, pt, ee, nullptr);
      ADD_FAILURE() << "expected InvalidInput naming " << field;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Boxes b = boxes_of(mesh, x, 1e-3);
  b.node[5].inflate(1e-3);  // now larger than its owner's box
  expect_named(b, "node_box[5]");
  b = boxes_of(mesh, x, 1e-3);
  b.edge.pop_back();
  expect_named(b, "edge_box");
}
