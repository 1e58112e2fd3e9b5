// He & Schaefer 2013's L0 minimisation (core/smoothing.h, smoothing/l0.cpp).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(L0, ANoisyCubeKeepsItsEdgesAndFlattensItsSides) {
  // The cube's 90 degree edges are what the L0 norm keeps (their D != 0);
  // the sides, where D is only noise, become flat. Tolerances: the angle at
  // the edges within 3 degrees of 90 on average (the input is 8 off), the
  // sides' normal error below a third of the input's.
  const Mesh clean = test::cube(12);
  Mesh m = noisy(clean, 0.1);
  const auto before = test::sharp_edge_angles(m, clean);
  auto side_error = [&](const Mesh& r) {
    double sum = 0;
    std::size_t n = 0;
    for (auto f : r.faces()) {
      const Vec3 c = test::unit_face_normal(clean, clean.face_handle(f.idx()));
      const double d = std::clamp(OpenMesh::dot(test::unit_face_normal(r, f), c), -1.0, 1.0);
      sum += std::acos(d) * 180.0 / M_PI;
      ++n;
    }
    return sum / double(n);
  };
  const double sides_before = side_error(m);
  const L0Stats s = l0_denoise(m);
  const auto after = test::sharp_edge_angles(m, clean);
  ASSERT_EQ(after.count, 12u * 12u);
  EXPECT_LT(after.mean_error_deg, 3.0) << "before " << before.mean_error_deg;
  EXPECT_LT(side_error(m), sides_before / 3) << "before " << sides_before;
  EXPECT_EQ(s.outer_iterations, 40);  // log(1e3 / 1e-3) / log(sqrt 2) = 39.9
  EXPECT_GT(s.feature_edges, 0u);
  EXPECT_LT(s.feature_edges, s.edges / 2);
  EXPECT_TRUE(test::all_finite(m));
}

TEST(L0, TheEnergyNeverRisesInAPositionSolve) {
  Mesh m = noisy(test::icosphere(3), 0.2);
  const L0Stats s = l0_denoise(m);
  ASSERT_EQ(s.energy_before_solve.size(), std::size_t(s.outer_iterations));
  ASSERT_EQ(s.energy_after_solve.size(), std::size_t(s.outer_iterations));
  for (int k = 0; k < s.outer_iterations; ++k) {
    SCOPED_TRACE(k);
    EXPECT_LE(s.energy_after_solve[k], s.energy_before_solve[k] * (1 + 1e-12));
  }
  // And the first solve lowers it strictly: the noise is what it removes.
  EXPECT_LT(s.energy_after_solve[0], s.energy_before_solve[0]);
}

TEST(L0, LambdaFollowsThePapersRule) {
  Mesh m = noisy(test::icosphere(3), 0.1);
  const double edge = mean_edge_length(m);
  const L0Stats a = l0_denoise(m, {}, 1);
  EXPECT_GT(a.mean_dihedral_deg, 1.0);
  EXPECT_NEAR(a.lambda, 8 * 0.02 * edge * edge * a.mean_dihedral_deg * M_PI / 180.0, 1e-12 * edge * edge);
  Mesh b = noisy(test::icosphere(3), 0.1);
  const L0Stats twice = l0_denoise(b, {.lambda_scale = 16}, 1);
  EXPECT_NEAR(twice.lambda, 2 * a.lambda, 1e-15);
}

TEST(L0, ThreadsGiveTheSameBitsAndACancelChangesNothing) {
  const Mesh input = noisy(test::icosphere(4), 0.3);
  Mesh a = input, b = input;
  l0_denoise(a, {.threads = 1});
  l0_denoise(b, {.threads = 2});
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  EXPECT_NE(positions_hash(a), positions_hash(input));
  Mesh m = input;
  for (int at : {1, 20}) {
    test::CancelAt cancel{at};
    EXPECT_THROW(l0_denoise(m, {}, 1, cancel.fn()), Cancelled);
    EXPECT_EQ(cancel.calls, at);
    EXPECT_EQ(positions_hash(m), positions_hash(input));
  }
}

TEST(L0, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](L0Params p) {
    try {
      l0_denoise(m, p);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.lambda_scale = 0}), "lambda_scale must be > 0 (got 0)");
  EXPECT_EQ(message({.alpha_scale = -1}), "alpha_scale must be >= 0 (got -1)");
  EXPECT_EQ(message({.beta_max = 1e-4}), "beta_max must be > beta0 (got 0.0001)");
  EXPECT_EQ(message({.kappa = 1}), "kappa must be > 1 (got 1)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}
