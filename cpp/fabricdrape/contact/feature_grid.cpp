// See feature_grid.hpp.
#include "fabricdrape/contact/feature_grid.hpp"

#include <limits>

namespace fabricdrape {

GridLayout GridLayout::fit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double n,
                           double mean_m, double min_cell_m) {
  GridLayout g;
  g.lo = lo;
  const Eigen::Vector3d ext = hi - lo;
  // Each side padded by the smallest cell so flat or collinear feature sets get a volume.
  const Eigen::Vector3d padded = ext.array() + std::max(min_cell_m, 1e-6);
  double h = std::max({std::cbrt(padded.prod() / n), min_cell_m, mean_m});
  const auto cells = [&](double c) {
    double m = 1.0;
    for (int k = 0; k < 3; ++k) m *= std::floor(ext[k] / c) + 1.0;
    return m;
  };
  while (cells(h) > 2.0 * n + 8.0) h *= 1.25;
  g.h = h;
  for (int k = 0; k < 3; ++k) g.dims[k] = static_cast<int>(std::floor(ext[k] / h)) + 1;
  return g;
}

PointGrid::PointGrid(const Points& P, double min_cell_m) {
  const int np = static_cast<int>(P.rows());
  if (np == 0) return;
  layout_ = GridLayout::fit(P.colwise().minCoeff().transpose(), P.colwise().maxCoeff().transpose(),
                            np, 0.0, min_cell_m);
  const size_t nc = layout_.num_cells();
  // Counting sort of the points by cell.
  std::vector<int> cell_of(static_cast<size_t>(np));
  cell_start_.assign(nc + 1, 0);
  for (int j = 0; j < np; ++j) {
    int c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = std::min(layout_.dims[k] - 1,
                      static_cast<int>(std::floor((P(j, k) - layout_.lo[k]) / layout_.h)));
    cell_of[j] = layout_.cell(c[0], c[1], c[2]);
    ++cell_start_[cell_of[j] + 1];
  }
  for (size_t c = 0; c < nc; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  cell_point_.resize(static_cast<size_t>(np));
  cell_xyz_.resize(3 * static_cast<size_t>(np));
  for (int j = 0; j < np; ++j) {
    const int at = fill[cell_of[j]]++;
    cell_point_[at] = j;
    for (int k = 0; k < 3; ++k) cell_xyz_[3 * static_cast<size_t>(at) + k] = P(j, k);
  }
}

SegmentGrid::SegmentGrid(const Points& P, const Eigen::MatrixX2i& E, double min_cell_m) {
  const int nq = static_cast<int>(E.rows());
  box_lo_.resize(nq, 3);
  box_hi_.resize(nq, 3);
  std::vector<int> live;  // segments of positive length
  double total = 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int q = 0; q < nq; ++q) {
    const Eigen::RowVector3d a = P.row(E(q, 0)), b = P.row(E(q, 1));
    box_lo_.row(q) = a.cwiseMin(b);
    box_hi_.row(q) = a.cwiseMax(b);
    const double L = (b - a).norm();
    if (!(L > 0)) continue;
    live.push_back(q);
    total += L;
    lo = lo.cwiseMin(box_lo_.row(q).transpose());
    hi = hi.cwiseMax(box_hi_.row(q).transpose());
  }
  if (live.empty()) return;
  const double n = static_cast<double>(live.size());
  layout_ = GridLayout::fit(lo, hi, n, total / n, min_cell_m);
  const size_t nc = layout_.num_cells();
  // Two passes of a counting sort: count the cells each segment's box meets, then fill.
  cell_start_.assign(nc + 1, 0);
  std::vector<int> fill;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (size_t c = 0; c < nc; ++c) cell_start_[c + 1] += cell_start_[c];
      fill.assign(cell_start_.begin(), cell_start_.end() - 1);
      cell_seg_.resize(static_cast<size_t>(cell_start_[nc]));
    }
    for (int q : live)
      layout_.for_each_cell(box_lo_.row(q).transpose(), box_hi_.row(q).transpose(), [&](int c) {
        if (pass == 0)
          ++cell_start_[c + 1];
        else
          cell_seg_[static_cast<size_t>(fill[c]++)] = q;
      });
  }
}

}  // namespace fabricdrape
