#include "fabricdrape/collision/point_triangle.hpp"

#include <Eigen/Geometry>

namespace fabricdrape {

namespace {

// Closest point of segment [a, b] to p as the parameter t in [0, 1] along it.
double segment_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (!(l2 > 0.0)) return 0.0;
  const double t = (p - a).dot(ab) / l2;
  return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

// Point at parameter t on the edge opposite corner `opp` (edges run b->c, c->a, a->b).
PointTriangleClosest on_edge(int opp, double t, const Eigen::Vector3d* corner) {
  const int i = (opp + 1) % 3, j = (opp + 2) % 3;
  PointTriangleClosest r;
  r.barycentric.setZero();
  if (t <= 0.0) {
    r.barycentric[i] = 1.0;
    r.point = corner[i];
    r.feature = MeshFeature::kVertex;
    r.local_index = i;
  } else if (t >= 1.0) {
    r.barycentric[j] = 1.0;
    r.point = corner[j];
    r.feature = MeshFeature::kVertex;
    r.local_index = j;
  } else {
    r.barycentric[i] = 1.0 - t;
    r.barycentric[j] = t;
    r.point = corner[i] + t * (corner[j] - corner[i]);
    r.feature = MeshFeature::kEdge;
    r.local_index = opp;
  }
  return r;
}

PointTriangleClosest degenerate_fallback(const Eigen::Vector3d& p, const Eigen::Vector3d* corner) {
  PointTriangleClosest best{};
  double best_d2 = -1.0;
  for (int opp = 0; opp < 3; ++opp) {
    const int i = (opp + 1) % 3, j = (opp + 2) % 3;
    const PointTriangleClosest r = on_edge(opp, segment_parameter(p, corner[i], corner[j]), corner);
    const double d2 = (p - r.point).squaredNorm();
    if (best_d2 < 0.0 || d2 < best_d2) {
      best = r;
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace

PointTriangleClosest closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b,
                                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d corner[3] = {a, b, c};
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  // Ericson 2005, sec. 5.1.5: test the Voronoi regions of a, b, ab, c, ac, bc, then the face.
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return on_edge(2, 0.0, corner);  // vertex a
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return on_edge(2, 1.0, corner);  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {  // edge ab
    if (!(d1 - d3 > 0.0)) return degenerate_fallback(p, corner);
    return on_edge(2, d1 / (d1 - d3), corner);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return on_edge(1, 0.0, corner);  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {  // edge ac, walked c -> a as the edge opposite b
    if (!(d2 - d6 > 0.0)) return degenerate_fallback(p, corner);
    return on_edge(1, 1.0 - d2 / (d2 - d6), corner);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // edge bc
    const double den = (d4 - d3) + (d5 - d6);
    if (!(den > 0.0)) return degenerate_fallback(p, corner);
    return on_edge(0, (d4 - d3) / den, corner);
  }
  // Inside the face: va + vb + vc = |ab x ac|^2, zero only for a degenerate triangle.
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return degenerate_fallback(p, corner);
  const double v = vb / sum, w = vc / sum;
  PointTriangleClosest r;
  r.barycentric = Eigen::Vector3d(1.0 - v - w, v, w);
  r.point = a + v * ab + w * ac;
  r.feature = MeshFeature::kFace;
  r.local_index = 0;
  return r;
}

}  // namespace fabricdrape
