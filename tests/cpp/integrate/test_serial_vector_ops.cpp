// The compiled serial vector kernels (serial_vector_ops.hpp) against the formulas of
// SUNDIALS's serial vector, case by case and bit for bit. (That whole CVODE runs take the
// same steps with them as with SUNDIALS's own operations is tested in
// test_cvode_integrator.cpp, CompiledVectorOpsGiveBitIdenticalRuns.)
#include "fabricdrape/integrate/serial_vector_ops.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace fabricdrape {
namespace {

using detail::vector_linear_combination;
using detail::vector_linear_sum;
using detail::vector_scale;
using detail::vector_scale_add_multi;
using detail::vector_weighted_square_sum;
using detail::vector_wrms_norm;

constexpr long kN = 257;

std::vector<double> random_values(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(kN);
  for (double& x : v) x = u(gen) * std::pow(10.0, 4.0 * u(gen));  // mixed magnitudes
  return v;
}

// Bit for bit (NaN-free inputs, so == is exact equality here).
void expect_same(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << "element " << i;
}

// volatile: the reference products and sums are rounded one at a time, as SUNDIALS (built
// without optimisation) rounds them.
double mul(double a, double b) {
  volatile double p = a * b;
  return p;
}
double add(double a, double b) {
  volatile double s = a + b;
  return s;
}

TEST(SerialVectorOps, LinearSumFollowsEachSundialsCase) {
  const auto x = random_values(1), y = random_values(2);
  struct Case {
    double a, b;
    const char* what;
  };
  // Each case and the formula nvector_serial.c uses for it (N_VLinearSum_Serial).
  const Case cases[] = {{1.0, 1.0, "x + y"},      {1.0, -1.0, "x - y"},    {-1.0, 1.0, "y - x"},
                        {1.0, 0.3, "0.3 y + x"},  {0.3, 1.0, "0.3 x + y"}, {-1.0, 0.3, "0.3 y - x"},
                        {0.3, -1.0, "0.3 x - y"}, {0.7, 0.7, "0.7 (x + y)"},
                        {0.7, -0.7, "0.7 (x - y)"}, {0.3, 2.5, "0.3 x + 2.5 y"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<double> z(kN), want(kN);
    vector_linear_sum(c.a, x.data(), c.b, y.data(), z.data(), kN);
    for (long i = 0; i < kN; ++i) {
      const double a = c.a, b = c.b, xi = x[i], yi = y[i];
      if (a == 1.0 && b == 1.0) want[i] = add(xi, yi);
      else if (a == 1.0 && b == -1.0) want[i] = add(xi, -yi);
      else if (a == -1.0 && b == 1.0) want[i] = add(yi, -xi);
      else if (a == 1.0) want[i] = add(mul(b, yi), xi);
      else if (b == 1.0) want[i] = add(mul(a, xi), yi);
      else if (a == -1.0) want[i] = add(mul(b, yi), -xi);
      else if (b == -1.0) want[i] = add(mul(a, xi), -yi);
      else if (a == b) want[i] = mul(a, add(xi, yi));
      else if (a == -b) want[i] = mul(a, add(xi, -yi));
      else want[i] = add(mul(a, xi), mul(b, yi));
    }
    expect_same(z, want);
  }
  // The in-place (axpy) cases: z == y with b = 1, z == x with a = 1.
  for (double a : {1.0, -1.0, 0.3}) {
    std::vector<double> z = y, want(kN);
    vector_linear_sum(a, x.data(), 1.0, z.data(), z.data(), kN);
    for (long i = 0; i < kN; ++i) want[i] = add(y[i], mul(a, x[i]));
    expect_same(z, want);
    z = x;
    vector_linear_sum(1.0, z.data(), a, y.data(), z.data(), kN);
    for (long i = 0; i < kN; ++i) want[i] = add(x[i], mul(a, y[i]));
    expect_same(z, want);
  }
}

TEST(SerialVectorOps, ScaleInPlaceAndOutOfPlace) {
  const auto x = random_values(3);
  for (double c : {1.0, -1.0, 0.0, 3.7}) {
    std::vector<double> z(kN), w = x, want(kN);
    vector_scale(c, x.data(), z.data(), kN);
    vector_scale(c, w.data(), w.data(), kN);
    for (long i = 0; i < kN; ++i) want[i] = mul(c, x[i]);
    expect_same(z, want);
    expect_same(w, want);
  }
}

TEST(SerialVectorOps, WeightedNormSumsInIndexOrder) {
  const auto x = random_values(4), w = random_values(5);
  double want = 0.0;
  for (long i = 0; i < kN; ++i) want = add(want, mul(mul(x[i], w[i]), mul(x[i], w[i])));
  EXPECT_EQ(vector_weighted_square_sum(x.data(), w.data(), kN), want);
  EXPECT_EQ(vector_wrms_norm(x.data(), w.data(), kN), std::sqrt(want / kN));
  // Independent of the order question: the norm is right to rounding.
  long double exact = 0.0L;
  for (long i = 0; i < kN; ++i) exact += static_cast<long double>(x[i] * w[i]) * (x[i] * w[i]);
  EXPECT_NEAR(vector_weighted_square_sum(x.data(), w.data(), kN), static_cast<double>(exact),
              1e-13 * static_cast<double>(exact));
  // Degenerate: one element, and a zero vector.
  EXPECT_EQ(vector_wrms_norm(x.data(), w.data(), 1), std::fabs(x[0] * w[0]));
  const std::vector<double> zero(kN, 0.0);
  EXPECT_EQ(vector_wrms_norm(zero.data(), w.data(), kN), 0.0);
}

TEST(SerialVectorOps, LinearCombinationIsScaleThenAxpysInOrder) {
  // SUNDIALS without a fused operation: z = c0 X0, then z += c_k X_k (k = 1, 2, ...).
  std::vector<std::vector<double>> X;
  for (unsigned k = 0; k < 6; ++k) X.push_back(random_values(10 + k));
  const double c[6] = {1.0, -1.0, 0.5, 2.0 / 3.0, -7.25, 1e-3};
  const double* xs[6];
  for (int k = 0; k < 6; ++k) xs[k] = X[k].data();
  for (int nvec = 1; nvec <= 6; ++nvec) {
    SCOPED_TRACE(nvec);
    std::vector<double> want(kN);
    for (long i = 0; i < kN; ++i) {
      double s = mul(c[0], X[0][i]);
      for (int k = 1; k < nvec; ++k) s = add(s, mul(c[k], X[k][i]));
      want[i] = s;
    }
    std::vector<double> z(kN);
    vector_linear_combination(nvec, c, xs, z.data(), kN);
    expect_same(z, want);
    // z is X0 (in place): the same.
    std::vector<double> z0 = X[0];
    const double* xs0[6];
    for (int k = 0; k < 6; ++k) xs0[k] = k == 0 ? z0.data() : X[k].data();
    vector_linear_combination(nvec, c, xs0, z0.data(), kN);
    expect_same(z0, want);
  }
  // z is X1: the axpys then read the z being built, as SUNDIALS's sequence of operations does.
  std::vector<double> z1 = X[1], want(kN);
  const double* xs1[3] = {X[0].data(), z1.data(), X[2].data()};
  for (long i = 0; i < kN; ++i) {
    const double t = mul(c[0], X[0][i]);
    const double u = add(t, mul(c[1], t));
    want[i] = add(u, mul(c[2], X[2][i]));
  }
  vector_linear_combination(3, c, xs1, z1.data(), kN);
  expect_same(z1, want);
}

TEST(SerialVectorOps, ScaleAddMultiInPlaceAndOutOfPlace) {
  const auto x = random_values(20);
  std::vector<std::vector<double>> Y = {random_values(21), random_values(22), random_values(23)};
  const double a[3] = {1.0, -1.0, 0.37};
  std::vector<std::vector<double>> Z(3, std::vector<double>(kN));
  const double* ys[3] = {Y[0].data(), Y[1].data(), Y[2].data()};
  double* zs[3] = {Z[0].data(), Z[1].data(), Z[2].data()};
  vector_scale_add_multi(3, a, x.data(), ys, zs, kN);
  for (int k = 0; k < 3; ++k) {
    std::vector<double> want(kN);
    for (long i = 0; i < kN; ++i) want[i] = add(mul(a[k], x[i]), Y[k][i]);
    expect_same(Z[k], want);
    // Z_k == Y_k (SUNDIALS's axpy case): the same values.
    std::vector<double> y = Y[k];
    const double* yp = y.data();
    double* zp = y.data();
    vector_scale_add_multi(1, a + k, x.data(), &yp, &zp, kN);
    expect_same(y, want);
  }
}

}  // namespace
}  // namespace fabricdrape
