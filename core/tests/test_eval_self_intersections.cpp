// Self-intersection counts on constructed meshes with known pairs
// (core/eval/self_intersections.cpp).
#include "core/self_intersections.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <initializer_list>

using namespace bmd;

namespace {

Mesh soup(std::initializer_list<Vec3> pts, std::initializer_list<std::array<int, 3>> faces) {
  Mesh m;
  std::vector<Mesh::VertexHandle> vh;
  for (const auto& p : pts) vh.push_back(m.add_vertex(p));
  for (const auto& f : faces) EXPECT_TRUE(m.add_face(vh[f[0]], vh[f[1]], vh[f[2]]).is_valid());
  return m;
}

}  // namespace

TEST(EvalSelfIntersections, TwoCrossingTriangles) {
  // A horizontal triangle pierced by a vertical one through its middle.
  Mesh m = soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {1.5, -1, 0}},
                {{0, 1, 2}, {3, 5, 4}});
  std::vector<std::pair<int, int>> pairs;
  EXPECT_EQ(count_self_intersections(m, &pairs), 1u);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(0, 1));
  auto flags = intersecting_face_flags(m.n_faces(), pairs);
  EXPECT_EQ(flags, (std::vector<std::uint8_t>{1, 1}));
}

TEST(EvalSelfIntersections, SeparateTrianglesDoNotCount) {
  Mesh m = soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0.5}, {1, 0, 0.5}, {0, 1, 0.5}}, {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(count_self_intersections(m), 0u);
}

TEST(EvalSelfIntersections, SharedEdgeTouchesOnly) {
  // A bent pair and a flat pair across a shared edge: touching, not crossing.
  Mesh bent = soup({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0.7}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(bent), 0u);
  Mesh flat = soup({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(flat), 0u);
}

TEST(EvalSelfIntersections, SharedEdgeFoldedOntoItselfCounts) {
  // The second face lies in the first's plane on the same side of the edge.
  Mesh fold = soup({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 0.5, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(count_self_intersections(fold), 1u);
}

TEST(EvalSelfIntersections, SharedVertexTouchesOnly) {
  // Two faces meeting at vertex 0 only, at an angle.
  Mesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0.3}, {-1, -1, 0.5}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(m), 0u);
}

TEST(EvalSelfIntersections, SharedVertexPiercingCounts) {
  // Faces sharing vertex 0; the second's far edge passes through the first.
  Mesh m = soup({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(count_self_intersections(m), 1u);
}

TEST(EvalSelfIntersections, ClosedSphereHasNone) {
  EXPECT_EQ(count_self_intersections(test::icosphere(3)), 0u);
  EXPECT_EQ(count_self_intersections(test::cube(4)), 0u);
}

TEST(EvalSelfIntersections, PushedThroughVertexAndThreads) {
  // One vertex of a sphere pushed out through the far side: its faces cross
  // the faces around the antipode.
  Mesh m = test::icosphere(2);
  auto v = m.vertex_handle(0);
  m.set_point(v, -1.5 * m.point(v));
  std::vector<std::pair<int, int>> one, two;
  const std::size_t n1 = count_self_intersections(m, &one, 1), n2 = count_self_intersections(m, &two, 2);
  EXPECT_GT(n1, 0u);
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(one, two);
  for (auto [f, g] : one) EXPECT_LT(f, g);
}
