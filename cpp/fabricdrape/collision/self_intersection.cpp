#include "fabricdrape/collision/self_intersection.hpp"

#include <cmath>
#include <string>

#include "fabricdrape/collision/cgal_triangles.hpp"

namespace fabricdrape {

std::vector<std::pair<int, int>> self_intersecting_triangle_pairs(const Eigen::MatrixX3d& V,
                                                                  const Eigen::MatrixX3i& F) {
  ViolationList vl("self_intersecting_triangle_pairs");
  detail::check_triangle_mesh(vl, "", "node", V, F);
  vl.throw_if_any();

  const detail::CgalTriangles T(V, F);
  std::vector<std::pair<int, int>> cand, out;
  overlapping_box_pairs(T.box, cand);
  for (const auto& [f, g] : cand) {
    if (T.degenerate[f] || T.degenerate[g]) continue;
    int shared = 0, sf = -1, sg = -1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (F(f, i) == F(g, j)) {
          ++shared;
          sf = i;
          sg = j;
        }
    if (shared >= 2) continue;
    const auto &Tf = T.tri[f], &Tg = T.tri[g];
    bool hit;
    if (shared == 0) {
      hit = CGAL::do_intersect(Tf, Tg);
    } else {
      // Edges opposite the shared node.
      using Segment = detail::ExactKernel::Segment_3;
      const Segment of(Tf.vertex((sf + 1) % 3), Tf.vertex((sf + 2) % 3));
      const Segment og(Tg.vertex((sg + 1) % 3), Tg.vertex((sg + 2) % 3));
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
