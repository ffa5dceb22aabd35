#include "fabricdrape/integrate/block_cholesky.hpp"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <cmath>
#include <string>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {
namespace detail {

namespace {

// A stored block: 3x3 column-major with each column padded to 4 rows (block_kernels.hpp).
constexpr int kRows = kBlockRows;
constexpr int kBlock = kBlockDoubles;

// Cholesky factor of one 3x3 block (reads the lower triangle of a, a stored block), written
// to l (a stored block: lower, upper part and padding zeroed), and the inverse of that factor
// to linv (3x3 column-major). Returns false for a
// pivot that is not finite or not > 0: A is then not (numerically) positive definite.
// (Plain column Cholesky, e.g. Golub & Van Loan, "Matrix Computations", 4th ed., alg. 4.2.1.)
inline bool chol3(const double* a, double* l, double* linv) {
  const double d0 = a[0];
  if (!(d0 > 0.0) || !std::isfinite(d0)) return false;
  const double l00 = std::sqrt(d0);
  const double l10 = a[1] / l00, l20 = a[2] / l00;
  const double d1 = a[kRows + 1] - l10 * l10;
  if (!(d1 > 0.0) || !std::isfinite(d1)) return false;
  const double l11 = std::sqrt(d1);
  const double l21 = (a[kRows + 2] - l20 * l10) / l11;
  const double d2 = a[2 * kRows + 2] - l20 * l20 - l21 * l21;
  if (!(d2 > 0.0) || !std::isfinite(d2)) return false;
  const double l22 = std::sqrt(d2);
  std::fill_n(l, kBlock, 0.0);
  l[0] = l00; l[1] = l10; l[2] = l20;
  l[kRows + 1] = l11; l[kRows + 2] = l21;
  l[2 * kRows + 2] = l22;
  // Inverse of a lower-triangular 3x3 by forward substitution on the identity.
  const double i00 = 1.0 / l00, i11 = 1.0 / l11, i22 = 1.0 / l22;
  const double i10 = -l10 * i00 * i11;
  const double i21 = -l21 * i11 * i22;
  const double i20 = -(l20 * i00 + l21 * i10) * i22;
  linv[0] = i00; linv[1] = i10; linv[2] = i20;
  linv[3] = 0.0; linv[4] = i11; linv[5] = i21;
  linv[6] = 0.0; linv[7] = 0.0; linv[8] = i22;
  return true;
}

}  // namespace

void BlockCholesky::analyze_pattern(const SparseMatrixD& A) {
  factorized_ = false;
  {
    ViolationList v("BlockCholesky::analyze_pattern");
    if (A.rows() != A.cols())
      v.add("A.cols", std::to_string(A.cols()),
            "must equal A.rows = " + std::to_string(A.rows()) + " (square matrix)");
    if (A.rows() % 3 != 0)
      v.add("n", std::to_string(A.rows()),
            "must be a multiple of 3 (3 unknowns per node, x y z)");
    v.throw_if_any();
  }
  const int nn = static_cast<int>(A.rows() / 3);
  nodes_ = nn;
  a_nonzeros_ = A.nonZeros();

  // --- node graph and its AMD ordering ------------------------------------------------------
  // Column o of H: the nodes coupled to node o in A's columns 3o..3o+2, each once, and o
  // itself (Eigen's minimum_degree_ordering returned the identity on a node graph without
  // its diagonal: seen on a 50 x 50 cloth, 3.6x the fill of SimplicialLLT). G = H + H^T,
  // the symmetric node graph. Built per node, not from one triplet per stored value of A:
  // those 600,000 triplets were a third of an analysis in Example 1 with self-collision.
  const int* a_outer = A.outerIndexPtr();
  const int* a_inner = A.innerIndexPtr();
  const int* a_nnz = A.innerNonZeroPtr();  // null when compressed
  std::vector<int> Hp(nn + 1, 0), Hi;
  Hi.reserve(static_cast<size_t>(A.nonZeros() / 9 + nn));
  {
    std::vector<int> mark(nn, -1);
    for (int o = 0; o < nn; ++o) {
      const size_t begin = Hi.size();
      mark[o] = o;
      Hi.push_back(o);
      for (int c = 3 * o; c < 3 * o + 3; ++c) {
        const int end = a_nnz ? a_outer[c] + a_nnz[c] : a_outer[c + 1];
        for (int p = a_outer[c]; p < end; ++p) {
          const int node = a_inner[p] / 3;
          if (mark[node] != o) {
            mark[node] = o;
            Hi.push_back(node);
          }
        }
      }
      std::sort(Hi.begin() + static_cast<std::ptrdiff_t>(begin), Hi.end());
      Hp[o + 1] = static_cast<int>(Hi.size());
    }
  }
  const std::vector<double> ones(Hi.size(), 1.0);
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>> H(
      nn, nn, static_cast<int>(Hi.size()), Hp.data(), Hi.data(), ones.data());
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> G = H;
  G += Eigen::SparseMatrix<double, Eigen::ColMajor, int>(H.transpose());
  perm_.resize(nn);
  std::vector<int> inv(nn);
  if (nn > 1) {
    // Eigen's orderings return the inverse permutation: indices()[new] = old (the same
    // convention SimplicialCholeskyBase::ordering relies on).
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
    Eigen::AMDOrdering<int> amd;
    amd(G, P);
    for (int k = 0; k < nn; ++k) perm_[k] = P.indices()[k];
  } else {
    for (int k = 0; k < nn; ++k) perm_[k] = k;
  }
  for (int k = 0; k < nn; ++k) inv[perm_[k]] = k;

  // Upper pattern of the permuted node graph by column: adj[k] = {i < k coupled to k}.
  std::vector<int> adj_p(nn + 1, 0), adj;
  for (int jo = 0; jo < nn; ++jo)
    for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(G, jo); it; ++it) {
      const int a = inv[it.row()], b = inv[jo];
      if (a < b) ++adj_p[b + 1];
    }
  for (int k = 0; k < nn; ++k) adj_p[k + 1] += adj_p[k];
  adj.resize(adj_p[nn]);
  {
    std::vector<int> fill(adj_p.begin(), adj_p.end() - 1);
    for (int jo = 0; jo < nn; ++jo)
      for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(G, jo); it;
           ++it) {
        const int a = inv[it.row()], b = inv[jo];
        if (a < b) adj[fill[b]++] = a;
      }
  }

  // --- elimination tree (Davis 2006, sec. 4.1, cs_etree with path compression) ------------
  std::vector<int> parent(nn, -1), ancestor(nn, -1);
  for (int k = 0; k < nn; ++k)
    for (int p = adj_p[k]; p < adj_p[k + 1]; ++p) {
      for (int i = adj[p]; i != -1 && i < k;) {
        const int inext = ancestor[i];
        ancestor[i] = k;
        if (inext == -1) parent[i] = k;
        i = inext;
      }
    }

  // --- row structure of L by row subtrees (Davis 2006, sec. 4.2, cs_ereach) ----------------
  // Row k of L holds j < k iff j lies on an etree path from some i in adj[k] up to k.
  std::vector<int> mark(nn, -1), count(nn, 1);  // count: blocks per column, diagonal included
  std::vector<int> row_k, row_j;                // (k, j) pairs, k ascending
  row_k.reserve(static_cast<size_t>(adj.size()) * 4);
  row_j.reserve(static_cast<size_t>(adj.size()) * 4);
  for (int k = 0; k < nn; ++k) {
    mark[k] = k;
    for (int p = adj_p[k]; p < adj_p[k + 1]; ++p)
      for (int j = adj[p]; j != -1 && mark[j] != k; j = parent[j]) {
        mark[j] = k;
        ++count[j];
        row_k.push_back(k);
        row_j.push_back(j);
      }
  }
  Lp_.assign(nn + 1, 0);
  for (int j = 0; j < nn; ++j) Lp_[j + 1] = Lp_[j] + count[j];
  Li_.resize(Lp_[nn]);
  {
    std::vector<int> fill(nn);
    for (int j = 0; j < nn; ++j) {
      Li_[Lp_[j]] = j;  // diagonal block first
      fill[j] = Lp_[j] + 1;
    }
    for (size_t e = 0; e < row_k.size(); ++e) Li_[fill[row_j[e]]++] = row_k[e];  // sorted
  }

  // --- map from A's stored values to L's blocks ------------------------------------------
  // Column j of L is node o = perm_[j] of A. Walking j upwards, each stored value of A's
  // columns 3o..3o+2 in the lower block triangle (block row i = inv[r / 3] >= j) is listed
  // with its place in the accumulator's block i: load_column loads column j of A straight
  // into W, so L needs no zeroing and no scatter pass before the factorisation (which ran
  // on one thread). Every such block (i, j) is in L's pattern (A's lower pattern is in L's).
  // The entries come out grouped by L's column, each column in A's storage order (the
  // order a counting sort over the node order gave before), in one pass. Measured over the
  // first second of Example 1 with self-collision (449 analyses, 2026-12-24): the map took
  // 0.24-0.26 s against 0.52-0.63 s for the two passes (a node-order pass, then that sort).
  src_.clear();
  dst_.clear();
  src_.reserve(static_cast<size_t>(A.nonZeros() / 2 + 3 * nn));
  dst_.reserve(src_.capacity());
  col_entry_.assign(nn + 1, 0);
  for (int j = 0; j < nn; ++j) {
    const int o = perm_[j];
    for (int lc = 0; lc < 3; ++lc) {
      const int c = 3 * o + lc;
      const int end = a_nnz ? a_outer[c] + a_nnz[c] : a_outer[c + 1];
      for (int p = a_outer[c]; p < end; ++p) {
        const int r = a_inner[p];
        const int i = inv[r / 3], lr = r % 3;
        if (i < j || (i == j && lr < lc)) continue;  // upper: its mirror is read
        src_.push_back(p);
        dst_.push_back(kBlock * i + lr + kRows * lc);
      }
    }
    col_entry_[j + 1] = static_cast<int>(src_.size());
  }

  // Not zeroed as a whole (8 MB for Example 1 with self-contact pairs, 1 % of its perf
  // samples): the numeric phase writes every off-diagonal block whole, padding included
  // (kernels_.scale), before anything reads it; of a diagonal block only the lower triangle
  // is written and read, the rest is zeroed here.
  Lx_.resize(kBlock * Li_.size());
  for (int j = 0; j < nn; ++j) std::fill_n(Lx_.data() + kBlock * Lp_[j], kBlock, 0.0);
  Dinv_.assign(9 * static_cast<size_t>(nn), 0.0);
  W_.assign(kBlock * static_cast<size_t>(nn), 0.0);
  W1_.assign(kBlock * static_cast<size_t>(nn), 0.0);
  next_.assign(nn, 0);
  for (auto& h : head_) h.assign(nn, -1);
  link_.assign(nn, -1);
  y_.assign(kRows * static_cast<size_t>(nn), 0.0);
  plan_groups(parent);
}

void BlockCholesky::plan_groups(const std::vector<int>& parent) {
  // Work of each column's numeric step: one 3x3 block product per update it receives (a
  // column k with a block in row j updates column j with its blocks from row j down) plus
  // its own blocks' scaling. Then the work of every subtree (children precede parents).
  const int nn = nodes_;
  std::vector<double> work(nn, 0.0);
  for (int k = 0; k < nn; ++k) {
    work[k] += Lp_[k + 1] - Lp_[k];
    for (int p = Lp_[k] + 1; p < Lp_[k + 1]; ++p) work[Li_[p]] += Lp_[k + 1] - p;
  }
  std::vector<double> sub = work;
  std::vector<std::vector<int>> kids(nn);
  std::vector<int> frontier;  // disjoint subtrees covering everything not in the top
  for (int j = 0; j < nn; ++j) {
    if (parent[j] >= 0) {
      sub[parent[j]] += sub[j];
      kids[parent[j]].push_back(j);
    } else {
      frontier.push_back(j);
    }
  }
  double total = 0.0;
  for (int r : frontier) total += sub[r];
  // Subtree-to-thread mapping (the proportional mapping of parallel sparse Cholesky, for
  // two threads; e.g. Pothen & Sun 1993): expand the heaviest subtree of the frontier (its
  // root moves to the top, its children join the frontier) and pack the frontier greedily
  // into two bins, heaviest first; keep the expansion with the smallest estimated time
  // top + max(bin 0, bin 1). Stops when the top would exceed half the work.
  std::vector<char> top(nn, 0);
  std::vector<int> bin(nn, -1), best_bin;
  std::vector<char> best_top;
  double top_work = 0.0, best_time = 2.0 * total + 1.0;
  std::array<double, 3> best_share{{1.0, 0.0, 0.0}};
  for (int iter = 0; iter <= nn; ++iter) {
    std::sort(frontier.begin(), frontier.end(), [&](int a, int b) {
      return sub[a] != sub[b] ? sub[a] > sub[b] : a < b;
    });
    double load[2] = {0.0, 0.0};
    for (int r : frontier) {
      const int b = load[1] < load[0] ? 1 : 0;
      bin[r] = b;
      load[b] += sub[r];
    }
    const double time = top_work + std::max(load[0], load[1]);
    if (time < best_time) {
      best_time = time;
      best_bin = bin;
      best_top = top;
      if (total > 0) best_share = {{load[0] / total, load[1] / total, top_work / total}};
    }
    if (frontier.empty() || top_work + work[frontier.front()] > 0.5 * total) break;
    const int r = frontier.front();  // the heaviest subtree: split it
    frontier.erase(frontier.begin());
    top[r] = 1;
    top_work += work[r];
    bin[r] = -1;
    for (int c : kids[r]) frontier.push_back(c);
  }
  // Every column below the top belongs to the bin of the frontier subtree that holds it
  // (parents come after their children, so a descending pass sees the parent first).
  std::vector<int> group(nn, 2);
  for (int j = nn - 1; j >= 0; --j) {
    if (best_top[j]) continue;
    group[j] = best_bin[j] >= 0 ? best_bin[j] : group[parent[j]];
  }
  for (auto& g : group_cols_) g.clear();
  for (int j = 0; j < nn; ++j) group_cols_[group[j]].push_back(j);
  lane_work_ = best_share;
  // Owners of the top columns, alternating: a top column is updated by nearly every top
  // column before it, so each lane then sums about half of every top column's updates.
  top_lane_.assign(nn, 0);
  for (size_t i = 0; i < group_cols_[2].size(); ++i) top_lane_[group_cols_[2][i]] = i % 2;
}

bool BlockCholesky::factorize(const SparseMatrixD& A, TaskPair* lanes) {
  factorized_ = false;
  if (A.rows() != 3 * static_cast<Eigen::Index>(nodes_) || A.cols() != A.rows() ||
      A.nonZeros() != a_nonzeros_ || a_nonzeros_ < 0) {
    throw InvalidInput("BlockCholesky::factorize",
                       {{"A", std::to_string(A.rows()) + " x " + std::to_string(A.cols()) +
                                  ", " + std::to_string(A.nonZeros()) + " stored entries",
                         "must have the pattern given to analyze_pattern (n = " +
                             std::to_string(3 * nodes_) + ", " + std::to_string(a_nonzeros_) +
                             " stored entries)"}});
  }
  for (auto& h : head_) std::fill(h.begin(), h.end(), -1);
  const double* Ax = A.valuePtr();
  // Left-looking block Cholesky (Davis 2006, sec. 4.8, with 3x3 blocks for scalars):
  //   L(j:n, j) = (A(j:n, j) - sum_{k<j, L(j,k)!=0} L(j:n, k) L(j, k)^T) L(j,j)^{-T}.
  // head_[lane][j] lists the lane's columns k whose next unused block row is j (Liu's
  // linked lists); next_[k] is that block's position in column k. Lane 0 owns the first
  // subtree set and the top columns with top_lane_ 0, lane 1 the others; a column joins
  // only its own lane's lists, so the lanes never touch each other's.
  bool ok[2] = {true, true};
  run_pair(lanes, [&] { ok[0] = factor_subtrees(0, Ax); }, [&] { ok[1] = factor_subtrees(1, Ax); });
  if (!ok[0] || !ok[1]) return false;
  // The top: each column's updates are summed per lane (in W_ and W1_), then added and
  // finished by the column's owner, side by side when the helper is free (a barrier after
  // each half), else one lane after the other: the same arithmetic either way.
  const std::vector<int>& top = group_cols_[2];
  bool top_ok = true;
  PairBarrier barrier;
  const auto lane = [&](int L) {
    for (int j : top) {
      accumulate_top_column(L, j, Ax);
      barrier.arrive_and_wait();
      if (top_lane_[j] == L && !finish_top_column(j)) top_ok = false;
      barrier.arrive_and_wait();
      if (!top_ok) return;
    }
  };
  if (!(lanes && lanes->run_together([&] { lane(0); }, [&] { lane(1); }))) {
    for (int j : top) {
      accumulate_top_column(0, j, Ax);
      accumulate_top_column(1, j, Ax);
      if (!finish_top_column(j)) return false;
    }
  }
  if (!top_ok) return false;
  factorized_ = true;
  return true;
}

void BlockCholesky::load_column(int j, const double* Ax, bool with_A, double* W) const {
  // Column j of A into the accumulator (zero where L has fill or A's upper triangle).
  for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) std::fill_n(W + kBlock * Li_[p], kBlock, 0.0);
  if (with_A)
    for (int e = col_entry_[j], e1 = col_entry_[j + 1]; e < e1; ++e) W[dst_[e]] = Ax[src_[e]];
}

void BlockCholesky::update_column(int L, int j, double* W) {
  const int* Lp = Lp_.data();
  const int* Li = Li_.data();
  const double* Lx = Lx_.data();
  int* next = next_.data();
  int* link = link_.data();
  int* head = head_[L].data();
  for (int k = head[j]; k != -1;) {
    const int knext = link[k];
    const int pos = next[k];  // Li[pos] == j
    const int kend = Lp[k + 1];
    kernels_.update(Lx, Li, pos, kend, W);
    if (pos + 1 < kend) {  // on to the list of its next row
      next[k] = pos + 1;
      const int r = Li[pos + 1];
      link[k] = head[r];
      head[r] = k;
    }
    k = knext;
  }
}

bool BlockCholesky::finish_column(int L, int j, const double* W) {
  const int p0 = Lp_[j], p1 = Lp_[j + 1];
  const int* Li = Li_.data();
  double* Lx = Lx_.data();
  double* Dinv = Dinv_.data() + 9 * j;
  if (!chol3(W + kBlock * j, Lx + kBlock * p0, Dinv)) return false;
  kernels_.scale(W, Li, Dinv, p0 + 1, p1, Lx);
  if (p0 + 1 < p1) {  // column j joins the list of its first row below the diagonal
    next_[j] = p0 + 1;
    const int r = Li[p0 + 1];
    link_[j] = head_[L][r];
    head_[L][r] = j;
  }
  return true;
}

bool BlockCholesky::factor_subtrees(int g, const double* Ax) {
  double* W = g == 0 ? W_.data() : W1_.data();
  for (int j : group_cols_[g]) {
    load_column(j, Ax, true, W);
    update_column(g, j, W);
    if (!finish_column(g, j, W)) return false;
  }
  return true;
}

void BlockCholesky::accumulate_top_column(int L, int j, const double* Ax) {
  double* W = L == 0 ? W_.data() : W1_.data();
  load_column(j, Ax, top_lane_[j] == L, W);
  update_column(L, j, W);
}

bool BlockCholesky::finish_top_column(int j) {
  const int L = top_lane_[j];
  double* W = L == 0 ? W_.data() : W1_.data();
  const double* other = L == 0 ? W1_.data() : W_.data();
  for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) {
    const int r = kBlock * Li_[p];
    for (int c = 0; c < kBlock; ++c) W[r + c] += other[r + c];
  }
  return finish_column(L, j, W);
}

void BlockCholesky::solve_into(const Eigen::Ref<const Eigen::VectorXd>& b,
                               Eigen::Ref<Eigen::VectorXd> x) const {
  if (!factorized_ || b.size() != rows() || x.size() != rows())
    throw InvalidInput("BlockCholesky::solve",
                       {{"b", std::to_string(b.size()) + " entries",
                         "needs a successful factorize() and n = " + std::to_string(rows()) +
                             " entries (x too)"}});
  const int nn = nodes_;
  double* y = y_.data();  // kRows doubles per node, the fourth 0 (block_kernels.hpp)
  for (int j = 0; j < nn; ++j) {
    for (int c = 0; c < 3; ++c) y[kRows * j + c] = b[3 * perm_[j] + c];
    y[kRows * j + 3] = 0.0;  // the padding: a NaN left by an earlier solve would spread
  }
  const int* Lp = Lp_.data();
  const int* Li = Li_.data();
  const double* Lx = Lx_.data();
  // Forward substitution L y = P b, block column by block column. The diagonal blocks are
  // solved by substitution with divisions rather than by their stored inverses: the same
  // roundings as Eigen's simplicial solve on diagonal matrices (CVODE's step sequence on
  // tightly toleranced small problems is sensitive to the last bit of the solve).
  for (int j = 0; j < nn; ++j) {
    double* yj = y + kRows * j;
    const double* d = Lx + kBlock * Lp[j];
    yj[0] /= d[0];
    yj[1] = (yj[1] - d[1] * yj[0]) / d[kRows + 1];
    yj[2] = (yj[2] - d[2] * yj[0] - d[kRows + 2] * yj[1]) / d[2 * kRows + 2];
    kernels_.forward(Lx, Li, Lp[j] + 1, Lp[j + 1], yj, y);
  }
  // Back substitution L^T z = y.
  for (int j = nn - 1; j >= 0; --j) {
    double* yj = y + kRows * j;
    double s[3] = {yj[0], yj[1], yj[2]};
    kernels_.backward(Lx, Li, Lp[j] + 1, Lp[j + 1], y, s);
    const double* d = Lx + kBlock * Lp[j];
    yj[2] = s[2] / d[2 * kRows + 2];
    yj[1] = (s[1] - d[kRows + 2] * yj[2]) / d[kRows + 1];
    yj[0] = (s[0] - d[1] * yj[1] - d[2] * yj[2]) / d[0];
  }
  for (int j = 0; j < nn; ++j)
    for (int c = 0; c < 3; ++c) x[3 * perm_[j] + c] = y[kRows * j + c];
}

Eigen::VectorXd BlockCholesky::solve(const Eigen::Ref<const Eigen::VectorXd>& b) const {
  Eigen::VectorXd x(b.size());
  solve_into(b, x);
  return x;
}

}  // namespace detail
}  // namespace fabricdrape
