#include "fabricdrape/integrate/reduced_system.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fabricdrape {
namespace detail {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

bool all_finite(const SparseMatrixD& S) {
  const double* v = S.valuePtr();
  const Eigen::Index nnz = S.nonZeros();
  for (Eigen::Index i = 0; i < nnz; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool is_symmetric(const SparseMatrixD& S, double rel_tol) {
  if (S.rows() != S.cols()) return false;
  if (S.nonZeros() == 0) return true;
  const SparseMatrixD T = S.transpose();
  const SparseMatrixD D = S - T;
  double max_s = 0.0, max_d = 0.0;
  for (Eigen::Index i = 0; i < S.nonZeros(); ++i) max_s = std::max(max_s, std::abs(S.valuePtr()[i]));
  for (Eigen::Index i = 0; i < D.nonZeros(); ++i) max_d = std::max(max_d, std::abs(D.valuePtr()[i]));
  return max_d <= rel_tol * max_s;
}

ReducedSystem::ReducedSystem(const Eigen::VectorXd& masses_kg)
    : M_(masses_kg.size(), masses_kg.size()),
      use_block_(masses_kg.size() % 3 == 0),
      z_tmp_(masses_kg.size()) {
  M_.reserve(Eigen::VectorXi::Constant(masses_kg.size(), 1));
  for (Eigen::Index i = 0; i < masses_kg.size(); ++i) M_.insert(i, i) = masses_kg[i];
  M_.makeCompressed();
}

void ReducedSystem::update_pattern_id() {
  const Eigen::Index n = A_.cols();
  const bool same = static_cast<Eigen::Index>(outer_.size()) == n + 1 &&
                    static_cast<Eigen::Index>(inner_.size()) == A_.nonZeros() &&
                    std::equal(outer_.begin(), outer_.end(), A_.outerIndexPtr()) &&
                    std::equal(inner_.begin(), inner_.end(), A_.innerIndexPtr());
  if (same) return;
  outer_.assign(A_.outerIndexPtr(), A_.outerIndexPtr() + n + 1);
  inner_.assign(A_.innerIndexPtr(), A_.innerIndexPtr() + A_.nonZeros());
  ++pattern_id_;
}

// Each solver keeps its own symbolic analysis, tagged with the pattern it was made for, so
// falling back from Cholesky to LDL^T (and back) never repeats an analysis.
bool ReducedSystem::needs_analysis(Solver s) const {
  return analysed_id_[static_cast<int>(s)] != pattern_id_;
}

void ReducedSystem::mark_analysed(Solver s) { analysed_id_[static_cast<int>(s)] = pattern_id_; }

namespace {

using Index = SparseMatrixD::StorageIndex;

bool same_pattern(const SparseMatrixD& S, const std::vector<Index>& outer,
                  const std::vector<Index>& inner) {
  const Index n = static_cast<Index>(S.outerSize());
  return S.isCompressed() && outer.size() == static_cast<size_t>(n) + 1 &&
         inner.size() == static_cast<size_t>(S.nonZeros()) &&
         std::equal(outer.begin(), outer.end(), S.outerIndexPtr()) &&
         std::equal(inner.begin(), inner.end(), S.innerIndexPtr());
}

// The position in A (compressed) of every stored entry of S, whose pattern A's contains.
std::vector<int> positions_in(const SparseMatrixD& A, const SparseMatrixD& S) {
  std::vector<int> at(static_cast<size_t>(S.nonZeros()));
  size_t k = 0;
  for (Index j = 0; j < S.outerSize(); ++j) {
    const Index* lo = A.innerIndexPtr() + A.outerIndexPtr()[j];
    const Index* hi = A.innerIndexPtr() + A.outerIndexPtr()[j + 1];
    for (SparseMatrixD::InnerIterator it(S, j); it; ++it, ++k)
      at[k] = static_cast<int>(std::lower_bound(lo, hi, static_cast<Index>(it.index())) -
                               A.innerIndexPtr());
  }
  return at;
}

// The position of every diagonal entry in S (compressed, square), or an empty vector when
// some diagonal entry is not stored.
std::vector<int> diagonal_positions(const SparseMatrixD& S) {
  std::vector<int> at(static_cast<size_t>(S.outerSize()));
  for (Index j = 0; j < S.outerSize(); ++j) {
    const Index* lo = S.innerIndexPtr() + S.outerIndexPtr()[j];
    const Index* hi = S.innerIndexPtr() + S.outerIndexPtr()[j + 1];
    const Index* d = std::lower_bound(lo, hi, j);
    if (d == hi || *d != j) return {};
    at[j] = static_cast<int>(d - S.innerIndexPtr());
  }
  return at;
}

bool same_pattern(const SparseMatrixD& S, const SparseMatrixD& T) {
  return S.outerSize() == T.outerSize() && S.nonZeros() == T.nonZeros() &&
         std::equal(S.outerIndexPtr(), S.outerIndexPtr() + S.outerSize() + 1,
                    T.outerIndexPtr()) &&
         std::equal(S.innerIndexPtr(), S.innerIndexPtr() + S.nonZeros(), T.innerIndexPtr());
}

}  // namespace

// A's values when K (and C, if any) have A's pattern: one streaming pass instead of a fill
// and three scatters (the cloth's K and C share its 1-ring block pattern,
// block_pattern.hpp). Measured in Example 1's first second: 2.8 % of the calling thread's
// perf samples before, 2.4-2.8 % after (the pass is bound by memory: three arrays of
// 154,000 values at 50 x 50 nodes). map_m_: the diagonal's positions in A.
void ReducedSystem::stream_values(const SparseMatrixD& K, const SparseMatrixD& C, double a,
                                  double b) {
  double* v = A_.valuePtr();
  const double* kv = K.valuePtr();
  const Eigen::Index nnz = A_.nonZeros();
  // Same operation order as the scatter below ((0 + M) - a C - b K), so bit for bit equal.
  const double* cv = C.nonZeros() > 0 ? C.valuePtr() : nullptr;
  if (cv)
    for (Eigen::Index k = 0; k < nnz; ++k) v[k] = -a * cv[k] - b * kv[k];
  else
    for (Eigen::Index k = 0; k < nnz; ++k) v[k] = -b * kv[k];
  for (size_t k = 0; k < map_m_.size(); ++k) {
    const int d = map_m_[k];
    v[d] = (cv ? M_.valuePtr()[k] - a * cv[d] : M_.valuePtr()[k]) - b * kv[d];
  }
}

void ReducedSystem::assemble(const SparseMatrixD& K, const SparseMatrixD& C, double a, double b) {
  const bool has_c = C.nonZeros() > 0;
  const bool repeated = patterns_seen_ && same_pattern(K, k_outer_, k_inner_) &&
                        (has_c ? same_pattern(C, c_outer_, c_inner_) : c_outer_.empty());
  if (repeated && !maps_valid_) {
    // The second call with these patterns: A_ has their union (from the first), so the maps
    // pay off from here on. Built lazily because with self-contact pairs the pattern can
    // change at every call, and then the maps would be rebuilt for nothing.
    map_m_ = positions_in(A_, M_);
    map_k_ = positions_in(A_, K);
    if (has_c)
      map_c_ = positions_in(A_, C);
    else
      map_c_.clear();
    const auto identity = [](const std::vector<int>& map) {
      for (size_t k = 0; k < map.size(); ++k)
        if (map[k] != static_cast<int>(k)) return false;
      return true;
    };
    same_as_a_ = map_k_.size() == static_cast<size_t>(A_.nonZeros()) && identity(map_k_) &&
                 (!has_c || (map_c_.size() == map_k_.size() && identity(map_c_)));
    maps_valid_ = true;
  }
  if (repeated && same_as_a_) {
    stream_values(K, C, a, b);
    return;
  }
  if (repeated) {
    double* v = A_.valuePtr();
    std::fill(v, v + A_.nonZeros(), 0.0);
    for (size_t k = 0; k < map_m_.size(); ++k) v[map_m_[k]] += M_.valuePtr()[k];
    for (size_t k = 0; k < map_c_.size(); ++k) v[map_c_[k]] -= a * C.valuePtr()[k];
    for (size_t k = 0; k < map_k_.size(); ++k) v[map_k_[k]] -= b * K.valuePtr()[k];
    return;
  }
  // A new pattern. When C is empty or has K's pattern, and K stores every diagonal entry (the
  // cloth's 1-ring block pattern does), A has K's pattern: it is copied and the values
  // streamed as above, and the maps are known at once. Eigen's general sparse sum, which
  // merges three patterns, was 2.5 % of Example 1's perf samples with self-collision (where
  // contact pairs change the pattern at 60 % of the factorisations).
  const bool shared = K.rows() == M_.rows() && K.cols() == M_.cols() && K.isCompressed() &&
                      (!has_c || (C.isCompressed() && same_pattern(C, K)));
  map_m_ = shared ? diagonal_positions(K) : std::vector<int>();
  if (!map_m_.empty() || K.rows() == 0) {
    A_ = K;
    stream_values(K, C, a, b);
    maps_valid_ = same_as_a_ = true;
  } else {
    // Sparse sums keep the union of the patterns (explicit zeros are not pruned), so the
    // pattern of A only changes when that of K or C does.
    if (has_c)
      A_ = M_ - a * C - b * K;
    else
      A_ = M_ - b * K;
    A_.makeCompressed();
    maps_valid_ = false;
  }
  patterns_seen_ = K.isCompressed() && (!has_c || C.isCompressed());
  if (!patterns_seen_) return;
  const auto copy = [](const SparseMatrixD& S, std::vector<Index>& outer, std::vector<Index>& inner) {
    outer.assign(S.outerIndexPtr(), S.outerIndexPtr() + S.outerSize() + 1);
    inner.assign(S.innerIndexPtr(), S.innerIndexPtr() + S.nonZeros());
  };
  copy(K, k_outer_, k_inner_);
  if (has_c) {
    copy(C, c_outer_, c_inner_);
  } else {
    c_outer_.clear();
    c_inner_.clear();
  }
}

bool ReducedSystem::factorize(const SparseMatrixD& K, const SparseMatrixD& C, double a,
                              double b, bool symmetric, IntegratorStats& stats,
                              TaskPair* lanes) {
  const auto t0 = Clock::now();
  assemble(K, C, a, b);
  // Symmetric: Cholesky first (A is SPD whenever K is negative semi-definite and C is too,
  // the usual case with PSD-projected Hessians), then LDL^T, then LU.
  solver_ = symmetric ? Solver::llt : Solver::lu;
  update_pattern_id();
  bool ok = false;
  while (!ok) {
    const bool same = !needs_analysis(solver_);
    if (solver_ == Solver::llt) {
      if (!same) {
        if (use_block_)
          block_llt_.analyze_pattern(A_);
        else
          llt_.analyzePattern(A_);
        ++stats.symbolic_analyses;
        mark_analysed(solver_);
      }
      if (use_block_) {
        ok = block_llt_.factorize(A_, lanes);
      } else {
        llt_.factorize(A_);
        ok = llt_.info() == Eigen::Success;
      }
      ++stats.factorizations;
      ++stats.ldlt_factorizations;
      if (!ok) {  // not positive definite
        solver_ = Solver::ldlt;
        ++stats.cholesky_failures;
      }
    } else if (solver_ == Solver::ldlt) {
      if (!same) {
        ldlt_.analyzePattern(A_);
        ++stats.symbolic_analyses;
        mark_analysed(solver_);
      }
      ldlt_.factorize(A_);
      ++stats.factorizations;
      ++stats.ldlt_factorizations;
      ok = ldlt_.info() == Eigen::Success;
      // LDL^T without pivoting can meet a zero pivot on an indefinite matrix: retry with LU.
      if (!ok) solver_ = Solver::lu;
    } else {
      if (!same) {
        lu_.analyzePattern(A_);
        ++stats.symbolic_analyses;
        mark_analysed(solver_);
      }
      lu_.factorize(A_);
      ++stats.factorizations;
      ok = lu_.info() == Eigen::Success;
      break;
    }
  }
  stats.factorization_time_s += seconds_since(t0);
  return ok;
}

bool ReducedSystem::solve(const Eigen::Ref<const Eigen::VectorXd>& r,
                          Eigen::Ref<Eigen::VectorXd> z, IntegratorStats& stats) {
  const auto t0 = Clock::now();
  if (solver_ == Solver::llt && use_block_)
    block_llt_.solve_into(r, z_tmp_);  // no allocation
  else if (solver_ == Solver::llt)
    z_tmp_ = llt_.solve(r);
  else if (solver_ == Solver::ldlt)
    z_tmp_ = ldlt_.solve(r);
  else
    z_tmp_ = lu_.solve(r);
  z = z_tmp_;
  ++stats.linear_solves;
  stats.solve_time_s += seconds_since(t0);
  return z_tmp_.allFinite();
}

}  // namespace detail
}  // namespace fabricdrape
