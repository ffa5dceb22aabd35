#include "fabricdrape/sim/block_pattern.hpp"

#include <algorithm>

namespace fabricdrape {

BlockPattern::BlockPattern(const ClothMesh& mesh) : neighbors_(mesh.num_nodes()) {
  const Eigen::MatrixX3i& F = mesh.triangles();
  for (int i = 0; i < mesh.num_nodes(); ++i) neighbors_[i].push_back(i);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) neighbors_[F(f, a)].push_back(F(f, b));
  for (auto& nb : neighbors_) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
  // Column 3j + c holds, for every neighbour i of j (sorted), rows 3i, 3i + 1, 3i + 2.
  const int nodes = mesh.num_nodes();
  outer_.assign(3 * static_cast<size_t>(nodes) + 1, 0);
  for (int j = 0; j < nodes; ++j)
    for (int c = 0; c < 3; ++c)
      outer_[3 * j + c + 1] = outer_[3 * j + c] + 3 * static_cast<int>(neighbors_[j].size());
  inner_.resize(outer_.back());
  for (int j = 0; j < nodes; ++j)
    for (int c = 0; c < 3; ++c) {
      int k = outer_[3 * j + c];
      for (int i : neighbors_[j])
        for (int r = 0; r < 3; ++r) inner_[k++] = 3 * i + r;
    }
  // The pattern is symmetric (i in N(j) <=> j in N(i)), so every entry has a partner.
  transpose_.resize(inner_.size());
  for (int col = 0; col < 3 * nodes; ++col)
    for (int k = outer_[col]; k < outer_[col + 1]; ++k) transpose_[k] = position(col, inner_[k]);
}

Eigen::Index BlockPattern::position(int r, int c) const {
  const std::vector<int>& nb = neighbors_[c / 3];
  const auto it = std::lower_bound(nb.begin(), nb.end(), r / 3);
  if (it == nb.end() || *it != r / 3) return -1;
  return outer_[c] + 3 * static_cast<Eigen::Index>(it - nb.begin()) + r % 3;
}

bool BlockPattern::assemble(const Triplets& triplets, bool symmetrize,
                            Eigen::SparseMatrix<double>& out) const {
  Cache scratch;
  return assemble(triplets, symmetrize, out, scratch);
}

bool BlockPattern::assemble(const Triplets& triplets, bool symmetrize,
                            Eigen::SparseMatrix<double>& out, Cache& cache,
                            Triplets* outside) const {
  set_zero(out);
  if (!add(triplets, out, cache, outside)) return false;
  if (symmetrize) this->symmetrize(out);
  return true;
}

void BlockPattern::set_zero(Eigen::SparseMatrix<double>& out) const {
  const Eigen::Index n = size();
  const bool same = out.rows() == n && out.cols() == n && out.isCompressed() &&
                    out.nonZeros() == static_cast<Eigen::Index>(inner_.size()) &&
                    std::equal(outer_.begin(), outer_.end(), out.outerIndexPtr());
  if (!same) {
    out.resize(n, n);
    out.resizeNonZeros(static_cast<Eigen::Index>(inner_.size()));
    std::copy(outer_.begin(), outer_.end(), out.outerIndexPtr());
    std::copy(inner_.begin(), inner_.end(), out.innerIndexPtr());
  }
  std::fill(out.valuePtr(), out.valuePtr() + inner_.size(), 0.0);
}

bool BlockPattern::add(const Triplets& triplets, Eigen::SparseMatrix<double>& out,
                       Cache& cache, Triplets* outside) const {
  const Eigen::Index n = size();
  double* v = out.valuePtr();
  const size_t count = triplets.size();
  if (cache.pos.size() < count) {
    cache.row.resize(count, -1);
    cache.col.resize(count, -1);
    cache.pos.resize(count, -1);
  }
  for (size_t i = 0; i < count; ++i) {
    const auto& t = triplets[i];
    if (cache.row[i] != t.row() || cache.col[i] != t.col()) {
      if (t.row() < 0 || t.col() < 0 || t.row() >= n || t.col() >= n) return false;
      const Eigen::Index k = position(t.row(), t.col());
      if (k < 0) {
        if (!outside) return false;
        outside->push_back(t);
        continue;
      }
      cache.row[i] = t.row();
      cache.col[i] = t.col();
      cache.pos[i] = k;
    }
    v[cache.pos[i]] += t.value();
  }
  return true;
}

void BlockPattern::symmetrize(Eigen::SparseMatrix<double>& out) const {
  double* v = out.valuePtr();
  for (size_t k = 0; k < inner_.size(); ++k)
    if (static_cast<Eigen::Index>(k) < transpose_[k]) {  // each pair once
      const double s = 0.5 * (v[k] + v[transpose_[k]]);
      v[k] = v[transpose_[k]] = s;
    }
}

Eigen::Index BlockPattern::block_position(int i, int j) const {
  if (i < 0 || j < 0 || i >= static_cast<int>(neighbors_.size()) ||
      j >= static_cast<int>(neighbors_.size()))
    return -1;
  return position(3 * i, 3 * j);
}

}  // namespace fabricdrape
