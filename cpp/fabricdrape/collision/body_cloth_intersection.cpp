#include "fabricdrape/collision/body_cloth_intersection.hpp"

#include <algorithm>

#include "fabricdrape/collision/cgal_triangles.hpp"

namespace fabricdrape {

std::vector<std::pair<int, int>> body_cloth_intersections(const Eigen::MatrixX3d& body_V,
                                                          const Eigen::MatrixX3i& body_F,
                                                          const Eigen::MatrixX3d& cloth_V,
                                                          const Eigen::MatrixX3i& cloth_F) {
  ViolationList vl("body_cloth_intersections");
  detail::check_triangle_mesh(vl, "body_", "vertex", body_V, body_F);
  detail::check_triangle_mesh(vl, "cloth_", "vertex", cloth_V, cloth_F);
  vl.throw_if_any();
  const detail::CgalTriangles body(body_V, body_F), cloth(cloth_V, cloth_F);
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
