// BlockCholesky's block loops (block_kernels.hpp), portable and AVX2 + FMA, against plain
// triple loops on the 3x3 parts of random stored blocks: every result within 1e-14 of the
// loops' (relative to the largest entry; the kernels only sum in another order or fused).
// The padding rows must come out zero. The AVX2 checks are skipped on a CPU without AVX2.
#include "fabricdrape/integrate/block_kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace fabricdrape::detail;

namespace {

constexpr int R = kBlockRows, B = kBlockDoubles;

// n random stored blocks (padding 0).
std::vector<double> random_blocks(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(static_cast<size_t>(n) * B, 0.0);
  for (int p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) x[B * p + R * c + r] = u(rng);
  return x;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

// One column of 7 blocks in rows Li of an accumulator of 10 nodes (pos = 2: the update's
// block row is Li[2]).
struct Column {
  std::vector<double> Lx, W, Linv, y;
  std::vector<int> Li{0, 3, 4, 6, 7, 8, 9};
  std::vector<double> yj{0.3, -0.7, 1.1};
  explicit Column(unsigned seed) {
    std::mt19937 rng(seed);
    Lx = random_blocks(7, rng);
    W = random_blocks(10, rng);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Linv.resize(9);
    for (double& v : Linv) v = u(rng);
    y.assign(10 * R, 0.0);
    for (int i = 0; i < 10; ++i)
      for (int r = 0; r < 3; ++r) y[R * i + r] = u(rng);
  }
};

void check_kernels(const BlockKernels& k) {
  SCOPED_TRACE(k.name);
  const Column col(7);
  const int pos = 2, end = 7;
  {  // update: W[Li[p]] -= L_p L_pos^T
    std::vector<double> W = col.W, ref = col.W;
    k.update(col.Lx.data(), col.Li.data(), pos, end, W.data());
    for (int p = pos; p < end; ++p)
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) {
          double s = 0.0;
          for (int q = 0; q < 3; ++q) s += col.Lx[B * p + R * q + r] * col.Lx[B * pos + R * q + c];
          ref[B * col.Li[p] + R * c + r] -= s;
        }
    EXPECT_LT(max_abs_diff(W, ref), 1e-14);
  }
  {  // scale: L_p = W[Li[p]] Linv^T, padding zero
    std::vector<double> Lx(col.Lx.size(), 5.0), ref(col.Lx.size(), 5.0);
    k.scale(col.W.data(), col.Li.data(), col.Linv.data(), 1, end, Lx.data());
    for (int p = 1; p < end; ++p)
      for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) {
          double s = 0.0;
          for (int q = 0; q < 3; ++q) s += col.W[B * col.Li[p] + R * q + r] * col.Linv[c + 3 * q];
          ref[B * p + R * c + r] = s;
        }
        ref[B * p + R * c + 3] = 0.0;
      }
    EXPECT_LT(max_abs_diff(Lx, ref), 1e-14);
  }
  {  // forward: y[Li[p]] -= L_p yj
    std::vector<double> y = col.y, ref = col.y;
    k.forward(col.Lx.data(), col.Li.data(), 1, end, col.yj.data(), y.data());
    for (int p = 1; p < end; ++p)
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) ref[R * col.Li[p] + r] -= col.Lx[B * p + R * q + r] * col.yj[q];
    EXPECT_LT(max_abs_diff(y, ref), 1e-14);
  }
  {  // backward: s -= sum_p L_p^T y[Li[p]]
    double s[3] = {0.5, -0.25, 2.0}, ref[3] = {0.5, -0.25, 2.0};
    k.backward(col.Lx.data(), col.Li.data(), 1, end, col.y.data(), s);
    for (int p = 1; p < end; ++p)
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) ref[c] -= col.Lx[B * p + R * c + r] * col.y[R * col.Li[p] + r];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], ref[c], 1e-14);
  }
  {  // empty ranges change nothing
    std::vector<double> W = col.W, y = col.y;
    double s[3] = {1.0, 2.0, 3.0};
    k.update(col.Lx.data(), col.Li.data(), 3, 3, W.data());
    k.forward(col.Lx.data(), col.Li.data(), 3, 3, col.yj.data(), y.data());
    k.backward(col.Lx.data(), col.Li.data(), 3, 3, col.y.data(), s);
    EXPECT_EQ(W, col.W);
    EXPECT_EQ(y, col.y);
    EXPECT_EQ(s[0], 1.0);
    EXPECT_EQ(s[2], 3.0);
  }
}

}  // namespace

TEST(BlockKernels, PortableLoopsMatchPlainTripleLoops) { check_kernels(portable_block_kernels()); }

TEST(BlockKernels, Avx2FmaLoopsMatchPlainTripleLoops) {
  if (!avx2_fma_block_kernels_available()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const BlockKernels k = avx2_fma_block_kernels();
  EXPECT_STREQ(k.name, "avx2-fma");
  check_kernels(k);
}

TEST(BlockKernels, BestIsTheAvx2LoopsWhereAvailable) {
  EXPECT_STREQ(best_block_kernels().name,
               avx2_fma_block_kernels_available() ? "avx2-fma" : "portable");
}
