// Internal to libfabricdrape_cvode: the 3x3 block loops of BlockCholesky's numeric
// factorisation and solve, on its stored blocks (3x3 column-major, each column padded to 4 rows with a
// zero, kBlock doubles), in a portable form (Eigen) and in AVX2 + FMA, chosen at run time.
//
// Why two forms: the library is built for the baseline x86-64 (SSE2) so that it runs on any
// machine it is copied to, and Eigen's SSE2 code does not gain from the padding (a column is
// then two 2-wide packets). With a column as one 4-wide AVX register the update of a block is
// 9 fused multiply-adds. Measured on a 50 x 50-node grid matrix (this machine, 2026-12-22):
// one factorisation 4.1-4.2 ms serial with the AVX2 loops against 5.5 ms portable.
#pragma once

#include "fabricdrape/integrate/export.hpp"

namespace fabricdrape {
namespace detail {

/// Rows of a stored block column (3 used, 1 zero padding) and doubles per stored block.
inline constexpr int kBlockRows = 4;
inline constexpr int kBlockDoubles = 3 * kBlockRows;

/// The loops over the blocks p of one block column of L (Lx: stored blocks; Li: their block
/// rows; W: the accumulator, one stored block per node).
struct BlockKernels {
  /// W[Li[p]] -= L_p L_pos^T for p in [pos, end) (the left-looking update of column Li[pos]
  /// by this column; L_pos is the block in that row).
  void (*update)(const double* Lx, const int* Li, int pos, int end, double* W);
  /// L_p = W[Li[p]] Linv^T for p in [begin, end) (Linv: 3x3 column-major, the inverse of the
  /// column's diagonal factor).
  void (*scale)(const double* W, const int* Li, const double* Linv, int begin, int end,
                double* Lx);
  /// y[Li[p]] -= L_p yj for p in [begin, end) (forward substitution; y: kBlockRows doubles
  /// per node, the fourth zero; yj: 3 doubles).
  void (*forward)(const double* Lx, const int* Li, int begin, int end, const double* yj,
                  double* y);
  /// s -= sum over p in [begin, end) of L_p^T y[Li[p]] (back substitution; y as above; s: 3).
  void (*backward)(const double* Lx, const int* Li, int begin, int end, const double* y,
                   double* s);
  const char* name;  ///< "portable" or "avx2-fma"
};

/// Eigen on any machine.
FABRICDRAPE_CVODE_API BlockKernels portable_block_kernels();
/// True if this CPU runs AVX2 and FMA (and the compiler could build them: GCC or Clang on
/// x86-64).
FABRICDRAPE_CVODE_API bool avx2_fma_block_kernels_available();
/// The AVX2 + FMA loops; only where avx2_fma_block_kernels_available() (else the portable).
FABRICDRAPE_CVODE_API BlockKernels avx2_fma_block_kernels();
/// The fastest available here.
FABRICDRAPE_CVODE_API BlockKernels best_block_kernels();

}  // namespace detail
}  // namespace fabricdrape
