// Uniform Laplacian and Taubin lambda|mu smoothing (core/smoothing.h).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

TEST(Laplacian, TaubinShrinksANoisySphereFarLessThanLaplacian) {
  // Equal smoothing: 20 lambda = 0.5 steps against 20 lambda|mu pairs; both
  // remove most of the noise, but the Laplacian shrinks the sphere.
  const Mesh input = noisy(test::icosphere(4), 0.3);
  const auto before = test::radius_spread(input);
  Mesh lap = input, tau = input;
  laplacian_denoise(lap, {}, 20);
  taubin_denoise(tau, {}, 20);
  const auto l = test::radius_spread(lap), t = test::radius_spread(tau);
  EXPECT_LT(l.stddev, 0.4 * before.stddev);  // measured 0.13 and 0.32 of the noise
  EXPECT_LT(t.stddev, 0.4 * before.stddev);
  const double lap_shrink = 1 - l.mean, tau_shrink = 1 - t.mean;
  EXPECT_GT(lap_shrink, 0.02);                          // the Laplacian visibly shrinks (measured 0.028)
  EXPECT_LT(std::abs(tau_shrink), 0.1 * lap_shrink);    // Taubin: at most a tenth (measured 0.0013)
}

TEST(Laplacian, OneStepIsTheUmbrellaFormula) {
  Mesh m = noisy(test::icosphere(2), 0.2);
  const Mesh before = m;
  LaplacianParams p;
  p.lambda = 0.25;
  laplacian_denoise(m, p, 1);
  for (auto v : before.vertices()) {
    Vec3 c(0, 0, 0);
    int k = 0;
    for (auto w : before.vv_range(v)) c += before.point(w), ++k;
    const Vec3 expected = before.point(v) + 0.25 * (c / k - before.point(v));
    EXPECT_LT((m.point(v) - expected).norm(), 1e-15);
  }
}

TEST(Laplacian, BoundaryAndIsolatedVerticesStayFixed) {
  Mesh m = noisy(test::plane(20, 20.0), 0.3);
  auto iso = test::add_isolated_vertex(m);
  const Mesh before = m;
  auto s = taubin_denoise(m, {}, 5);
  std::size_t fixed = 0;
  for (auto v : m.vertices())
    if (m.is_boundary(v) || v == iso) {
      EXPECT_EQ(m.point(v), before.point(v));
      ++fixed;
    }
  EXPECT_EQ(s.vertices_fixed, fixed);
  EXPECT_EQ(fixed, 4u * 20u + 1u);
  EXPECT_TRUE(test::all_finite(m));
}

TEST(Laplacian, OneAndTwoThreadsGiveIdenticalBits) {
  const Mesh input = noisy(test::icosphere(5), 0.3);  // 10242 vertices: several chunks
  for (bool taubin : {false, true}) {
    Mesh a = input, b = input;
    if (taubin) {
      TaubinParams p;
      p.threads = 1;
      taubin_denoise(a, p, 3);
      p.threads = 2;
      taubin_denoise(b, p, 3);
    } else {
      LaplacianParams p;
      p.threads = 1;
      laplacian_denoise(a, p, 3);
      p.threads = 2;
      laplacian_denoise(b, p, 3);
    }
    EXPECT_EQ(positions_hash(a), positions_hash(b)) << (taubin ? "taubin" : "laplacian");
    EXPECT_NE(positions_hash(a), positions_hash(input));
  }
}

TEST(Laplacian, StepperMatchesTheOneCallForm) {
  const Mesh input = noisy(test::icosphere(3), 0.3);
  Mesh a = input, b = input;
  taubin_denoise(a, {}, 4);
  LaplacianSmoother s(b);
  for (int i = 0; i < 4; ++i) s.step(b, TaubinParams{});
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  Mesh other = test::icosphere(2);
  try {
    s.step(other, TaubinParams{});
    FAIL() << "no error for another mesh";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "LaplacianSmoother was built for another mesh (642 vertices, 1280 faces)");
  }
}

TEST(Laplacian, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](auto f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { laplacian_denoise(m, {.lambda = 0}, 1); }), "lambda must be in (0, 1] (got 0)");
  EXPECT_EQ(message([&] { laplacian_denoise(m, {.lambda = 1.5}, 1); }), "lambda must be in (0, 1] (got 1.5)");
  EXPECT_EQ(message([&] { taubin_denoise(m, {.lambda = 0.5, .mu = -0.4}, 1); }),
            "mu must be in [-1, -lambda) (got -0.4)");
  EXPECT_EQ(message([&] { taubin_denoise(m, {}, -1); }), "iterations must be >= 0 (got -1)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(Laplacian, CancelLeavesTheMeshUnchanged) {
  Mesh m = noisy(test::icosphere(5), 0.3);
  const auto h = positions_hash(m);
  test::CancelAt cancel{3};
  EXPECT_THROW(taubin_denoise(m, {.threads = 1}, 5, cancel.fn()), Cancelled);
  EXPECT_EQ(cancel.calls, 3);
  EXPECT_EQ(positions_hash(m), h);
}
