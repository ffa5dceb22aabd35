// Dihedral angles of four hinges at once, in AVX2 + FMA where the CPU has them.
//
// Every force, energy and Jacobian evaluation takes the angle of every interior hinge (about
// 7,300 on a 50 x 50 cloth), and the scalar evaluation (bending.cpp, hinge_angle) was 15 %
// of Example 1's single-thread profile after its atan2 was replaced (2026-12-22). Four
// hinges side by side, one per 4-wide register lane, share the same arithmetic; only the
// gathering of the node positions and the scattering of the gradients stay scalar.
//
// Same definitions as bending.cpp's hinge_angle: for the hinge (a, b; c, d) with the edge
// e = a - b and the normals n1 = (b - a) x (c - a), n2 = (a - b) x (d - b), the angle is
// theta = atan2((n1 x n2) . e / |e|, n1 . n2) in (-pi, pi], and its gradient is Bridson,
// Marino & Fedkiw's (2003, sec. 4.1) closed form. The atan2 is fast_atan2's method on each
// lane (Cephes' rational atan after reduction to [0, 1]).
#pragma once

namespace fabricdrape {
namespace detail {

/// True if this CPU runs AVX2 and FMA and the library was built with the batched loops
/// (GCC or Clang on x86-64).
bool hinge_batch_available();

/// Angles (rad) of four hinges, `nodes[4 h + k]` the k-th node (a, b, c, d) of hinge h, at
/// packed positions x (3 per node, m); with `grad` non-null also d theta / d(a, b, c, d) of
/// hinge h into grad[h][0 .. 11] (1/m; four destinations). Returns false, with the outputs
/// unspecified, when a hinge of the four is degenerate or not finite by hinge_angle's test
/// (the caller then evaluates them one by one, which names the hinge). Requires
/// hinge_batch_available().
bool hinge_angles4(const double* x, const int* nodes, double* theta, double* const* grad);

}  // namespace detail
}  // namespace fabricdrape
