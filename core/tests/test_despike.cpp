// Impulses set back onto the surface (despike.h): on generated shapes the
// impulses return to the surface, the rest stays where it was, and smooth
// curvature or a cube's edges are not taken for impulses.
#include "core/errors.h"
#include "core/eval/despike.h"
#include "core/noise.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>

using namespace bmd;

namespace {

// Every `every`-th vertex of the plane's inside moved along z by +-amp
// (alternating), the moved vertices returned.
std::set<int> add_impulses(Mesh& m, int every, double amp) {
  // (Along z: on the sphere that is off the surface too.)
  std::set<int> out;
  int k = 0;
  for (auto v : m.vertices()) {
    if (m.is_boundary(v) || v.idx() % every) continue;
    Vec3 p = m.point(v);
    p[2] += (k++ % 2 ? -amp : amp);
    m.set_point(v, p);
    out.insert(v.idx());
  }
  return out;
}

}  // namespace

TEST(Despike, PutsAPlanesImpulsesBackAndLeavesTheRestAlone) {
  Mesh m = test::plane(40);
  const double e = mean_edge_length(m);
  const std::set<int> impulses = add_impulses(m, 17, 0.8 * e);
  const DespikeResult r = despike(m);
  EXPECT_EQ(r.moved, impulses.size());
  for (auto v : m.vertices()) {
    const Vec3& p = r.positions[std::size_t(v.idx())];
    if (impulses.count(v.idx())) EXPECT_NEAR(p[2], 0.0, 1e-9 * e) << "impulse " << v.idx();
    else EXPECT_EQ(p, m.point(v)) << "vertex " << v.idx();
  }
}

TEST(Despike, FindsImpulsesAboveAGaussianBulk) {
  // Gaussian noise of 0.05 mean edges everywhere, impulses of 0.8 (16 sigma)
  // on one vertex in 17: all are found, and the bulk's own tail (beyond
  // 4 sigma of the ring fit) adds at most a few.
  Mesh m = test::noisy(test::plane(40), 0.05, 3);
  const double e = mean_edge_length(m);
  const std::set<int> impulses = add_impulses(m, 17, 0.8 * e);
  const DespikeResult r = despike(m, {.sigma = 0.05 * e});
  std::size_t found = 0;
  for (int v : impulses) found += r.positions[std::size_t(v)] != m.point(Mesh::VertexHandle(v));
  EXPECT_EQ(found, impulses.size());
  EXPECT_LE(r.moved, impulses.size() + m.n_vertices() / 200);
}

TEST(Despike, TakesNeitherCurvatureNorACubesEdgesForImpulses) {
  EXPECT_EQ(despike(test::icosphere(4)).moved, 0u);
  EXPECT_EQ(despike(test::cube(16)).moved, 0u);
}

TEST(Despike, GivesTheSameBitsOnAnyNumberOfThreads) {
  Mesh m = test::noisy(test::icosphere(4), 0.1, 5);
  const double e = mean_edge_length(m);
  add_impulses(m, 13, 2 * e);
  const DespikeResult one = despike(m, {.sigma = 0.1 * e, .threads = 1});
  const DespikeResult two = despike(m, {.sigma = 0.1 * e, .threads = 2});
  EXPECT_GT(one.moved, 0u);
  EXPECT_EQ(one.moved, two.moved);
  EXPECT_EQ(one.positions, two.positions);
}

TEST(Despike, RefusesBadParameters) {
  const Mesh m = test::plane(4);
  try {
    despike(m, {.sigma = -1});
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "despike: sigma must be a finite number >= 0 (got -1.000000)");
  }
  EXPECT_THROW(despike(m, {.clip = 0}), InvalidArgument);
  EXPECT_THROW(despike(m, {.sigma = std::nan("")}), InvalidArgument);
}
