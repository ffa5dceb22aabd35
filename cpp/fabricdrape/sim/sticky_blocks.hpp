// The self-contact blocks of the Newton matrix's pattern, kept while the pairs come and go.
//
// Self-contact pairs couple distant nodes. Their 3 x 3 blocks lie outside the cloth's
// 1-ring pattern (outside_entries.hpp), so the Newton matrix's pattern changes with the
// pairs, and each change costs the factorisation a symbolic analysis (AMD ordering,
// elimination tree, L's structure, the value map: BlockCholesky::analyze). In Example 1 with
// self-collision almost every Jacobian had a new pattern (579 analyses for 711 Jacobians),
// yet the pairs mostly come and go among the same nodes. So a block whose pair has left is
// kept as explicit zeros: the pattern then changes only when a pair appears outside it, or
// when the kept-but-idle blocks outnumber the active ones by kStickyBlockFactor (plus
// kStickyBlockSlack), where it is reset to the active blocks alone. Zeros add nothing: K and
// C are the same matrices on a larger pattern (more fill in L, measured below the saving).
#pragma once

#include <cstdint>
#include <vector>

#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Idle blocks kept, per active one, before the pattern is reset (measured on Example 1 with
/// self-collision, 2 s, 0.1 s stops: 1 gave 369 analyses for 720 Jacobians, 4 gave 311 for
/// 723; the factorisation time fell from 4.96 s to 4.20 s and 3.70 s).
inline constexpr double kStickyBlockFactor = 4.0;
/// Idle blocks always allowed (a cloth with few pairs), blocks.
inline constexpr std::size_t kStickyBlockSlack = 64;

/// The kept blocks of one Newton matrix's outside entries. Mutable state of one caller.
class StickyBlocks {
 public:
  /// The node blocks (i, j) (i < j, from either triplet list: row / 3, col / 3) of the
  /// outside entries `k_outside` and `c_outside` (3 #V indices, #V = num_nodes) become
  /// kept; then, unless the kept blocks are too many (the header comment; they are then
  /// reset to the active ones), a 3 x 3 block of explicit zeros is appended to `k_outside`
  /// for every kept block with no entry now. Returns true when the kept set changed (a new
  /// block or a reset: the pattern the lists make is new).
  bool keep(Triplets& k_outside, const Triplets& c_outside, int num_nodes);

  std::size_t kept() const { return kept_.size(); }  ///< kept blocks
  long resets() const { return resets_; }             ///< resets so far
  long growths() const { return growths_; }           ///< calls that added blocks

 private:
  std::vector<std::uint64_t> kept_, active_, merged_;  // sorted keys i * #V + j, i < j
  long resets_ = 0;
  long growths_ = 0;
};

}  // namespace fabricdrape
