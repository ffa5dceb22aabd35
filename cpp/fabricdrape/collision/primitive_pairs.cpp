#include "fabricdrape/collision/primitive_pairs.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {

PrimitiveOwners::PrimitiveOwners(const ClothMesh& mesh) {
  const Eigen::MatrixX3i& F = mesh.triangles();
  const Eigen::MatrixX3i& FE = mesh.triangle_edges();
  const int nv = mesh.num_nodes(), ne = mesh.num_edges(), nf = static_cast<int>(F.rows());
  std::vector<int> node_owner(nv, -1), edge_owner(ne, -1);
  for (int f = nf - 1; f >= 0; --f)  // downwards: the lowest-numbered triangle wins
    for (int k = 0; k < 3; ++k) {
      node_owner[F(f, k)] = f;
      edge_owner[FE(f, k)] = f;
    }
  const auto group = [nf](const std::vector<int>& owner, std::vector<int>& start,
                          std::vector<int>& item) {
    start.assign(nf + 1, 0);
    for (int o : owner)
      if (o >= 0) ++start[o + 1];
    for (int f = 0; f < nf; ++f) start[f + 1] += start[f];
    item.resize(start[nf]);
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < owner.size(); ++i)
      if (owner[i] >= 0) item[fill[owner[i]]++] = static_cast<int>(i);
  };
  group(node_owner, node_start, node);
  group(edge_owner, edge_start, edge);
}

namespace {

// Aabb::overlaps() without its emptiness tests: check_boxes() refuses empty node and edge
// boxes, and the broad phase reports no empty triangle box.
bool meet(const Aabb& a, const Aabb& b) {
  return a.lo.x() <= b.hi.x() && b.lo.x() <= a.hi.x() && a.lo.y() <= b.hi.y() &&
         b.lo.y() <= a.hi.y() && a.lo.z() <= b.hi.z() && b.lo.z() <= a.hi.z();
}

void check_boxes(const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E,
                 const PrimitiveOwners& owners, const std::vector<Aabb>& node_box,
                 const std::vector<Aabb>& edge_box, const std::vector<Aabb>& triangle_box) {
  const char* where = "overlapping_primitive_pairs";
  ViolationList vl(where);
  if (triangle_box.size() != static_cast<size_t>(F.rows()))
    vl.add("triangle_box", "size " + std::to_string(triangle_box.size()),
           "must have one box per triangle (" + std::to_string(F.rows()) + ")");
  if (edge_box.size() != static_cast<size_t>(E.rows()))
    vl.add("edge_box", "size " + std::to_string(edge_box.size()),
           "must have one box per edge (" + std::to_string(E.rows()) + ")");
  if (owners.node_start.size() != static_cast<size_t>(F.rows()) + 1 ||
      owners.edge_start.size() != static_cast<size_t>(F.rows()) + 1)
    vl.add("owners", "for " + std::to_string(owners.node_start.size() - 1) + " triangles",
           "must be built from this mesh (" + std::to_string(F.rows()) + " triangles)");
  const size_t nv = owners.node.size();
  if (node_box.size() != nv)
    vl.add("node_box", "size " + std::to_string(node_box.size()),
           "must have one box per node (" + std::to_string(nv) + ")");
  vl.throw_if_any();
  const auto fail = [&](const std::string& field, const char* value, const std::string& rule) {
    throw InvalidInput(where, {{field, value, rule}});
  };
  for (size_t i = 0; i < node_box.size(); ++i)
    if (node_box[i].empty())
      fail("node_box[" + std::to_string(i) + "]", "empty", "must hold its node");
  for (size_t i = 0; i < edge_box.size(); ++i)
    if (edge_box[i].empty())
      fail("edge_box[" + std::to_string(i) + "]", "empty", "must hold its edge");
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Aabb& t = triangle_box[f];
    for (int p = owners.node_start[f]; p < owners.node_start[f + 1]; ++p)
      if (!t.contains(node_box[owners.node[p]]))
        fail("node_box[" + std::to_string(owners.node[p]) + "]", "outside its owner's",
             "must lie in triangle_box[" + std::to_string(f) + "] (its owner)");
    for (int p = owners.edge_start[f]; p < owners.edge_start[f + 1]; ++p)
      if (!t.contains(edge_box[owners.edge[p]]))
        fail("edge_box[" + std::to_string(owners.edge[p]) + "]", "outside its owner's",
             "must lie in triangle_box[" + std::to_string(f) + "] (its owner)");
  }
}

}  // namespace

// Measured on Example 1's 50 x 50 cloth (2,500 nodes, 4,802 triangles, 7,203 edges, boxes
// inflated by 3.25 mm: the self-contact Verlet list's) at 0.3, 0.6 and 2.0 s of the drape,
// one thread: 3.9, 6.6 and 5.3 ms, against 8.0, 12.7 and 10.2 ms for the two broad phases
// over nodes x triangles and edges x edges (the same 14,360, 20,299 and 11,599 pairs).
// 40,000-47,000 triangle pairs meet, 29,000 of them neighbours sharing a node.
void overlapping_primitive_pairs(const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E,
                                 const PrimitiveOwners& owners,
                                 const std::vector<Aabb>& node_box,
                                 const std::vector<Aabb>& edge_box,
                                 const std::vector<Aabb>& triangle_box,
                                 std::vector<std::array<int, 2>>& point_triangle,
                                 std::vector<std::array<int, 2>>& edge_edge, TaskPair* lanes) {
  check_boxes(F, E, owners, node_box, edge_box, triangle_box);
  point_triangle.clear();
  edge_edge.clear();
  std::array<std::vector<std::pair<int, int>>, 2> triangle_pairs;
  std::array<std::vector<std::array<int, 2>>, 2> pt, ee;
  // The nodes owned by triangle a against triangle b.
  const auto nodes_against = [&](int a, int b, std::vector<std::array<int, 2>>& out) {
    for (int p = owners.node_start[a]; p < owners.node_start[a + 1]; ++p) {
      const int v = owners.node[p];
      if (F(b, 0) != v && F(b, 1) != v && F(b, 2) != v && meet(node_box[v], triangle_box[b]))
        out.push_back({v, b});
    }
  };
  const auto pairs_of = [&](int half) {
    for (const auto& [a, b] : triangle_pairs[half]) {
      nodes_against(a, b, pt[half]);
      nodes_against(b, a, pt[half]);
      for (int p = owners.edge_start[a]; p < owners.edge_start[a + 1]; ++p) {
        const int e = owners.edge[p], e0 = E(e, 0), e1 = E(e, 1);
        for (int q = owners.edge_start[b]; q < owners.edge_start[b + 1]; ++q) {
          const int g = owners.edge[q], g0 = E(g, 0), g1 = E(g, 1);
          if (e0 != g0 && e0 != g1 && e1 != g0 && e1 != g1 && meet(edge_box[e], edge_box[g]))
            ee[half].push_back({std::min(e, g), std::max(e, g)});
        }
      }
    }
  };
  overlapping_box_pairs(triangle_box, triangle_pairs, lanes);
  run_pair(lanes, [&] { pairs_of(0); }, [&] { pairs_of(1); });
  for (int h = 0; h < 2; ++h) {
    point_triangle.insert(point_triangle.end(), pt[h].begin(), pt[h].end());
    edge_edge.insert(edge_edge.end(), ee[h].begin(), ee[h].end());
  }
}

}  // namespace fabricdrape
