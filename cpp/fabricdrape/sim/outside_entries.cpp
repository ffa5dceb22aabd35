#include "fabricdrape/sim/outside_entries.hpp"

#include <vector>

namespace fabricdrape {

void add_on_union(const Eigen::SparseMatrix<double>& P, Eigen::SparseMatrix<double>& M) {
  using Index = Eigen::SparseMatrix<double>::StorageIndex;
  const Index n = static_cast<Index>(M.outerSize());
  Eigen::SparseMatrix<double> R(M.rows(), M.cols());
  R.resizeNonZeros(M.nonZeros() + P.nonZeros());  // an upper bound, trimmed below
  Index* ro = R.outerIndexPtr();
  Index* ri = R.innerIndexPtr();
  double* rv = R.valuePtr();
  const Index *mo = M.outerIndexPtr(), *mi = M.innerIndexPtr();
  const Index *po = P.outerIndexPtr(), *pi = P.innerIndexPtr();
  const double *mv = M.valuePtr(), *pv = P.valuePtr();
  Index k = 0;
  ro[0] = 0;
  for (Index j = 0; j < n; ++j) {
    Index a = mo[j], b = po[j];
    const Index ae = mo[j + 1], be = po[j + 1];
    while (a < ae && b < be) {
      if (mi[a] < pi[b]) {
        ri[k] = mi[a];
        rv[k++] = mv[a++];
      } else if (pi[b] < mi[a]) {
        ri[k] = pi[b];
        rv[k++] = pv[b++];
      } else {
        ri[k] = mi[a];
        rv[k++] = mv[a++] + pv[b++];
      }
    }
    for (; a < ae; ++a, ++k) {
      ri[k] = mi[a];
      rv[k] = mv[a];
    }
    for (; b < be; ++b, ++k) {
      ri[k] = pi[b];
      rv[k] = pv[b];
    }
    ro[j + 1] = k;
  }
  R.resizeNonZeros(k);
  M.swap(R);
}

void add_outside_entries(const Triplets& k_outside, const Triplets& c_outside,
                         Eigen::SparseMatrix<double>& K, Eigen::SparseMatrix<double>& C) {
  if (k_outside.empty() && c_outside.empty()) return;
  // The symmetric part of one list: setFromTriplets sums the halves (S + S^T) / 2.
  const auto symmetric_part = [&](const Triplets& own) {
    Triplets t;
    t.reserve(2 * own.size());
    for (const auto& e : own) {
      t.emplace_back(e.row(), e.col(), 0.5 * e.value());
      t.emplace_back(e.col(), e.row(), 0.5 * e.value());
    }
    Eigen::SparseMatrix<double> S(K.rows(), K.cols());
    S.setFromTriplets(t.begin(), t.end());
    return S;
  };
  const auto zeros_like = [](Eigen::SparseMatrix<double> S) {
    S.coeffs().setZero();
    return S;
  };
  // Each gets the other's pattern as explicit zeros (small matrices), then goes into its
  // big one: K and C leave with one pattern.
  Eigen::SparseMatrix<double> SK = symmetric_part(k_outside), SC = symmetric_part(c_outside);
  add_on_union(zeros_like(SC), SK);
  add_on_union(zeros_like(SK), SC);
  add_on_union(SK, K);
  add_on_union(SC, C);
}

}  // namespace fabricdrape
