#include "fabricdrape/io/mesh_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <vector>

#include "fabricdrape/io/triangle_mesh.hpp"

namespace fabricdrape {

namespace {

struct DirectedEdge {
  int lo, hi;    // the undirected key, lo < hi
  bool forward;  // the face traverses it lo -> hi
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

}  // namespace

MeshCheck check_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  validate_triangle_mesh(V, F, "check_mesh");
  MeshCheck c;
  c.num_vertices = static_cast<int>(V.rows());
  c.num_faces = static_cast<int>(F.rows());

  std::vector<DirectedEdge> edges;
  edges.reserve(3 * F.rows());
  std::vector<int> parent(V.rows());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(V.rows(), 0);

  for (int f = 0; f < c.num_faces; ++f) {
    const int i0 = F(f, 0), i1 = F(f, 1), i2 = F(f, 2);
    const Eigen::Vector3d a = V.row(i0), b = V.row(i1), d = V.row(i2);
    const Eigen::Vector3d n = (b - a).cross(d - a);
    const double twice_area = n.norm();
    c.area += 0.5 * twice_area;
    c.signed_volume += a.dot(b.cross(d)) / 6.0;
    const double longest2 =
        std::max({(b - a).squaredNorm(), (d - b).squaredNorm(), (a - d).squaredNorm()});
    if (i0 == i1 || i1 == i2 || i2 == i0 || 0.5 * twice_area <= 1e-12 * longest2)
      ++c.degenerate_faces;
    const int idx[3] = {i0, i1, i2};
    for (int k = 0; k < 3; ++k) {
      const int p = idx[k], q = idx[(k + 1) % 3];
      used[p] = 1;
      if (p == q) continue;
      edges.push_back({std::min(p, q), std::max(p, q), p < q});
      const int rp = find_root(parent, p), rq = find_root(parent, q);
      if (rp != rq) parent[rp] = rq;
    }
  }

  std::sort(edges.begin(), edges.end(), [](const DirectedEdge& x, const DirectedEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
  });
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const size_t n = j - i;
    ++c.num_edges;
    if (n == 1) ++c.boundary_edges;
    else if (n == 2) c.inconsistent_edges += edges[i].forward == edges[i + 1].forward;
    else ++c.non_manifold_edges;
    i = j;
  }

  for (int v = 0; v < c.num_vertices; ++v) {
    if (!used[v]) ++c.unreferenced_vertices;
    else if (find_root(parent, v) == v) ++c.connected_components;
  }
  c.watertight = c.boundary_edges == 0 && c.non_manifold_edges == 0;
  c.closed_and_oriented = c.watertight && c.inconsistent_edges == 0;
  return c;
}

}  // namespace fabricdrape
