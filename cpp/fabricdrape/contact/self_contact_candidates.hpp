// The candidate pairs of the cloth's self-contact narrow phase (self_contact.hpp).
#pragma once

#include <array>
#include <vector>

namespace fabricdrape {

/// Broad-phase candidates: pairs whose boxes, inflated by (thickness + dhat)/2, overlap, with
/// every pair sharing a node removed. A superset of the pairs within thickness + dhat.
struct SelfContactCandidates {
  std::vector<std::array<int, 2>> point_triangle;  ///< (node, triangle)
  std::vector<std::array<int, 2>> edge_edge;       ///< (edge a, edge b), a < b (edge indices)
};

}  // namespace fabricdrape
