#include "fabricdrape/collision/self_intersection.hpp"

// No Simbody header here: CGAL's internal assertions off (see triangle_mesh_tree.cpp).
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <cmath>
#include <string>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Segment = K::Segment_3;

}  // namespace

std::vector<std::pair<int, int>> self_intersecting_triangle_pairs(const Eigen::MatrixX3d& V,
                                                                  const Eigen::MatrixX3i& F) {
  ViolationList vl("self_intersecting_triangle_pairs");
  int bad = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((F(f, k) < 0 || F(f, k) >= V.rows()) && bad++ < 10)
        vl.add("F(" + std::to_string(f) + ", " + std::to_string(k) + ")", std::to_string(F(f, k)),
               "must be a node index in [0, " + std::to_string(V.rows()) + ")");
  if (!V.allFinite()) vl.add("V", "non-finite coordinates", "must be finite (m)");
  vl.throw_if_any();

  const int nf = static_cast<int>(F.rows());
  std::vector<Point> P(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) P[i] = Point(V(i, 0), V(i, 1), V(i, 2));
  std::vector<Aabb> boxes(nf);
  std::vector<char> degenerate(nf, 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) boxes[f].extend(V.row(F(f, k)).transpose());
    degenerate[f] = CGAL::collinear(P[F(f, 0)], P[F(f, 1)], P[F(f, 2)]) ? 1 : 0;
  }
  std::vector<std::pair<int, int>> cand, out;
  overlapping_box_pairs(boxes, cand);
  for (const auto& [f, g] : cand) {
    if (degenerate[f] || degenerate[g]) continue;
    int shared = 0, sf = -1, sg = -1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (F(f, i) == F(g, j)) {
          ++shared;
          sf = i;
          sg = j;
        }
    if (shared >= 2) continue;
    const Triangle Tf(P[F(f, 0)], P[F(f, 1)], P[F(f, 2)]), Tg(P[F(g, 0)], P[F(g, 1)], P[F(g, 2)]);
    bool hit;
    if (shared == 0) {
      hit = CGAL::do_intersect(Tf, Tg);
    } else {
      // Edges opposite the shared node.
      const Segment of(P[F(f, (sf + 1) % 3)], P[F(f, (sf + 2) % 3)]);
      const Segment og(P[F(g, (sg + 1) % 3)], P[F(g, (sg + 2) % 3)]);
      hit = CGAL::do_intersect(of, Tg) || CGAL::do_intersect(og, Tf);
    }
    if (hit) out.emplace_back(std::min(f, g), std::max(f, g));
  }
  return out;
}

int count_self_intersections(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  return static_cast<int>(self_intersecting_triangle_pairs(V, F).size());
}

int count_self_intersections(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != 3 * mesh.num_nodes())
    throw InvalidInput("count_self_intersections",
                       {{"x", "size " + std::to_string(x.size()),
                         "must be 3 * #V = " + std::to_string(3 * mesh.num_nodes())}});
  Eigen::MatrixX3d V(mesh.num_nodes(), 3);
  for (int i = 0; i < mesh.num_nodes(); ++i) V.row(i) = x.segment<3>(3 * i).transpose();
  return count_self_intersections(V, mesh.triangles());
}

}  // namespace fabricdrape
