// See contact_points.hpp.
#include "fabricdrape/contact/contact_points.hpp"

#include <cmath>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/mesh_shape.hpp"

namespace fabricdrape {
namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Samples of the segment a -> b (endpoint b excluded when `open_end`), at most `spacing` apart.
void sample_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing,
                    bool open_end, std::vector<Eigen::Vector3d>& out) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int k = 0; k <= n - (open_end ? 1 : 0); ++k) out.push_back(a + (b - a) * (double(k) / n));
}

Points to_matrix(const std::vector<Eigen::Vector3d>& p) {
  Points out(static_cast<Eigen::Index>(p.size()), 3);
  for (size_t k = 0; k < p.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = p[k].transpose();
  return out;
}

}  // namespace

Points contact_points_S(const ShapeGeometry& geometry, double spacing_m) {
  if (!(spacing_m > 0) || !std::isfinite(spacing_m))
    throw InvalidInput("contact_points_S",
                       {{"spacing_m", format_number(spacing_m), "must be finite and > 0"}});
  if (const auto* mesh = std::get_if<MeshShape>(&geometry)) return mesh->tree().V();
  std::vector<Eigen::Vector3d> p;
  if (const auto* c = std::get_if<Cylinder>(&geometry)) {
    // Rims: circles of radius r at y = +-h (axis local y, obstacle_shape.hpp), as polygons
    // whose chords are at most spacing long.
    const int n = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * c->radius_m / spacing_m)));
    for (double y : {c->half_height_m, -c->half_height_m})
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * M_PI * k / n;
        p.emplace_back(c->radius_m * std::cos(a), y, c->radius_m * std::sin(a));
      }
  } else if (const auto* b = std::get_if<Box>(&geometry)) {
    const Eigen::Vector3d h = b->half_extents_m;
    // The 12 edges: along each axis i, the 4 edges at (+-h_j, +-h_k); corners once each
    // (every edge but its end corner, and the end corners from the edges along x only once).
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      for (double sj : {-1.0, 1.0})
        for (double sk : {-1.0, 1.0}) {
          Eigen::Vector3d a, e;
          a(i) = -h(i), e(i) = h(i);
          a(j) = e(j) = sj * h(j);
          a(k) = e(k) = sk * h(k);
          // Corners belong to the edges along x (i = 0), with both ends.
          if (i == 0) {
            sample_segment(a, e, spacing_m, false, p);
          } else {
            std::vector<Eigen::Vector3d> q;
            sample_segment(a, e, spacing_m, false, q);
            p.insert(p.end(), q.begin() + 1, q.end() - 1);
          }
        }
    }
  }
  return to_matrix(p);
}

}  // namespace fabricdrape
