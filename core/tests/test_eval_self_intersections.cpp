// Self-intersection counts on constructed meshes with known pairs
// (core/eval/self_intersections.cpp).
#include "core/eval/self_intersections.h"
#include "core/eval/face_pairs.h"
#include "fixtures.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <random>
#include <set>

using namespace bmd;

namespace {

Mesh soup(std::initializer_list<Vec3> pts, std::initializer_list<std::array<int, 3>> faces) {
  Mesh m;
  std::vector<Mesh::VertexHandle> vh;
  for (const auto& p : pts) vh.push_back(m.add_vertex(p));
  for (const auto& f : faces) EXPECT_TRUE(m.add_face(vh[f[0]], vh[f[1]], vh[f[2]]).is_valid());
  return m;
}

// Every pair of faces sharing no vertex that CGAL says intersect: the
// reference for what the clustered broad phase must find (pairs sharing
// vertices have their own constructed tests above).
std::set<std::pair<int, int>> disjoint_crossings_brute_force(const Mesh& m) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<K::Triangle_3> t;
  std::vector<std::array<int, 3>> c;
  for (auto f : m.faces()) {
    std::array<int, 3> idx{};
    std::array<K::Point_3, 3> p;
    int k = 0;
    for (auto v : m.fv_range(f)) {
      idx[k] = v.idx();
      const Vec3& q = m.point(v);
      p[k++] = K::Point_3(q[0], q[1], q[2]);
    }
    c.push_back(idx);
    t.emplace_back(p[0], p[1], p[2]);
  }
  std::set<std::pair<int, int>> out;
  for (std::size_t f = 0; f < t.size(); ++f)
    for (std::size_t g = f + 1; g < t.size(); ++g) {
      bool shares = false;
      for (int a : c[f])
        for (int b : c[g]) shares |= a == b;
      if (!shares && !t[f].is_degenerate() && !t[g].is_degenerate() && CGAL::do_intersect(t[f], t[g]))
        out.insert({static_cast<int>(f), static_cast<int>(g)});
    }
  return out;
}

// Every vertex moved by a seeded random offset in a cube of half-side `amount`
// (model units): crumpling in every direction, not only along normals.
Mesh jittered(Mesh m, double amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  for (auto v : m.vertices()) {
    const double dx = u(rng), dy = u(rng), dz = u(rng);
    m.set_point(v, m.point(v) + Vec3(dx, dy, dz));
  }
  return m;
}

std::set<std::pair<int, int>> disjoint_only(const Mesh& m, const std::vector<std::pair<int, int>>& pairs) {
  std::set<std::pair<int, int>> out;
  for (auto [f, g] : pairs) {
    bool shares = false;
    for (auto a : m.fv_range(m.face_handle(f)))
      for (auto b : m.fv_range(m.face_handle(g))) shares |= a == b;
    if (!shares) out.insert({f, g});
  }
  return out;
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

TEST(EvalSelfIntersections, CrumpledSphereMatchesBruteForce) {
  // Offsets of up to 0.25 (about 2.5 edges) crumple a 1,280-face sphere (80
  // clusters) into crossings between faces far apart in the face order.
  const Mesh m = jittered(test::icosphere(3), 0.25, 11);
  const auto expected = disjoint_crossings_brute_force(m);
  ASSERT_GT(expected.size(), 50u);
  std::vector<std::pair<int, int>> one, two;
  count_self_intersections(m, &one, 1);
  count_self_intersections(m, &two, 2);
  EXPECT_EQ(one, two);
  EXPECT_TRUE(std::is_sorted(one.begin(), one.end()));
  EXPECT_EQ(disjoint_only(m, one), expected);
  // Big meshes make each face's geometry per work item instead of keeping it.
  std::vector<std::pair<int, int>> per_item;
  SelfIntersectionFinder(0).count(m, &per_item, 2);
  EXPECT_EQ(per_item, one);
}

TEST(EvalSelfIntersections, FinderFollowsStepsAndNewConnectivity) {
  // One finder across changing positions and then another mesh: every
  // answer equals a fresh count of the same mesh.
  SelfIntersectionFinder finder;
  Mesh m = test::icosphere(3);
  std::vector<std::pair<int, int>> kept, fresh;
  EXPECT_EQ(finder.count(m, &kept), 0u);
  for (std::uint64_t seed : {3u, 4u, 5u}) {
    const Mesh step = jittered(m, 0.05 * static_cast<double>(seed), static_cast<unsigned>(seed));
    const std::size_t n = finder.count(step, &kept, 2);
    EXPECT_EQ(n, count_self_intersections(step, &fresh, 1)) << "seed " << seed;
    EXPECT_EQ(kept, fresh) << "seed " << seed;
    if (seed == 5) {
      EXPECT_GT(n, 10u);  // crumpled enough to cross
    }
  }
  // Releasing the scratch between counts keeps the layout and the answers.
  const Mesh crumpled = jittered(m, 0.25, 5);
  const std::size_t with_scratch = finder.bytes();
  finder.release_scratch();
  EXPECT_LT(finder.bytes(), with_scratch / 3);
  EXPECT_GT(finder.bytes(), 0u);  // the layout stays
  EXPECT_EQ(finder.count(crumpled, &kept, 2), count_self_intersections(crumpled, &fresh, 1));
  EXPECT_EQ(kept, fresh);
  const Mesh other = jittered(test::cube(6), 0.3, 9);
  const std::size_t n = finder.count(other, &kept);
  EXPECT_GT(n, 10u);
  EXPECT_EQ(n, count_self_intersections(other, &fresh));
  EXPECT_EQ(kept, fresh);
  EXPECT_EQ(disjoint_only(other, kept), disjoint_crossings_brute_force(other));
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

K::Point_3 kp(const Vec3& v) { return {v[0], v[1], v[2]}; }

// The header's definition, straight from CGAL's exact tests: the same face
// twice crosses; a shared edge only folded onto itself (coplanar, the other
// corners on the same side); a shared vertex only where an edge opposite it
// meets the other face; otherwise whether the triangles meet at all.
bool crosses_by_definition(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g) {
  std::vector<int> gk_shared, fk_of;  // g's shared corners, and where they are in f
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      if (gi[k] == fi[j]) gk_shared.push_back(k), fk_of.push_back(j);
  const K::Triangle_3 tf(kp(f[0]), kp(f[1]), kp(f[2])), tg(kp(g[0]), kp(g[1]), kp(g[2]));
  if (gk_shared.size() == 3) return true;
  if (gk_shared.size() == 2) {
    const int fo = 3 - fk_of[0] - fk_of[1], go = 3 - gk_shared[0] - gk_shared[1];
    const auto a = kp(f[fk_of[0]]), b = kp(f[fk_of[1]]);
    return CGAL::orientation(a, b, kp(f[fo]), kp(g[go])) == CGAL::COPLANAR &&
           CGAL::coplanar_orientation(a, b, kp(f[fo]), kp(g[go])) == CGAL::POSITIVE;
  }
  if (gk_shared.size() == 1) {
    const int gk = gk_shared[0], fk = fk_of[0];
    const K::Segment_3 fe(kp(f[(fk + 1) % 3]), kp(f[(fk + 2) % 3])), ge(kp(g[(gk + 1) % 3]), kp(g[(gk + 2) % 3]));
    return CGAL::do_intersect(fe, tg) || CGAL::do_intersect(ge, tf);
  }
  return CGAL::do_intersect(tf, tg);
}

}  // namespace

TEST(EvalSelfIntersections, PairTestsMatchTheDefinitionOnGeneratedPairs) {
  // Pairs sharing three, two, one or no corners, on a coarse integer grid
  // (so that coplanar pairs, folds, overlaps and touching corners are
  // common) and at random double positions near each other. The count's
  // cheap first test may only say "beside" for pairs that do not cross, and
  // its whole decision must agree with CGAL's.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> grid(-2, 2);
  std::uniform_real_distribution<double> near(-1.0, 1.0);
  std::size_t tried[4] = {}, crossing[4] = {}, beside[4] = {};
  for (int n = 0; n < 120000; ++n) {
    const bool on_grid = n % 2 == 0;
    auto point = [&] {
      return on_grid ? Vec3(grid(rng), grid(rng), grid(rng)) : Vec3(near(rng), near(rng), near(rng));
    };
    const int shared = n / 2 % 4;
    Vec3 pos[6];
    for (auto& p : pos) p = point();
    // f is vertices 0, 1, 2; g takes `shared` of them (in a shuffled order
    // and orientation) and the rest from 3, 4, 5.
    std::array<int, 3> fi = {0, 1, 2}, gi = {3, 4, 5};
    std::array<int, 3> pick = {0, 1, 2};
    std::shuffle(pick.begin(), pick.end(), rng);
    for (int k = 0; k < shared; ++k) gi[k] = pick[k];
    std::shuffle(gi.begin(), gi.end(), rng);
    const Vec3 f[3] = {pos[fi[0]], pos[fi[1]], pos[fi[2]]}, g[3] = {pos[gi[0]], pos[gi[1]], pos[gi[2]]};
    if (CGAL::collinear(kp(f[0]), kp(f[1]), kp(f[2])) || CGAL::collinear(kp(g[0]), kp(g[1]), kp(g[2]))) continue;
    const bool expected = crosses_by_definition(fi, gi, f, g);
    ++tried[shared], crossing[shared] += expected;
    const bool fast_fg = detail::face_pair_beside(fi, gi, f, g), fast_gf = detail::face_pair_beside(gi, fi, g, f);
    beside[shared] += fast_fg || fast_gf;
    if (expected) {
      ASSERT_FALSE(fast_fg) << "pair " << n << " shares " << shared;
      ASSERT_FALSE(fast_gf) << "pair " << n << " shares " << shared;
    }
    ASSERT_EQ(detail::face_pair_crosses(fi, gi, f, g), expected) << "pair " << n << " shares " << shared;
    ASSERT_EQ(detail::face_pair_crosses(gi, fi, g, f), expected) << "pair " << n << " shares " << shared;
  }
  // Every kind of pair came often, crossing and not, and the cheap test
  // settled many of those that do not cross.
  for (int s = 0; s < 3; ++s) {
    SCOPED_TRACE(s);
    EXPECT_GT(tried[s], 10000u);
    EXPECT_GT(crossing[s], 500u);
    EXPECT_LT(crossing[s], tried[s] - 500);
    EXPECT_GT(beside[s], (tried[s] - crossing[s]) / 4);
  }
  EXPECT_EQ(crossing[3], tried[3]);
  EXPECT_EQ(beside[3], 0u);
}

namespace {

// `copies` faces over one triangle, each on vertices of its own (what a
// loader makes of `f 1 2 3` repeated: the half-edge mesh cannot share them),
// and one upright triangle through it.
Mesh repeated_triangle(int copies) {
  Mesh m;
  for (int i = 0; i < copies; ++i) {
    auto a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(0, 1, 0));
    m.add_face(a, b, c);
  }
  auto a = m.add_vertex(Vec3(0.2, 0.2, -1)), b = m.add_vertex(Vec3(0.3, 0.2, 1)), c = m.add_vertex(Vec3(0.2, 0.3, 1));
  m.add_face(a, b, c);
  return m;
}

}  // namespace

TEST(EvalSelfIntersections, DuplicateFacesCountWithoutQuadraticWork) {
  const int n = 3000;  // 4.5M pairs among the copies: tested one by one they would be 4.5M exact tests
  const Mesh m = repeated_triangle(n);
  std::vector<std::pair<int, int>> pairs;
  SelfIntersectionCount c;
  const std::size_t count = count_self_intersections(m, &pairs, 1, &c);
  const std::size_t expected = std::size_t(n) * (n - 1) / 2 + n;  // among the copies, and each with the upright one
  EXPECT_EQ(count, expected);
  EXPECT_EQ(c.pairs, expected);
  EXPECT_EQ(c.duplicate_faces, std::size_t(n - 1));
  EXPECT_TRUE(c.complete);
  EXPECT_TRUE(c.listed_all);
  ASSERT_EQ(pairs.size(), expected);
  EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
  EXPECT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end());  // no pair twice
  EXPECT_EQ(pairs.back(), std::make_pair(n - 1, n));  // the last copy with the upright face
  std::vector<std::pair<int, int>> two;
  EXPECT_EQ(count_self_intersections(m, &two, 2), expected);
  EXPECT_EQ(two, pairs);
}

// Duplicates are a matter of positions, which steps change: a finder kept
// across steps must not carry the sets of a previous count.
TEST(EvalSelfIntersections, DuplicatesMovedApartNoLongerCount) {
  Mesh m = repeated_triangle(3000);
  SelfIntersectionFinder finder;
  SelfIntersectionCount c;
  EXPECT_EQ(finder.count(m, nullptr, 1, &c), std::size_t(3000) * 2999 / 2 + 3000);
  EXPECT_EQ(c.duplicate_faces, 2999u);
  for (auto v : m.vertices())  // each copy 3 units above the one before: no two overlap
    if (v.idx() < 3 * 3000) m.set_point(v, m.point(v) + Vec3(0, 0, 3.0 * (v.idx() / 3)));
  EXPECT_EQ(finder.count(m, nullptr, 1, &c), 1u);  // only the first copy still meets the upright face
  EXPECT_EQ(c.duplicate_faces, 0u);
}

TEST(EvalSelfIntersections, AFanOverItselfStopsAtTheBudgetTheSameForAnyThreads) {
  // 6000 thin coplanar triangles, all sharing the centre and all boxes
  // overlapping: 18M candidate pairs, over the budget of 64 per face + 2^22.
  Mesh m;
  const int n = 6000;
  std::vector<Mesh::VertexHandle> v{m.add_vertex(Vec3(0, 0, 0))};
  for (int i = 0; i <= n; ++i) {
    const double t = 0.5 * M_PI * i / n;  // a quarter disc: every face box contains the centre
    v.push_back(m.add_vertex(Vec3(std::cos(t), std::sin(t), 0)));
  }
  for (int i = 1; i <= n; ++i) m.add_face(v[0], v[std::size_t(i)], v[std::size_t(i) + 1]);
  SelfIntersectionCount one, two;
  std::vector<std::pair<int, int>> p1, p2;
  count_self_intersections(m, &p1, 1, &one);
  count_self_intersections(m, &p2, 2, &two);
  EXPECT_FALSE(one.complete);
  EXPECT_EQ(one.pairs, 0u);  // a fan touches itself only along its edges
  EXPECT_EQ(two.complete, one.complete);
  EXPECT_EQ(p1, p2);
}
