// The broad phase of the self-intersection count: every pair of boxes that
// overlap or touch, each once as (i, j) with i < j, whatever the threads.
#include "core/eval/box_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

namespace {

using bmd::detail::FloatBox;

std::vector<std::pair<int, int>> brute_force(const std::vector<FloatBox>& b) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < static_cast<int>(b.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(b.size()); ++j) {
      bool o = true;
      for (int k = 0; k < 3; ++k) o = o && b[i].lo[k] <= b[j].hi[k] && b[j].lo[k] <= b[i].hi[k];
      if (o) out.emplace_back(i, j);
    }
  return out;
}

}  // namespace

TEST(EvalBoxPairs, EveryOverlappingPairOnceOnAnyThreads) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> at(0.f, 10.f), size(0.f, 0.8f);
  std::vector<FloatBox> boxes(3000);
  for (auto& b : boxes)
    for (int k = 0; k < 3; ++k) b.lo[k] = at(rng), b.hi[k] = b.lo[k] + size(rng);
  // Two boxes that only touch (a shared face) count too.
  boxes[0] = {{20, 20, 20}, {21, 21, 21}};
  boxes[1] = {{21, 20, 20}, {22, 21, 21}};
  const auto expected = brute_force(boxes);
  ASSERT_GT(expected.size(), 1000u);  // enough pairs to spread over the threads
  for (int threads : {1, 2}) {
    auto got = bmd::detail::overlapping_box_pairs(boxes, threads);
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected) << threads << " threads";
  }
}
