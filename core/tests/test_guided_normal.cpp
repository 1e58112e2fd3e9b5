// Guided mesh normal filtering, Zhang et al. 2015 (core/smoothing.h).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(GuidedNormal, ANoisyCubeKeepsItsEdges) {
  // At the defaults with noise of 0.2 mean edges: the angle between the two
  // faces at every cube edge is within 10 degrees of 90 on average (measured
  // 8.1; the noisy input 19.5), and over a band of two mean edges within 3
  // (2.6, bilateral normal filtering 2.4). At the very edge it does worse
  // than bilateral normal filtering here (3.7), and not yet explained; on
  // the Fandisk0.3 pair it does better (theta 3.27 against 3.49 after a step).
  const Mesh clean = test::cube(16);
  const Mesh input = noisy(clean, 0.2);
  Mesh g = input;
  const auto s = guided_normal_denoise(g);
  const auto before = test::sharp_edge_angles(input, clean), after = test::sharp_edge_angles(g, clean);
  ASSERT_EQ(after.count, 12u * 16u);
  EXPECT_LT(after.mean_error_deg, 10.0);
  EXPECT_GT(before.mean_error_deg, 2 * after.mean_error_deg);
  EXPECT_LT(test::band_dihedral(g, clean, 2 * mean_edge_length(clean)).mean_error_deg, 3.0);
  EXPECT_GT(s.mean_normal_change_deg, 1.0);
}

TEST(GuidedNormal, ANoisyPlaneBecomesFlat) {
  Mesh m = noisy(test::plane(40, 40.0), 0.2);
  const double before = test::rms_z(m, true);
  guided_normal_denoise(m);
  EXPECT_LT(test::rms_z(m, true), 0.3 * before);
}

TEST(GuidedNormal, SigmaCIsInMeanEdgesOrTheCentroidSpacing) {
  Mesh m = noisy(test::icosphere(3), 0.1);
  const double e = mean_edge_length(m);
  Mesh a = m;
  auto s = guided_normal_denoise(a, {.sigma_c_edges = 1.5});
  EXPECT_DOUBLE_EQ(s.sigma_c, 1.5 * e);
  a = m;
  s = guided_normal_denoise(a);
  EXPECT_NEAR(s.sigma_c / e, 0.577, 0.03);
}

TEST(GuidedNormal, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](GuidedNormalParams p, int it = 1) {
    try {
      guided_normal_denoise(m, p, it);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.sigma_c_edges = -1}),
            "sigma_c_edges must be >= 0 (0 = the mean distance of adjacent face centroids) (got -1)");
  EXPECT_EQ(message({.sigma_r = 0}), "sigma_r must be > 0 (got 0)");
  EXPECT_EQ(message({.normal_iterations = 0}), "normal_iterations must be >= 1 (got 0)");
  EXPECT_EQ(message({.vertex_iterations = 0}), "vertex_iterations must be >= 1 (got 0)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(GuidedNormal, BoundariesThreadsAndCancel) {
  test::expect_normal_filter_basics(
      [](Mesh& m, int threads, const ProgressFn& progress) {
        return guided_normal_denoise(m, {.threads = threads}, 1, progress);
      },
      700);
}
