// The point-triangle and edge-edge candidate pairs of a cloth from one broad phase over its
// triangles.
//
// Every node and every edge is owned by one triangle that contains it (the lowest-numbered
// one). When the boxes of nodes, edges and triangles are built from the same positions with
// the same inflation, a node's or an edge's box lies inside its owner's, so two primitives
// whose boxes overlap have owners whose boxes overlap. One box self-intersection over the #F
// triangles (CGAL, box_broad_phase.hpp) therefore finds every such pair: for each overlapping
// triangle pair (A, B), the nodes owned by A against triangle B, those owned by B against A,
// and the edges owned by A against those owned by B, each kept when its own two boxes
// overlap. A primitive has one owner, so each pair comes from one triangle pair and is
// reported once; the result is the same set as two broad phases over nodes x triangles and
// edges x edges, at a fraction of their cost (measured in primitive_pairs.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/collision/box_broad_phase.hpp"

namespace fabricdrape {

class TaskPair;

/// The nodes and edges each triangle owns (the header comment), from the mesh's topology
/// (a ClothMesh has every node in some triangle).
struct PrimitiveOwners {
  explicit PrimitiveOwners(const ClothMesh& mesh);

  /// Nodes owned by triangle f: node[node_start[f] .. node_start[f + 1]) (#F + 1 offsets).
  std::vector<int> node_start, node;
  /// Edges owned by triangle f: edge[edge_start[f] .. edge_start[f + 1]).
  std::vector<int> edge_start, edge;
};

/// Candidate pairs of a cloth with triangles F (#F x 3) and edges E (#E x 2) whose boxes
/// overlap (closed boxes, touching counts): `point_triangle` gets (node v, triangle f) with
/// node_box[v] meeting triangle_box[f] and v not a corner of f, `edge_edge` gets (a, b),
/// a < b, with edge_box[a] meeting edge_box[b] and no node in common. Both are cleared
/// first; their order depends on the boxes alone, not on `lanes` (the two halves of the
/// triangle broad phase and their pairs run side by side when it has a helper). Every
/// triangle box must contain the boxes of its corners and edges (built from the same points
/// with the same inflation); throws InvalidInput naming the first one that does not, or for
/// box counts that do not match the mesh.
void overlapping_primitive_pairs(const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E,
                                 const PrimitiveOwners& owners,
                                 const std::vector<Aabb>& node_box,
                                 const std::vector<Aabb>& edge_box,
                                 const std::vector<Aabb>& triangle_box,
                                 std::vector<std::array<int, 2>>& point_triangle,
                                 std::vector<std::array<int, 2>>& edge_edge, TaskPair* lanes);

}  // namespace fabricdrape
