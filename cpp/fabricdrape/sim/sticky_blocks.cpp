#include "fabricdrape/sim/sticky_blocks.hpp"

#include <algorithm>
#include <iterator>

namespace fabricdrape {

bool StickyBlocks::keep(Triplets& k_outside, const Triplets& c_outside, int num_nodes) {
  const std::uint64_t n = static_cast<std::uint64_t>(num_nodes);
  const auto key = [n](const Eigen::Triplet<double>& t) {
    const std::uint64_t i = static_cast<std::uint64_t>(t.row() / 3);
    const std::uint64_t j = static_cast<std::uint64_t>(t.col() / 3);
    return std::min(i, j) * n + std::max(i, j);
  };
  active_.clear();
  for (const auto& t : k_outside) active_.push_back(key(t));
  for (const auto& t : c_outside) active_.push_back(key(t));
  std::sort(active_.begin(), active_.end());
  active_.erase(std::unique(active_.begin(), active_.end()), active_.end());
  bool changed = false;
  if (!std::includes(kept_.begin(), kept_.end(), active_.begin(), active_.end())) {
    merged_.clear();
    std::set_union(kept_.begin(), kept_.end(), active_.begin(), active_.end(),
                   std::back_inserter(merged_));
    kept_.swap(merged_);
    ++growths_;
    changed = true;
  }
  const double allowed = std::max(static_cast<double>(kStickyBlockSlack),
                                  kStickyBlockFactor * static_cast<double>(active_.size()));
  if (static_cast<double>(kept_.size() - active_.size()) > allowed) {
    kept_ = active_;
    ++resets_;
    return true;
  }
  // Explicit zeros for the kept blocks that are idle now (both lists are sorted).
  auto a = active_.begin();
  for (const std::uint64_t k : kept_) {
    while (a != active_.end() && *a < k) ++a;
    if (a != active_.end() && *a == k) continue;
    const int i = static_cast<int>(k / n), j = static_cast<int>(k % n);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) k_outside.emplace_back(3 * i + r, 3 * j + c, 0.0);
  }
  return changed;
}

}  // namespace fabricdrape
