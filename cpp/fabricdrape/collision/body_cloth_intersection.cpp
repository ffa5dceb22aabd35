#include "fabricdrape/collision/body_cloth_intersection.hpp"

// No Simbody header here: CGAL's internal assertions off (see triangle_mesh_tree.cpp).
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <string>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;

void check_mesh(ViolationList& vl, const std::string& name, const Eigen::MatrixX3d& V,
                const Eigen::MatrixX3i& F) {
  int bad = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((F(f, k) < 0 || F(f, k) >= V.rows()) && bad++ < 10)
        vl.add(name + "_F(" + std::to_string(f) + ", " + std::to_string(k) + ")",
               std::to_string(F(f, k)),
               "must be a vertex index in [0, " + std::to_string(V.rows()) + ")");
  if (!V.allFinite()) vl.add(name + "_V", "non-finite coordinates", "must be finite (m)");
}

// The mesh's triangles as CGAL triangles with their boxes; collinear ones flagged.
struct Triangles {
  std::vector<Triangle> tri;
  std::vector<Aabb> box;
  std::vector<char> degenerate;
};
Triangles triangles(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  Triangles t;
  const auto n = static_cast<size_t>(F.rows());
  t.tri.reserve(n);
  t.box.resize(n);
  t.degenerate.resize(n);
  for (size_t f = 0; f < n; ++f) {
    Point p[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d q = V.row(F(static_cast<Eigen::Index>(f), k)).transpose();
      p[k] = Point(q.x(), q.y(), q.z());
      t.box[f].extend(q);
    }
    t.tri.emplace_back(p[0], p[1], p[2]);
    t.degenerate[f] = CGAL::collinear(p[0], p[1], p[2]) ? 1 : 0;
  }
  return t;
}

}  // namespace

std::vector<std::pair<int, int>> body_cloth_intersections(const Eigen::MatrixX3d& body_V,
                                                          const Eigen::MatrixX3i& body_F,
                                                          const Eigen::MatrixX3d& cloth_V,
                                                          const Eigen::MatrixX3i& cloth_F) {
  ViolationList vl("body_cloth_intersections");
  check_mesh(vl, "body", body_V, body_F);
  check_mesh(vl, "cloth", cloth_V, cloth_F);
  vl.throw_if_any();
  const Triangles body = triangles(body_V, body_F), cloth = triangles(cloth_V, cloth_F);
  std::vector<std::pair<int, int>> cand, out;
  overlapping_box_pairs(body.box, cloth.box, cand);
  for (const auto& [b, c] : cand) {
    if (body.degenerate[b] || cloth.degenerate[c]) continue;
    if (CGAL::do_intersect(body.tri[b], cloth.tri[c])) out.emplace_back(b, c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fabricdrape
