// Pairs of overlapping axis-aligned boxes (internal), found by Embree's
// collision query over its BVH of the boxes: the broad phase of the
// self-intersection test, run on clusters of faces.
#pragma once

#include <utility>
#include <vector>

namespace bmd::detail {

struct FloatBox {
  float lo[3], hi[3];  // model units, rounded outwards from the exact bounds
};

// Every pair (i, j), i < j, of boxes that overlap or touch, each once, built
// and searched on at most `threads` threads (0 = all). The set does not depend
// on the thread count; the order does (sort what must be ordered).
std::vector<std::pair<int, int>> overlapping_box_pairs(const std::vector<FloatBox>& boxes, int threads);

}  // namespace bmd::detail
