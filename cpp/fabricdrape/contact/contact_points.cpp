// See contact_points.hpp.
#include "fabricdrape/contact/contact_points.hpp"

#include <cmath>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/mesh_shape.hpp"

namespace fabricdrape {
namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Appends the chain a -> b sampled at most `spacing` apart to `f`: the interior samples as new
// points, and the segments between consecutive ones, with a and b given as point indices.
void chain(int a, int b, double spacing, std::vector<Eigen::Vector3d>& p,
           std::vector<Eigen::Vector2i>& e) {
  const Eigen::Vector3d A = p[static_cast<size_t>(a)], B = p[static_cast<size_t>(b)];
  const int n = std::max(1, static_cast<int>(std::ceil((B - A).norm() / spacing)));
  int prev = a;
  for (int k = 1; k < n; ++k) {
    p.push_back(A + (B - A) * (double(k) / n));
    const int at = static_cast<int>(p.size()) - 1;
    e.emplace_back(prev, at);
    prev = at;
  }
  e.emplace_back(prev, b);
}

Points to_matrix(const std::vector<Eigen::Vector3d>& p) {
  Points out(static_cast<Eigen::Index>(p.size()), 3);
  for (size_t k = 0; k < p.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = p[k].transpose();
  return out;
}

}  // namespace

ContactFeatures contact_features_S(const ShapeGeometry& geometry, double spacing_m) {
  if (!(spacing_m > 0) || !std::isfinite(spacing_m))
    throw InvalidInput("contact_points_S",
                       {{"spacing_m", format_number(spacing_m), "must be finite and > 0"}});
  ContactFeatures f;
  if (const auto* mesh = std::get_if<MeshShape>(&geometry)) {
    f.points = mesh->tree().V();
    f.edges = mesh->tree().edges();
    return f;
  }
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Vector2i> e;
  if (const auto* c = std::get_if<Cylinder>(&geometry)) {
    // Rims: circles of radius r at y = +-h (axis local y, obstacle_shape.hpp), as closed
    // polygons whose chords are at most spacing long.
    const int n = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * c->radius_m / spacing_m)));
    for (double y : {c->half_height_m, -c->half_height_m}) {
      const int first = static_cast<int>(p.size());
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * M_PI * k / n;
        p.emplace_back(c->radius_m * std::cos(a), y, c->radius_m * std::sin(a));
        e.emplace_back(first + k, first + (k + 1) % n);
      }
    }
  } else if (const auto* b = std::get_if<Box>(&geometry)) {
    const Eigen::Vector3d h = b->half_extents_m;
    // The 8 corners first (index 4 bx + 2 by + bz for the signs (-1)^(1 - b)), then the
    // interior samples of the 12 edges, each edge a chain between its two corners.
    for (int k = 0; k < 8; ++k)
      p.emplace_back((k & 4 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(), (k & 1 ? 1 : -1) * h.z());
    const int bit[3] = {4, 2, 1};
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      for (int sj = 0; sj < 2; ++sj)
        for (int sk = 0; sk < 2; ++sk) {
          const int lo = sj * bit[j] + sk * bit[k];  // the corner at -h(i); +bit[i] at +h(i)
          chain(lo, lo + bit[i], spacing_m, p, e);
        }
    }
  }
  f.points = to_matrix(p);
  f.edges.resize(static_cast<Eigen::Index>(e.size()), 2);
  for (size_t k = 0; k < e.size(); ++k) f.edges.row(static_cast<Eigen::Index>(k)) = e[k].transpose();
  return f;
}

Points contact_points_S(const ShapeGeometry& geometry, double spacing_m) {
  return contact_features_S(geometry, spacing_m).points;
}

}  // namespace fabricdrape
