#include "fabricdrape/energy/hinge_batch.hpp"

#include "fabricdrape/common/fast_atan2.hpp"

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define FABRICDRAPE_HAVE_HINGE_BATCH 1
#endif

namespace fabricdrape {
namespace detail {

#ifdef FABRICDRAPE_HAVE_HINGE_BATCH
namespace {

#define FD_AVX2 __attribute__((target("avx2,fma")))

struct V3 {
  __m256d x, y, z;
};

FD_AVX2 inline V3 sub(const V3& a, const V3& b) {
  return {_mm256_sub_pd(a.x, b.x), _mm256_sub_pd(a.y, b.y), _mm256_sub_pd(a.z, b.z)};
}
FD_AVX2 inline V3 cross(const V3& a, const V3& b) {
  return {_mm256_fmsub_pd(a.y, b.z, _mm256_mul_pd(a.z, b.y)),
          _mm256_fmsub_pd(a.z, b.x, _mm256_mul_pd(a.x, b.z)),
          _mm256_fmsub_pd(a.x, b.y, _mm256_mul_pd(a.y, b.x))};
}
FD_AVX2 inline __m256d dot(const V3& a, const V3& b) {
  return _mm256_fmadd_pd(a.x, b.x, _mm256_fmadd_pd(a.y, b.y, _mm256_mul_pd(a.z, b.z)));
}
FD_AVX2 inline V3 scale(__m256d s, const V3& a) {
  return {_mm256_mul_pd(s, a.x), _mm256_mul_pd(s, a.y), _mm256_mul_pd(s, a.z)};
}

// Corner k of the four hinges: lane h holds node nodes[4 h + k].
FD_AVX2 inline V3 gather(const double* x, const int* nodes, int k) {
  const double* p0 = x + 3 * nodes[k];
  const double* p1 = x + 3 * nodes[4 + k];
  const double* p2 = x + 3 * nodes[8 + k];
  const double* p3 = x + 3 * nodes[12 + k];
  return {_mm256_set_pd(p3[0], p2[0], p1[0], p0[0]), _mm256_set_pd(p3[1], p2[1], p1[1], p0[1]),
          _mm256_set_pd(p3[2], p2[2], p1[2], p0[2])};
}

// atan(z) for z in [0, 1] per lane (fast_atan2.hpp's atan_unit, the two branches blended).
FD_AVX2 inline __m256d atan_unit4(__m256d z) {
  using A = AtanConstants;
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d reduce = _mm256_cmp_pd(z, _mm256_set1_pd(A::kReduceAbove), _CMP_GT_OQ);
  const __m256d t = _mm256_blendv_pd(z, _mm256_div_pd(_mm256_sub_pd(z, one), _mm256_add_pd(z, one)),
                                     reduce);
  const __m256d base = _mm256_and_pd(reduce, _mm256_set1_pd(A::kPiOver4));
  const __m256d low = _mm256_and_pd(reduce, _mm256_set1_pd(A::kPiOver4Low));
  const __m256d s = _mm256_mul_pd(t, t);
  __m256d p = _mm256_set1_pd(A::P[0]);
  for (int i = 1; i < 5; ++i) p = _mm256_fmadd_pd(p, s, _mm256_set1_pd(A::P[i]));
  __m256d q = _mm256_add_pd(s, _mm256_set1_pd(A::Q[0]));
  for (int i = 1; i < 5; ++i) q = _mm256_fmadd_pd(q, s, _mm256_set1_pd(A::Q[i]));
  const __m256d r = _mm256_fmadd_pd(t, _mm256_div_pd(_mm256_mul_pd(s, p), q), low);
  return _mm256_add_pd(_mm256_add_pd(base, r), t);
}

// atan2(y, x) per lane for finite (x, y) not both 0 (fast_atan2's reductions).
FD_AVX2 inline __m256d atan2_4(__m256d y, __m256d x) {
  using A = AtanConstants;
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d ax = _mm256_andnot_pd(sign, x), ay = _mm256_andnot_pd(sign, y);
  const __m256d swap = _mm256_cmp_pd(ay, ax, _CMP_GT_OQ);
  const __m256d z = _mm256_div_pd(_mm256_min_pd(ax, ay), _mm256_max_pd(ax, ay));
  __m256d a = atan_unit4(z);
  const __m256d a_swapped = _mm256_sub_pd(_mm256_set1_pd(A::kPiOver2),
                                          _mm256_sub_pd(a, _mm256_set1_pd(A::kPiOver2Low)));
  a = _mm256_blendv_pd(a, a_swapped, swap);
  const __m256d a_left =
      _mm256_sub_pd(_mm256_set1_pd(A::kPi), _mm256_sub_pd(a, _mm256_set1_pd(A::kPiLow)));
  a = _mm256_blendv_pd(a, a_left, x);  // the sign bit of x selects
  return _mm256_or_pd(a, _mm256_and_pd(sign, y));
}

}  // namespace

bool hinge_batch_available() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

FD_AVX2 bool hinge_angles4(const double* x, const int* nodes, double* theta,
                           double* const* grad) {
  const V3 a = gather(x, nodes, 0), b = gather(x, nodes, 1), c = gather(x, nodes, 2),
           d = gather(x, nodes, 3);
  const V3 e = sub(a, b);
  const V3 ca = sub(c, a);
  const V3 n1 = cross(sub(b, a), ca);
  const V3 n2 = cross(e, sub(d, b));
  const __m256d le = _mm256_sqrt_pd(dot(e, e));
  const __m256d xx = dot(n1, n2);
  const V3 n12 = cross(n1, n2);
  const __m256d yy = _mm256_div_pd(dot(n12, e), le);
  const __m256d r2 = _mm256_fmadd_pd(xx, xx, _mm256_mul_pd(yy, yy));
  const __m256d n1s = dot(n1, n1), n2s = dot(n2, n2);
  // hinge_angle's test: le > 0, r2 > 1e-30 le^8, |n1|^2 |n2|^2 > 0, r2 finite.
  const __m256d zero = _mm256_setzero_pd();
  const __m256d le2 = _mm256_mul_pd(le, le), le4 = _mm256_mul_pd(le2, le2);
  __m256d ok = _mm256_cmp_pd(le, zero, _CMP_GT_OQ);
  ok = _mm256_and_pd(ok, _mm256_cmp_pd(r2, _mm256_mul_pd(_mm256_set1_pd(1e-30),
                                                         _mm256_mul_pd(le4, le4)), _CMP_GT_OQ));
  ok = _mm256_and_pd(ok, _mm256_cmp_pd(_mm256_mul_pd(n1s, n2s), zero, _CMP_GT_OQ));
  ok = _mm256_and_pd(ok, _mm256_cmp_pd(r2, _mm256_set1_pd(__builtin_inf()), _CMP_LT_OQ));
  if (_mm256_movemask_pd(ok) != 0xF) return false;
  _mm256_storeu_pd(theta, atan2_4(yy, xx));
  if (!grad) return true;
  // Bridson et al. 2003: dtheta/dc = |e| n1/|n1|^2, dtheta/dd = |e| n2/|n2|^2,
  // dtheta/da = -(1 - alpha_c) dc - (1 - alpha_d) dd, dtheta/db = -dc - dd - da,
  // alpha_p = (p - a).(b - a)/|b - a|^2.
  const V3 gc = scale(_mm256_div_pd(le, n1s), n1);
  const V3 gd = scale(_mm256_div_pd(le, n2s), n2);
  const __m256d inv_le2 = _mm256_div_pd(_mm256_set1_pd(-1.0), le2);  // (p - a).(-e) / |e|^2
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d wc = _mm256_sub_pd(one, _mm256_mul_pd(dot(ca, e), inv_le2));
  const __m256d wd = _mm256_sub_pd(one, _mm256_mul_pd(dot(sub(d, a), e), inv_le2));
  const V3 ga = {_mm256_sub_pd(zero, _mm256_fmadd_pd(wc, gc.x, _mm256_mul_pd(wd, gd.x))),
                 _mm256_sub_pd(zero, _mm256_fmadd_pd(wc, gc.y, _mm256_mul_pd(wd, gd.y))),
                 _mm256_sub_pd(zero, _mm256_fmadd_pd(wc, gc.z, _mm256_mul_pd(wd, gd.z)))};
  const V3 gb = {_mm256_sub_pd(_mm256_sub_pd(_mm256_sub_pd(zero, gc.x), gd.x), ga.x),
                 _mm256_sub_pd(_mm256_sub_pd(_mm256_sub_pd(zero, gc.y), gd.y), ga.y),
                 _mm256_sub_pd(_mm256_sub_pd(_mm256_sub_pd(zero, gc.z), gd.z), ga.z)};
  alignas(32) double g[12][4];
  const V3* parts[4] = {&ga, &gb, &gc, &gd};
  for (int k = 0; k < 4; ++k) {
    _mm256_store_pd(g[3 * k], parts[k]->x);
    _mm256_store_pd(g[3 * k + 1], parts[k]->y);
    _mm256_store_pd(g[3 * k + 2], parts[k]->z);
  }
  for (int h = 0; h < 4; ++h)
    for (int i = 0; i < 12; ++i) grad[h][i] = g[i][h];
  return true;
}

#else

bool hinge_batch_available() { return false; }
bool hinge_angles4(const double*, const int*, double*, double* const*) { return false; }

#endif

}  // namespace detail
}  // namespace fabricdrape
