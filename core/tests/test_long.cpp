// Long runs: 1,000 filter iterations must neither drift to NaN nor blow the
// shape up, and keep the vertex count. Labelled `long`; in the normal suite it
// takes a few seconds (Release).
//
// What 1,000 iterations do to a noisy unit sphere (icosphere level 3, noise
// 0.3 mean edges, sigma_c = 1 mean edge): without volume preservation the
// filter shrinks it, as the paper says, down to a flat remnant of about a
// quarter of its size (volume ~0) where it stops; with volume preservation it
// keeps the volume exactly but turns lumpy (extent ~1.5x) and settles by about
// 300 iterations. Neither grows without bound.
#include "core/filter/bilateral.h"
#include "core/noise.h"
#include "core/volume.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

namespace {

double extent(const Mesh& m) {
  auto s = summarize(m);
  return (s.bbox_max - s.bbox_min).max();
}

void expect_sane(const Mesh& m, std::size_t nv, double max_extent, const std::string& what) {
  ASSERT_EQ(m.n_vertices(), nv) << what;
  for (auto v : m.vertices()) {
    const Vec3& p = m.point(v);
    ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) << what << " vertex " << v.idx();
  }
  EXPECT_LE(extent(m), max_extent) << what;
}

Mesh noisy_sphere(int level = 3) {
  Mesh m = test::icosphere(level);
  NoiseParams np;
  np.sigma = 0.3;
  add_noise(m, np);
  return m;
}

void thousand_steps(Mesh& m, BilateralParams p, double max_extent, bool shrinks) {
  const std::size_t nv = m.n_vertices();
  const double v0 = signed_volume(m).volume;
  BilateralFilter filter(m);
  for (int i = 1; i <= 1000; ++i) {
    auto s = filter.step(m, p);
    ASSERT_TRUE(std::isfinite(s.max_displacement) && std::isfinite(s.volume_after)) << i;
    if (i % 100 == 0) {
      expect_sane(m, nv, max_extent, "iteration " + std::to_string(i));
      const double v = signed_volume(m).volume;
      if (shrinks)
        EXPECT_LE(std::abs(v), v0 * (1 + 1e-9)) << i;
      else
        EXPECT_NEAR(v, v0, 1e-9 * v0) << i;
    }
  }
}

}  // namespace

// Level 2 here: once the sphere has shrunk below rho every vertex has all the
// others as neighbours, so each step costs n^2 (level 3: ~9 s for 1,000 steps).
TEST(LongRun, ThousandIterationsFixedSigmas) {
  Mesh m = noisy_sphere(2);
  const double e0 = extent(m);
  BilateralParams p;
  p.sigma_c = mean_edge_length(m);
  p.sigma_s = 0.35 * p.sigma_c;
  p.threads = 2;
  thousand_steps(m, p, e0, true);
}

TEST(LongRun, ThousandIterationsAdaptive) {
  Mesh m = noisy_sphere();
  const double e0 = extent(m);
  BilateralParams p;
  p.adaptive = true;
  p.threads = 2;
  thousand_steps(m, p, e0, true);
}

TEST(LongRun, ThousandIterationsPreservingVolume) {
  Mesh m = noisy_sphere();
  const double e0 = extent(m);
  BilateralParams p;
  p.sigma_c = mean_edge_length(m);
  p.sigma_s = 0.35 * p.sigma_c;
  p.preserve_volume = true;
  p.threads = 2;
  thousand_steps(m, p, 2 * e0, false);
}

TEST(LongRun, ThousandIterationsOnAnOpenMesh) {
  Mesh m = test::open_cylinder(32, 16);
  NoiseParams np;
  np.sigma = 0.3;
  add_noise(m, np);
  const double e0 = extent(m);
  BilateralParams p;
  p.sigma_c = mean_edge_length(m);
  p.sigma_s = 0.35 * p.sigma_c;
  p.threads = 2;
  bilateral_denoise(m, p, 1000);
  // The radius shrinks while the rims drift a little along the axis: over the
  // run the extent wanders within about 0.5% of the noisy start (either side),
  // so the bound allows 5%; growing without bound would break it.
  expect_sane(m, 32 * 17, 1.05 * e0, "open cylinder");
}
