// Adding the Jacobian entries that lie outside the cloth's 1-ring block pattern (the
// self-contact pairs', which couple distant nodes) to both Newton matrices, so that K and C
// keep one common pattern.
//
// The reduced system A = M - a C - b K (reduced_system.hpp) is assembled by streaming the
// values of K and C when they share A's pattern; with the pairs' stiffness in K but not in
// C, every change of the pairs went through Eigen's general three-pattern sparse sum. Here
// both get the union of the pairs' blocks (explicit zeros where a matrix has none), merged
// into their compressed storage column by column.
#pragma once

#include <Eigen/SparseCore>

#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// K += (S_K + S_K^T) / 2 and C += (S_C + S_C^T) / 2, S_K and S_C the sums of the triplet
/// lists `k_outside` and `c_outside` (indices in range), both results on the union of
/// their patterns and K's (explicit zeros kept). K and C must be compressed, column-major,
/// with equal patterns and sizes on entry; they leave with equal patterns. Units: those of
/// the triplets (K: N/m, C: N s/m).
void add_outside_entries(const Triplets& k_outside, const Triplets& c_outside,
                         Eigen::SparseMatrix<double>& K, Eigen::SparseMatrix<double>& C);

/// M := M + P on the union of their patterns (both compressed, column-major, same size);
/// an entry in both is m + p.
void add_on_union(const Eigen::SparseMatrix<double>& P, Eigen::SparseMatrix<double>& M);

}  // namespace fabricdrape
