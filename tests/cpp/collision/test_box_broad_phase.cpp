// Tests of the box broad phase (box_broad_phase.hpp): the self pairs found in two halves
// (split at a median cut, on two lanes or one) are those of one CGAL call and of brute
// force, each once, and do not depend on the lanes.
#include "fabricdrape/collision/box_broad_phase.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fabricdrape/common/task_pair.hpp"

using namespace fabricdrape;

TEST(BoxBroadPhase, TwoHalvesGiveEachSelfPairOnceWithOrWithoutAHelper) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0, 1), S(0, 0.05);
  TaskPair lanes(2);
  for (int trial = 0; trial < 4; ++trial) {
    // 600 boxes in a slab (so one axis spreads most), some of them empty, some equal.
    std::vector<Aabb> boxes(600);
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (i % 97 == 5) continue;  // empty: meets nothing
      if (i % 50 == 7) {
        boxes[i] = boxes[i - 1];
        continue;
      }
      const Eigen::Vector3d c(trial == 2 ? 0.2 * U(rng) : U(rng), 0.3 * U(rng),
                              trial == 2 ? U(rng) : 0.2 * U(rng));
      boxes[i].extend(c);
      boxes[i].extend(c + Eigen::Vector3d(S(rng), S(rng), S(rng)));
    }
    std::vector<std::pair<int, int>> one, ref;
    overlapping_box_pairs(boxes, one);
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i)
      for (int j = i + 1; j < static_cast<int>(boxes.size()); ++j)
        if (boxes[i].overlaps(boxes[j])) ref.emplace_back(i, j);
    ASSERT_GT(ref.size(), 300u);
    std::array<std::vector<std::pair<int, int>>, 2> halves, halves2;
    overlapping_box_pairs(boxes, halves, nullptr);
    overlapping_box_pairs(boxes, halves2, &lanes);
    EXPECT_EQ(halves[0], halves2[0]);
    EXPECT_EQ(halves[1], halves2[1]);
    EXPECT_GT(halves[0].size(), ref.size() / 4);  // both halves do a share of the work
    EXPECT_GT(halves[1].size(), ref.size() / 4);
    std::vector<std::pair<int, int>> all = halves[0];
    all.insert(all.end(), halves[1].begin(), halves[1].end());
    std::sort(all.begin(), all.end());
    std::sort(one.begin(), one.end());
    EXPECT_EQ(all, ref) << "trial " << trial;  // each pair once: sizes match too
    EXPECT_EQ(one, ref) << "trial " << trial;
  }
}
