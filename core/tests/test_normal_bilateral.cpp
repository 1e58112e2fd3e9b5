// Bilateral normal filtering, Zheng et al. 2011 (core/smoothing.h).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(NormalBilateral, ANoisyCubeKeepsItsRightAngledEdges) {
  // The angle between the two faces along every cube edge, at the defaults
  // with noise of 0.1 mean edges: within 2 degrees of 90 on average and 6 at
  // worst (measured 1.0 and 4.1; the noisy input: 10 and 35). With noise of
  // 0.2 the sides' angle over a 2-edge band stays within 4 degrees (2.6).
  const Mesh clean = test::cube(16);
  Mesh m = noisy(clean, 0.1);
  const auto before = test::sharp_edge_angles(m, clean);
  auto s = normal_bilateral_denoise(m);
  const auto after = test::sharp_edge_angles(m, clean);
  ASSERT_EQ(after.count, 12u * 16u);
  EXPECT_LT(after.mean_error_deg, 2.0);
  EXPECT_LT(after.max_error_deg, 6.0);
  EXPECT_GT(before.mean_error_deg, 5 * after.mean_error_deg);
  EXPECT_GT(s.mean_normal_change_deg, 1.0);
  Mesh rough = noisy(clean, 0.2);
  normal_bilateral_denoise(rough);
  EXPECT_LT(test::band_dihedral(rough, clean, 2 * mean_edge_length(clean)).mean_error_deg, 4.0);
}

TEST(NormalBilateral, ANoisyPlaneBecomesFlat) {
  Mesh m = noisy(test::plane(40, 40.0), 0.2);
  const double before = test::rms_z(m, true);
  normal_bilateral_denoise(m);
  EXPECT_LT(test::rms_z(m, true), 0.3 * before);  // off the (fixed) boundary (measured 0.20)
}

TEST(NormalBilateral, SigmaCIsInMeanEdgesOrTheCentroidSpacing) {
  Mesh m = noisy(test::icosphere(3), 0.1);
  const double e = mean_edge_length(m);
  Mesh a = m;
  auto s = normal_bilateral_denoise(a, {.sigma_c_edges = 1.5});
  EXPECT_DOUBLE_EQ(s.sigma_c, 1.5 * e);
  a = m;
  s = normal_bilateral_denoise(a);
  // Equilateral-ish triangles: centroids of edge neighbours about e / sqrt(3) apart.
  EXPECT_NEAR(s.sigma_c / e, 0.577, 0.03);
}

TEST(NormalBilateral, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](NormalBilateralParams p, int it = 1) {
    try {
      normal_bilateral_denoise(m, p, it);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.sigma_c_edges = -1}),
            "sigma_c_edges must be >= 0 (0 = the mean distance of adjacent face centroids) (got -1)");
  EXPECT_EQ(message({.sigma_s = 0}), "sigma_s must be > 0 (got 0)");
  EXPECT_EQ(message({.normal_iterations = 0}), "normal_iterations must be >= 1 (got 0)");
  EXPECT_EQ(message({.vertex_iterations = 0}), "vertex_iterations must be >= 1 (got 0)");
  EXPECT_EQ(message({}, -1), "iterations must be >= 0 (got -1)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(NormalBilateral, BoundariesThreadsAndCancel) {
  test::expect_normal_filter_basics(
      [](Mesh& m, int threads, const ProgressFn& progress) {
        return normal_bilateral_denoise(m, {.threads = threads}, 1, progress);
      },
      450);
}

TEST(NormalBilateral, CachingTheSpatialWeightsKeepsEveryBit) {
  // The weights' spatial part once a step (the default) or recomputed in
  // every normal iteration (no cache allowed): the same positions to the bit.
  const Mesh noisy = test::noisy(test::icosphere(4), 0.3, 5);
  Mesh cached = noisy, inline_ = noisy;
  NormalBilateralParams p;
  p.normal_iterations = 5;
  normal_bilateral_denoise(cached, p, 2);
  p.cache_bytes = 0;
  normal_bilateral_denoise(inline_, p, 2);
  ASSERT_EQ(cached.n_vertices(), inline_.n_vertices());
  std::size_t moved = 0;
  for (auto v : cached.vertices()) {
    EXPECT_EQ(cached.point(v), inline_.point(v)) << "vertex " << v.idx();
    moved += cached.point(v) != noisy.point(v);
  }
  EXPECT_GT(moved, cached.n_vertices() / 2);  // the filter did move them
}
