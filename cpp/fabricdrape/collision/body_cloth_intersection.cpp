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

std::vector<std::pair<int, int>> segment_cloth_intersections(const Eigen::MatrixX3d& P,
                                                             const Eigen::MatrixX2i& E,
                                                             const Eigen::MatrixX3d& cloth_V,
                                                             const Eigen::MatrixX3i& cloth_F) {
  ViolationList vl("segment_cloth_intersections");
  int bad = 0;
  for (Eigen::Index q = 0; q < E.rows(); ++q)
    for (int k = 0; k < 2; ++k)
      if ((E(q, k) < 0 || E(q, k) >= P.rows()) && bad++ < 10)
        vl.add("E(" + std::to_string(q) + ", " + std::to_string(k) + ")", std::to_string(E(q, k)),
               "must be a point index in [0, " + std::to_string(P.rows()) + ")");
  if (!P.allFinite()) vl.add("P", "non-finite coordinates", "must be finite (m)");
  detail::check_triangle_mesh(vl, "cloth_", "vertex", cloth_V, cloth_F);
  vl.throw_if_any();
  const detail::CgalTriangles cloth(cloth_V, cloth_F);
  std::vector<detail::ExactKernel::Segment_3> seg;
  std::vector<Aabb> box(static_cast<size_t>(E.rows()));
  for (Eigen::Index q = 0; q < E.rows(); ++q) {
    const Eigen::Vector3d a = P.row(E(q, 0)).transpose(), b = P.row(E(q, 1)).transpose();
    box[static_cast<size_t>(q)].extend(a);
    box[static_cast<size_t>(q)].extend(b);
    seg.emplace_back(detail::ExactKernel::Point_3(a.x(), a.y(), a.z()),
                     detail::ExactKernel::Point_3(b.x(), b.y(), b.z()));
  }
  std::vector<std::pair<int, int>> cand, out;
  overlapping_box_pairs(box, cloth.box, cand);
  for (const auto& [q, c] : cand) {
    if (cloth.degenerate[c] || seg[static_cast<size_t>(q)].is_degenerate()) continue;
    if (CGAL::do_intersect(seg[static_cast<size_t>(q)], cloth.tri[c])) out.emplace_back(q, c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fabricdrape
