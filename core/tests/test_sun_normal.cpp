// Sun, Rosin, Martin & Langbein 2007's thresholded normal filtering (core/smoothing.h).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(SunNormal, ANoisyCubeKeepsItsEdges) {
  // Faces across a cube edge (90 degrees, n_i . n_j = 0 < T) never mix, so
  // the edges stay: with noise of 0.1 mean edges the angle at every edge is
  // within 2 degrees of 90 on average, five times better than the input.
  const Mesh clean = test::cube(16);
  Mesh m = noisy(clean, 0.1);
  const auto before = test::sharp_edge_angles(m, clean);
  const auto s = sun_normal_denoise(m);
  const auto after = test::sharp_edge_angles(m, clean);
  ASSERT_EQ(after.count, 12u * 16u);
  EXPECT_LT(after.mean_error_deg, 2.0);
  EXPECT_GT(before.mean_error_deg, 5 * after.mean_error_deg);
  EXPECT_GT(s.mean_normal_change_deg, 1.0);
}

TEST(SunNormal, ANoisyPlaneBecomesFlat) {
  Mesh m = noisy(test::plane(40, 40.0), 0.2);
  const double before = test::rms_z(m, true);
  sun_normal_denoise(m);
  EXPECT_LT(test::rms_z(m, true), 0.3 * before);
}

TEST(SunNormal, AThresholdOfOneChangesNoNormal) {
  // Only a face itself passes T = 1 (to rounding): a noisy sphere's faces keep their normals.
  Mesh m = noisy(test::icosphere(3), 0.2);
  const auto s = sun_normal_denoise(m, {.threshold = 1.0});
  EXPECT_LT(s.mean_normal_change_deg, 1e-5);
}

TEST(SunNormal, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](SunNormalParams p) {
    try {
      sun_normal_denoise(m, p);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.threshold = -0.1}), "threshold must be in [0, 1] (got -0.1)");
  EXPECT_EQ(message({.threshold = 1.5}), "threshold must be in [0, 1] (got 1.5)");
  EXPECT_EQ(message({.normal_iterations = 0}), "normal_iterations must be >= 1 (got 0)");
  EXPECT_EQ(message({.vertex_iterations = 0}), "vertex_iterations must be >= 1 (got 0)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(SunNormal, BoundariesThreadsAndCancel) {
  test::expect_normal_filter_basics(
      [](Mesh& m, int threads, const ProgressFn& progress) {
        return sun_normal_denoise(m, {.threads = threads}, 1, progress);
      },
      450);
}
