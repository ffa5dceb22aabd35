// Compiled vector operations for CVODE's serial N_Vector.
//
// Debian 12's SUNDIALS 6.4.1 is built without optimisation (its shared libraries and the
// static archives libfabricdrape_cvode links alike: N_VWSqrSumLocal_Serial reloads its
// accumulator from the stack on every element). On this 2-core machine its N_VWrmsNorm
// took 117 us and N_VLinearSum 31 us on 15,000 values (Example 1's state), and CVODE's
// vector operations were 11 % of the calling thread's time in Example 1 (docs/engine.md).
// These kernels do the same arithmetic as SUNDIALS's serial ones (nvector_serial.c and the
// generic fallbacks of nvector.c for the fused operations), element by element in the same
// order and with the same special cases (a == 1, b == -1, z == y, ...), so a CVODE run with
// them takes bit for bit the same steps. This file is compiled with -ffp-contract=off, so
// no multiply-add is fused where SUNDIALS rounds twice.
//
// The array kernels take raw arrays of `n` values; the N_Vector operations installed by
// install_compiled_vector_ops() call them on the vectors' data.
#pragma once

#include "fabricdrape/integrate/export.hpp"

struct _generic_N_Vector;

namespace fabricdrape {
namespace detail {

/// z = a x + b y, with SUNDIALS's special cases: z == y and b == 1 (y += a x), z == x and
/// a == 1 (x += b y), a = b = 1 (x + y), a = 1, b = -1 (x - y), a = 1 or b = 1 (b y + x,
/// a x + y), a = -1 or b = -1 (b y - x, a x - y), a == b (a (x + y)), a == -b (a (x - y)).
/// Each computes its own rounding, which is why they are kept. Arrays of n values; z may be
/// x or y.
FABRICDRAPE_CVODE_API void vector_linear_sum(double a, const double* x, double b,
                                             const double* y, double* z, long n);
/// z = c x (z may be x).
FABRICDRAPE_CVODE_API void vector_scale(double c, const double* x, double* z, long n);
/// sum_i (x_i w_i)^2, summed in index order.
FABRICDRAPE_CVODE_API double vector_weighted_square_sum(const double* x, const double* w,
                                                        long n);
/// sqrt(vector_weighted_square_sum / n): SUNDIALS's weighted RMS norm.
FABRICDRAPE_CVODE_API double vector_wrms_norm(const double* x, const double* w, long n);
/// z = sum_k c_k X_k (k = 0 .. nvec-1) as SUNDIALS's fallback computes it: z = c_0 X_0,
/// then z += c_k X_k in order. z may be any X_k.
FABRICDRAPE_CVODE_API void vector_linear_combination(int nvec, const double* c,
                                                     const double* const* X, double* z,
                                                     long n);
/// Z_k = a_k x + Y_k, k = 0 .. nvec-1, in order (Z_k may be Y_k or x).
FABRICDRAPE_CVODE_API void vector_scale_add_multi(int nvec, const double* a, const double* x,
                                                  const double* const* Y, double* const* Z,
                                                  long n);

/// Replaces the element-wise operations of a SUNDIALS serial vector (every standard
/// operation, the local reductions, N_VLinearCombination and N_VScaleAddMulti) by the
/// kernels above. Clones made afterwards (CVODE's work vectors) inherit them.
void install_compiled_vector_ops(_generic_N_Vector* v);

}  // namespace detail
}  // namespace fabricdrape
