#include "fabricdrape/collision/pseudo_normals.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace fabricdrape {

namespace {

// Interior angle at corner o of the triangle (o, p, q), robust near 0 and pi (atan2 form).
double corner_angle(const Eigen::Vector3d& o, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = p - o, w = q - o;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

void normalize_rows(Eigen::MatrixX3d& M) {
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    const double n = M.row(i).norm();
    if (n > 0.0) M.row(i) /= n;
  }
}

}  // namespace

PseudoNormals compute_pseudo_normals(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  PseudoNormals pn;
  const Eigen::Index nf = F.rows();
  pn.face.setZero(nf, 3);
  pn.vertex.setZero(V.rows(), 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0.0)) continue;
    const Eigen::Vector3d u = n / len;
    pn.face.row(f) = u;
    pn.vertex.row(F(f, 0)) += corner_angle(a, b, c) * u;
    pn.vertex.row(F(f, 1)) += corner_angle(b, c, a) * u;
    pn.vertex.row(F(f, 2)) += corner_angle(c, a, b) * u;
  }
  normalize_rows(pn.vertex);

  // Edges: sort (lo, hi, face, corner) records, one per face corner's opposite edge.
  struct Rec {
    int lo, hi, f, k;
  };
  std::vector<Rec> recs;
  recs.reserve(3 * nf);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, (k + 1) % 3), j = F(f, (k + 2) % 3);
      recs.push_back({std::min(i, j), std::max(i, j), static_cast<int>(f), k});
    }
  std::sort(recs.begin(), recs.end(), [](const Rec& x, const Rec& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
  });
  int ne = 0;
  for (size_t i = 0; i < recs.size(); ++i)
    if (i == 0 || recs[i].lo != recs[i - 1].lo || recs[i].hi != recs[i - 1].hi) ++ne;
  pn.edges.resize(ne, 2);
  pn.edge.setZero(ne, 3);
  pn.triangle_edges.resize(nf, 3);
  int e = -1;
  for (size_t i = 0; i < recs.size(); ++i) {
    if (i == 0 || recs[i].lo != recs[i - 1].lo || recs[i].hi != recs[i - 1].hi) {
      ++e;
      pn.edges(e, 0) = recs[i].lo;
      pn.edges(e, 1) = recs[i].hi;
    }
    pn.triangle_edges(recs[i].f, recs[i].k) = e;
    pn.edge.row(e) += pn.face.row(recs[i].f);
  }
  normalize_rows(pn.edge);
  return pn;
}

}  // namespace fabricdrape
