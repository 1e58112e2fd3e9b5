// The finder's and the evaluator's face order: faces by their first corner
// along the vertices' Morton curve, ties by face index.
#include "core/eval/triangles.h"
#include "core/topology.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

namespace {

// The definition, spelled as a sort of (slot of the first corner, face); on
// these meshes most slots are the first corner of several faces, so the ties
// are exercised.
std::vector<int> sorted_order(const bmd::Mesh& m, const std::vector<std::array<int, 3>>& corners) {
  const auto order = bmd::morton_order(m);
  std::vector<int> slot(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) slot[order[i]] = static_cast<int>(i);
  std::vector<std::pair<int, int>> key;
  for (std::size_t f = 0; f < corners.size(); ++f)
    key.emplace_back(std::min({slot[corners[f][0]], slot[corners[f][1]], slot[corners[f][2]]}), static_cast<int>(f));
  std::sort(key.begin(), key.end());
  std::vector<int> out;
  for (const auto& k : key) out.push_back(k.second);
  return out;
}

}  // namespace

TEST(EvalTriangles, FacesAlongCurveIsTheSortedOrder) {
  for (const bmd::Mesh& m : {bmd::test::icosphere(3), bmd::test::cube(5)}) {
    const auto corners = bmd::detail::face_corners(m);
    const auto order = bmd::detail::faces_along_curve(m, corners);
    ASSERT_EQ(order.size(), m.n_faces());
    EXPECT_EQ(order, sorted_order(m, corners));
    // And each vertex's place on the curve, when asked for.
    std::vector<int> slot;
    EXPECT_EQ(bmd::detail::faces_along_curve(m, corners, &slot), order);
    const auto curve = bmd::morton_order(m);
    ASSERT_EQ(slot.size(), curve.size());
    for (std::size_t i = 0; i < curve.size(); ++i) EXPECT_EQ(slot[curve[i]], static_cast<int>(i));
  }
}
