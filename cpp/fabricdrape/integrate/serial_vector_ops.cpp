#include "fabricdrape/integrate/serial_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <vector>

namespace fabricdrape {
namespace detail {

// The arithmetic of SUNDIALS 6.4.1's nvector_serial.c, case by case (see the header).

namespace {

void axpy(double a, const double* x, double* y, long n) {  // y += a x (SUNDIALS's Vaxpy)
  if (a == 1.0) {
    for (long i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (long i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (long i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

}  // namespace

void vector_linear_sum(double a, const double* x, double b, const double* y, double* z,
                       long n) {
  if (b == 1.0 && z == y) return axpy(a, x, z, n);
  if (a == 1.0 && z == x) return axpy(b, y, z, n);
  if (a == 1.0 && b == 1.0) {
    for (long i = 0; i < n; ++i) z[i] = x[i] + y[i];
    return;
  }
  if ((a == 1.0 && b == -1.0) || (a == -1.0 && b == 1.0)) {
    const double* p = a == 1.0 ? x : y;  // z = p - q
    const double* q = a == 1.0 ? y : x;
    for (long i = 0; i < n; ++i) z[i] = p[i] - q[i];
    return;
  }
  if (a == 1.0 || b == 1.0) {  // z = c u + w
    const double c = a == 1.0 ? b : a;
    const double* u = a == 1.0 ? y : x;
    const double* w = a == 1.0 ? x : y;
    for (long i = 0; i < n; ++i) z[i] = c * u[i] + w[i];
    return;
  }
  if (a == -1.0 || b == -1.0) {  // z = c u - w
    const double c = a == -1.0 ? b : a;
    const double* u = a == -1.0 ? y : x;
    const double* w = a == -1.0 ? x : y;
    for (long i = 0; i < n; ++i) z[i] = c * u[i] - w[i];
    return;
  }
  if (a == b) {
    for (long i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
    return;
  }
  if (a == -b) {
    for (long i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
    return;
  }
  for (long i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
}

void vector_scale(double c, const double* x, double* z, long n) {
  // SUNDIALS's copy (c = 1) and negation (c = -1) give the same bits as c x.
  for (long i = 0; i < n; ++i) z[i] = c * x[i];
}

double vector_weighted_square_sum(const double* x, const double* w, long n) {
  double sum = 0.0;
  for (long i = 0; i < n; ++i) {
    const double p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}

double vector_wrms_norm(const double* x, const double* w, long n) {
  return std::sqrt(vector_weighted_square_sum(x, w, n) / static_cast<double>(n));
}

void vector_linear_combination(int nvec, const double* c, const double* const* X, double* z,
                               long n) {
  // SUNDIALS without a fused operation: N_VScale(c_0, X_0, z), then
  // N_VLinearSum(c_k, X_k, 1, z, z) = axpy for k >= 1. One pass over the elements gives the
  // same bits unless some X_k (k >= 1) is z itself.
  bool aliased = false;
  for (int k = 1; k < nvec; ++k) aliased = aliased || X[k] == z;
  if (aliased || nvec < 1) {
    if (nvec >= 1) vector_scale(c[0], X[0], z, n);
    for (int k = 1; k < nvec; ++k) axpy(c[k], X[k], z, n);
    return;
  }
  for (long i = 0; i < n; ++i) {
    double s = c[0] * X[0][i];
    for (int k = 1; k < nvec; ++k) s += c[k] * X[k][i];  // s + 1 x == s + x, s + (-1) x == s - x
    z[i] = s;
  }
}

void vector_scale_add_multi(int nvec, const double* a, const double* x, const double* const* Y,
                            double* const* Z, long n) {
  // Every case of N_VLinearSum(a_k, x, 1, Y_k, Z_k) computes a_k x + Y_k with one rounding
  // of the product and one of the sum (for a_k = +-1 the product is exact).
  for (int k = 0; k < nvec; ++k) {
    const double ak = a[k];
    const double* y = Y[k];
    double* z = Z[k];
    for (long i = 0; i < n; ++i) z[i] = ak * x[i] + y[i];
  }
}

namespace {

double* data(N_Vector v) { return NV_DATA_S(v); }
long length(N_Vector v) { return static_cast<long>(NV_LENGTH_S(v)); }

void op_linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  vector_linear_sum(a, data(x), b, data(y), data(z), length(z));
}
void op_const(realtype c, N_Vector z) {
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = c;
}
void op_prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *a = data(x), *b = data(y);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = a[i] * b[i];
}
void op_div(N_Vector x, N_Vector y, N_Vector z) {
  const double *a = data(x), *b = data(y);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = a[i] / b[i];
}
void op_scale(realtype c, N_Vector x, N_Vector z) {
  vector_scale(c, data(x), data(z), length(z));
}
void op_abs(N_Vector x, N_Vector z) {
  const double* a = data(x);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = std::fabs(a[i]);
}
void op_inv(N_Vector x, N_Vector z) {
  const double* a = data(x);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = 1.0 / a[i];
}
void op_add_const(N_Vector x, realtype b, N_Vector z) {
  const double* a = data(x);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = a[i] + b;
}
realtype op_dot(N_Vector x, N_Vector y) {
  const double *a = data(x), *b = data(y);
  double sum = 0.0;
  for (long i = 0, n = length(x); i < n; ++i) sum += a[i] * b[i];
  return sum;
}
realtype op_max_norm(N_Vector x) {
  const double* a = data(x);
  double m = 0.0;
  for (long i = 0, n = length(x); i < n; ++i)
    if (std::fabs(a[i]) > m) m = std::fabs(a[i]);
  return m;
}
realtype op_wsqrsum(N_Vector x, N_Vector w) {
  return vector_weighted_square_sum(data(x), data(w), length(x));
}
realtype op_wrms_norm(N_Vector x, N_Vector w) {
  return vector_wrms_norm(data(x), data(w), length(x));
}
realtype op_wsqrsum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const double *a = data(x), *b = data(w), *m = data(id);
  double sum = 0.0;
  for (long i = 0, n = length(x); i < n; ++i) {
    if (m[i] > 0.0) {
      const double p = a[i] * b[i];
      sum += p * p;
    }
  }
  return sum;
}
realtype op_wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(op_wsqrsum_mask(x, w, id) / static_cast<double>(length(x)));
}
realtype op_min(N_Vector x) {
  const double* a = data(x);
  const long n = length(x);
  if (n == 0) return 0.0;
  double m = a[0];
  for (long i = 1; i < n; ++i)
    if (a[i] < m) m = a[i];
  return m;
}
realtype op_wl2_norm(N_Vector x, N_Vector w) {
  return std::sqrt(vector_weighted_square_sum(data(x), data(w), length(x)));
}
realtype op_l1_norm(N_Vector x) {
  const double* a = data(x);
  double sum = 0.0;
  for (long i = 0, n = length(x); i < n; ++i) sum += std::fabs(a[i]);
  return sum;
}
void op_compare(realtype c, N_Vector x, N_Vector z) {
  const double* a = data(x);
  double* d = data(z);
  for (long i = 0, n = length(z); i < n; ++i) d[i] = std::fabs(a[i]) >= c ? 1.0 : 0.0;
}
booleantype op_inv_test(N_Vector x, N_Vector z) {
  const double* a = data(x);
  double* d = data(z);
  booleantype no_zero = SUNTRUE;
  for (long i = 0, n = length(x); i < n; ++i) {
    if (a[i] == 0.0)
      no_zero = SUNFALSE;
    else
      d[i] = 1.0 / a[i];
  }
  return no_zero;
}
booleantype op_constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  const double *cd = data(c), *xd = data(x);
  double* md = data(m);
  bool violated = false;
  for (long i = 0, n = length(x); i < n; ++i) {
    md[i] = 0.0;
    if (cd[i] == 0.0) continue;
    if ((std::fabs(cd[i]) > 1.5 && xd[i] * cd[i] <= 0.0) ||
        (std::fabs(cd[i]) > 0.5 && xd[i] * cd[i] < 0.0)) {
      md[i] = 1.0;
      violated = true;
    }
  }
  return violated ? SUNFALSE : SUNTRUE;
}
realtype op_min_quotient(N_Vector num, N_Vector denom) {
  const double *nd = data(num), *dd = data(denom);
  bool first = true;
  double m = BIG_REAL;
  for (long i = 0, n = length(num); i < n; ++i) {
    if (dd[i] == 0.0) continue;
    const double q = nd[i] / dd[i];
    if (first) {
      m = q;
      first = false;
    } else {
      m = m < q ? m : q;  // SUNMIN(m, q)
    }
  }
  return m;
}
// Calls f with the data arrays of V[0 .. n) (n >= 1), gathered on the stack for up to 16
// vectors (CVODE passes at most q + 1 <= 6), so the fused operations allocate nothing.
template <class Ptr, class F>
int with_arrays(int n, N_Vector* V, F&& f) {
  if (n < 1) return -1;
  Ptr small[16];
  std::vector<Ptr> big(n > 16 ? static_cast<size_t>(n) : 0);
  Ptr* p = n > 16 ? big.data() : small;
  for (int k = 0; k < n; ++k) p[k] = data(V[k]);
  f(p);
  return 0;
}
int op_linear_combination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  return with_arrays<const double*>(nvec, X, [&](const double* const* xs) {
    vector_linear_combination(nvec, c, xs, data(z), length(z));
  });
}
int op_scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  return with_arrays<const double*>(nvec, Y, [&](const double* const* ys) {
    with_arrays<double*>(nvec, Z, [&](double* const* zs) {
      vector_scale_add_multi(nvec, a, data(x), ys, zs, length(x));
    });
  });
}

}  // namespace

void install_compiled_vector_ops(_generic_N_Vector* v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = &op_linear_sum;
  o->nvconst = &op_const;
  o->nvprod = &op_prod;
  o->nvdiv = &op_div;
  o->nvscale = &op_scale;
  o->nvabs = &op_abs;
  o->nvinv = &op_inv;
  o->nvaddconst = &op_add_const;
  o->nvdotprod = &op_dot;
  o->nvmaxnorm = &op_max_norm;
  o->nvwrmsnorm = &op_wrms_norm;
  o->nvwrmsnormmask = &op_wrms_norm_mask;
  o->nvmin = &op_min;
  o->nvwl2norm = &op_wl2_norm;
  o->nvl1norm = &op_l1_norm;
  o->nvcompare = &op_compare;
  o->nvinvtest = &op_inv_test;
  o->nvconstrmask = &op_constr_mask;
  o->nvminquotient = &op_min_quotient;
  o->nvlinearcombination = &op_linear_combination;
  o->nvscaleaddmulti = &op_scale_add_multi;
  o->nvdotprodlocal = &op_dot;
  o->nvmaxnormlocal = &op_max_norm;
  o->nvminlocal = &op_min;
  o->nvl1normlocal = &op_l1_norm;
  o->nvinvtestlocal = &op_inv_test;
  o->nvconstrmasklocal = &op_constr_mask;
  o->nvminquotientlocal = &op_min_quotient;
  o->nvwsqrsumlocal = &op_wsqrsum;
  o->nvwsqrsummasklocal = &op_wsqrsum_mask;
}

}  // namespace detail
}  // namespace fabricdrape
