#include "fabricdrape/integrate/block_kernels.hpp"

#include <Eigen/Core>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define FABRICDRAPE_HAVE_AVX2_KERNELS 1
#endif

namespace fabricdrape {
namespace detail {

namespace {

using Mat3 = Eigen::Matrix3d;
using Mat43 = Eigen::Matrix<double, kBlockRows, 3>;
using Map43 = Eigen::Map<Mat43>;
using CMap43 = Eigen::Map<const Mat43>;
using CBlock3 = Eigen::Map<const Mat3, 0, Eigen::OuterStride<kBlockRows>>;

void update_portable(const double* Lx, const int* Li, int pos, int end, double* W) {
  const Mat3 BT = CBlock3(Lx + kBlockDoubles * pos).transpose();
  for (int p = pos; p < end; ++p)
    Map43(W + kBlockDoubles * Li[p]).noalias() -= CMap43(Lx + kBlockDoubles * p) * BT;
}

void scale_portable(const double* W, const int* Li, const double* Linv, int begin, int end,
                    double* Lx) {
  const Mat3 LinvT = Eigen::Map<const Mat3>(Linv).transpose();
  for (int p = begin; p < end; ++p)
    Map43(Lx + kBlockDoubles * p).noalias() = CMap43(W + kBlockDoubles * Li[p]) * LinvT;
}

void forward_portable(const double* Lx, const int* Li, int begin, int end, const double* yj,
                      double* y) {
  const Eigen::Map<const Eigen::Vector3d> v(yj);
  for (int p = begin; p < end; ++p)
    Eigen::Map<Eigen::Vector4d>(y + kBlockRows * Li[p]).noalias() -=
        CMap43(Lx + kBlockDoubles * p) * v;
}

void backward_portable(const double* Lx, const int* Li, int begin, int end, const double* y,
                       double* s) {
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int p = begin; p < end; ++p)
    acc.noalias() += CMap43(Lx + kBlockDoubles * p).transpose() *
                     Eigen::Map<const Eigen::Vector4d>(y + kBlockRows * Li[p]);
  for (int c = 0; c < 3; ++c) s[c] -= acc[c];
}

#ifdef FABRICDRAPE_HAVE_AVX2_KERNELS
// Column c of W_p -= sum_r (column r of L_p) B(c, r), B = L_pos: one register per column.
__attribute__((target("avx2,fma"))) void update_avx2(const double* Lx, const int* Li, int pos,
                                                     int end, double* W) {
  const double* B = Lx + kBlockDoubles * pos;
  __m256d b[3][3];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) b[c][r] = _mm256_broadcast_sd(B + c + kBlockRows * r);
  for (int p = pos; p < end; ++p) {
    const double* l = Lx + kBlockDoubles * p;
    double* w = W + kBlockDoubles * Li[p];
    const __m256d l0 = _mm256_loadu_pd(l), l1 = _mm256_loadu_pd(l + kBlockRows),
                  l2 = _mm256_loadu_pd(l + 2 * kBlockRows);
    for (int c = 0; c < 3; ++c) {
      __m256d wc = _mm256_loadu_pd(w + kBlockRows * c);
      wc = _mm256_fnmadd_pd(l0, b[c][0], wc);
      wc = _mm256_fnmadd_pd(l1, b[c][1], wc);
      wc = _mm256_fnmadd_pd(l2, b[c][2], wc);
      _mm256_storeu_pd(w + kBlockRows * c, wc);
    }
  }
}

// Column c of L_p = sum_r (column r of W_p) Linv(c, r).
__attribute__((target("avx2,fma"))) void scale_avx2(const double* W, const int* Li,
                                                    const double* Linv, int begin, int end,
                                                    double* Lx) {
  __m256d m[3][3];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = _mm256_broadcast_sd(Linv + c + 3 * r);
  for (int p = begin; p < end; ++p) {
    const double* w = W + kBlockDoubles * Li[p];
    double* l = Lx + kBlockDoubles * p;
    const __m256d w0 = _mm256_loadu_pd(w), w1 = _mm256_loadu_pd(w + kBlockRows),
                  w2 = _mm256_loadu_pd(w + 2 * kBlockRows);
    for (int c = 0; c < 3; ++c) {
      __m256d lc = _mm256_mul_pd(w0, m[c][0]);
      lc = _mm256_fmadd_pd(w1, m[c][1], lc);
      lc = _mm256_fmadd_pd(w2, m[c][2], lc);
      _mm256_storeu_pd(l + kBlockRows * c, lc);
    }
  }
}

// y_p -= sum_c (column c of L_p) yj[c].
__attribute__((target("avx2,fma"))) void forward_avx2(const double* Lx, const int* Li, int begin,
                                                      int end, const double* yj, double* y) {
  const __m256d v0 = _mm256_broadcast_sd(yj), v1 = _mm256_broadcast_sd(yj + 1),
                v2 = _mm256_broadcast_sd(yj + 2);
  for (int p = begin; p < end; ++p) {
    const double* l = Lx + kBlockDoubles * p;
    double* yp = y + kBlockRows * Li[p];
    __m256d acc = _mm256_loadu_pd(yp);
    acc = _mm256_fnmadd_pd(_mm256_loadu_pd(l), v0, acc);
    acc = _mm256_fnmadd_pd(_mm256_loadu_pd(l + kBlockRows), v1, acc);
    acc = _mm256_fnmadd_pd(_mm256_loadu_pd(l + 2 * kBlockRows), v2, acc);
    _mm256_storeu_pd(yp, acc);
  }
}

// s[c] -= sum_p (column c of L_p) . y_p: four partial sums per column, added at the end.
__attribute__((target("avx2,fma"))) void backward_avx2(const double* Lx, const int* Li, int begin,
                                                       int end, const double* y, double* s) {
  __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
  for (int p = begin; p < end; ++p) {
    const double* l = Lx + kBlockDoubles * p;
    const __m256d yp = _mm256_loadu_pd(y + kBlockRows * Li[p]);
    a0 = _mm256_fmadd_pd(_mm256_loadu_pd(l), yp, a0);
    a1 = _mm256_fmadd_pd(_mm256_loadu_pd(l + kBlockRows), yp, a1);
    a2 = _mm256_fmadd_pd(_mm256_loadu_pd(l + 2 * kBlockRows), yp, a2);
  }
  alignas(32) double t[3][4];
  _mm256_store_pd(t[0], a0);
  _mm256_store_pd(t[1], a1);
  _mm256_store_pd(t[2], a2);
  for (int c = 0; c < 3; ++c) s[c] -= (t[c][0] + t[c][1]) + (t[c][2] + t[c][3]);
}
#endif

}  // namespace

BlockKernels portable_block_kernels() {
  return {&update_portable, &scale_portable, &forward_portable, &backward_portable, "portable"};
}

bool avx2_fma_block_kernels_available() {
#ifdef FABRICDRAPE_HAVE_AVX2_KERNELS
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

BlockKernels avx2_fma_block_kernels() {
#ifdef FABRICDRAPE_HAVE_AVX2_KERNELS
  if (avx2_fma_block_kernels_available())
    return {&update_avx2, &scale_avx2, &forward_avx2, &backward_avx2, "avx2-fma"};
#endif
  return portable_block_kernels();
}

BlockKernels best_block_kernels() { return avx2_fma_block_kernels(); }

}  // namespace detail
}  // namespace fabricdrape
