// Jones, Durand, Desbrun 2003 (core/smoothing.h).
#include "core/errors.h"
#include "core/eval/evaluate.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(Jones, ANoisyPlaneBecomesFlat) {
  Mesh m = noisy(test::plane(40, 40.0), 0.2);
  const double before = test::rms_z(m);
  auto s = jones_denoise(m, {.sigma_f_edges = 2, .sigma_g_edges = 1}, 1);
  EXPECT_LT(test::rms_z(m), 0.3 * before);  // one pass (measured 0.26)
  EXPECT_GT(s.mean_triangles, 20.0);         // about pi (2 sigma_f)^2 / (area per triangle)
  EXPECT_TRUE(test::all_finite(m));
}

TEST(Jones, ACubesEdgesKeepTheirDihedralAngle) {
  // The sides' angle over a band of 2 mean edges around each edge: Jones et
  // al. keep it within 12 degrees of 90 on average (measured 10.6) while
  // removing the noise (theta halves); ten Laplacian steps round it by over
  // 40 degrees (measured 47).
  const Mesh clean = test::cube(16);
  const double band = 2 * mean_edge_length(clean);
  const Mesh input = noisy(clean, 0.1);
  Mesh m = input, lap = input;
  jones_denoise(m, {}, 1);
  laplacian_denoise(lap, {}, 10);
  const auto after = test::band_dihedral(m, clean, band);
  ASSERT_EQ(after.count, 12u * 16u);
  EXPECT_LT(after.mean_error_deg, 12.0);
  EXPECT_GT(test::band_dihedral(lap, clean, band).mean_error_deg, 40.0);
  EXPECT_LT(Evaluator(clean).evaluate(m).theta_deg, 0.5 * Evaluator(clean).evaluate(input).theta_deg);
}

TEST(Jones, IsolatedVerticesStayAndNothingIsNaN) {
  Mesh m = noisy(test::open_cylinder(32, 16), 0.3);
  auto iso = test::add_isolated_vertex(m);
  auto s = jones_denoise(m, {}, 1);
  EXPECT_EQ(m.point(iso), Vec3(50, 50, 50));
  EXPECT_EQ(s.vertices_fixed, 1u);
  EXPECT_TRUE(test::all_finite(m));
}

TEST(Jones, OneAndTwoThreadsGiveIdenticalBits) {
  const Mesh input = noisy(test::icosphere(5), 0.3);
  Mesh a = input, b = input;
  jones_denoise(a, {.threads = 1}, 1);
  jones_denoise(b, {.threads = 2}, 1);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  EXPECT_NE(positions_hash(a), positions_hash(input));
}

TEST(Jones, SigmasAreInMeanEdgesMeasuredOnce) {
  // Scaling the mesh scales the result: the sigmas follow the mean edge.
  const Mesh input = noisy(test::icosphere(3), 0.3);
  Mesh a = input, b = input;
  for (auto v : b.vertices()) b.set_point(v, b.point(v) * 4.0);
  jones_denoise(a, {}, 1);
  jones_denoise(b, {}, 1);
  for (auto v : a.vertices()) EXPECT_LT((a.point(v) * 4.0 - b.point(v)).norm(), 1e-12);
}

TEST(Jones, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](JonesParams p, int it = 1) {
    try {
      jones_denoise(m, p, it);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.sigma_f_edges = 0}), "sigma_f_edges must be > 0 (got 0)");
  EXPECT_EQ(message({.sigma_g_edges = -1}), "sigma_g_edges must be > 0 (got -1)");
  EXPECT_EQ(message({.sigma_f_edges = INFINITY}), "sigma_f_edges must be > 0 (got inf)");
  EXPECT_EQ(message({}, -1), "iterations must be >= 0 (got -1)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(Jones, CancelLeavesTheMeshUnchanged) {
  Mesh m = noisy(test::icosphere(5), 0.3);
  const auto h = positions_hash(m);
  for (int at : {1, 15}) {  // in the mollification, in the pass
    test::CancelAt cancel{at};
    EXPECT_THROW(jones_denoise(m, {.threads = 1}, 1, cancel.fn()), Cancelled);
    EXPECT_EQ(cancel.calls, at);
    EXPECT_EQ(positions_hash(m), h);
  }
}
