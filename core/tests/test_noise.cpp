#include "core/noise.h"

#include "core/errors.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

TEST(Noise, SameSeedSameResultOtherSeedDiffers) {
  Mesh a = test::icosphere(3), b = test::icosphere(3), c = test::icosphere(3);
  NoiseParams p;
  p.seed = 42;
  add_noise(a, p);
  add_noise(b, p);
  p.seed = 43;
  add_noise(c, p);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  EXPECT_NE(positions_hash(a), positions_hash(c));
}

TEST(Noise, NormalNoiseOnPlaneIsVerticalWithRequestedSigma) {
  Mesh m = test::plane(60, 60.0);  // unit-ish edges
  double edge = mean_edge_length(m);
  NoiseParams p;
  p.sigma = 0.3;
  auto s = add_noise(m, p);
  EXPECT_NEAR(s.sigma_model, 0.3 * edge, 1e-12);
  double sum2 = 0;
  int i = 0;
  for (auto v : m.vertices()) {
    int x = i % 61, y = i / 61;
    EXPECT_DOUBLE_EQ(m.point(v)[0], static_cast<double>(x));  // moved along the normal only
    EXPECT_DOUBLE_EQ(m.point(v)[1], static_cast<double>(y));
    sum2 += m.point(v)[2] * m.point(v)[2];
    ++i;
  }
  EXPECT_NEAR(std::sqrt(sum2 / m.n_vertices()), 0.3 * edge, 0.03 * edge);
}

TEST(Noise, ImpulsiveTouchesOnlyTheFraction) {
  Mesh m = test::icosphere(3);
  Mesh ref = m;
  NoiseParams p;
  p.impulsive_fraction = 0.1;
  p.direction = NoiseDirection::Random;
  auto s = add_noise(m, p);
  std::size_t moved = 0;
  for (auto v : m.vertices()) moved += m.point(v) != ref.point(v);
  EXPECT_EQ(s.vertices_displaced, static_cast<std::size_t>(std::llround(0.1 * m.n_vertices())));
  EXPECT_EQ(moved, s.vertices_displaced);
}

TEST(Noise, UnreferencedVerticesStay) {
  Mesh m = test::icosphere(2);
  auto iso = m.add_vertex(Vec3(3, 3, 3));
  add_noise(m, NoiseParams{});
  EXPECT_EQ(m.point(iso), Vec3(3, 3, 3));
}

TEST(Noise, BadParametersRejected) {
  Mesh m = test::icosphere(1);
  NoiseParams p;
  p.impulsive_fraction = 1.5;
  EXPECT_THROW(add_noise(m, p), InvalidArgument);
  p.impulsive_fraction = 0;
  p.sigma = -1;
  try {
    add_noise(m, p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "noise sigma must be >= 0 (got -1.000000)");
  }
}
