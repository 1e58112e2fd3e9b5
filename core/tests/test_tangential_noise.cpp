#include "core/tangential_noise.h"

#include "core/filter/bilateral.h"
#include "core/noise.h"
#include "core/noise_level.h"
#include "core/random.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

using namespace bmd;

namespace {

// `m` with every vertex moved within its tangent plane by Gaussian noise of
// `tau` model units per tangential axis.
Mesh jittered(Mesh m, double tau, std::uint64_t seed) {
  const std::vector<Vec3> n = filter_normals(m, 1, NormalWeighting::Area, 1);
  detail::Rng rng{seed};
  for (auto v : m.vertices()) {
    const Vec3& nn = n[std::size_t(v.idx())];
    const Vec3 r(rng.gaussian(), rng.gaussian(), rng.gaussian());
    m.set_point(v, m.point(v) + (r - nn * (r | nn)) * tau);
  }
  return m;
}

}  // namespace

TEST(TangentialNoise, JitterWithinAPlaneReadsItsLevel) {
  // A regular grid's own sampling reads nothing; white jitter reads its
  // standard deviation within 10 % at 0.1 to 0.3 mean edges, over seeds.
  const Mesh grid = test::plane(100, 1.0);
  const double edge = mean_edge_length(grid);
  EXPECT_LT(tangential_noise_level(grid), 1e-9 * edge);
  for (double level : {0.1, 0.2, 0.3})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const double tau = level * edge;
      EXPECT_NEAR(tangential_noise_level(jittered(grid, tau, seed)) / tau, 1.0, 0.10)
          << "level " << level << ", seed " << seed;
    }
}

TEST(TangentialNoise, OnASphereJitterReadsItsLevelAndNormalNoiseLittle) {
  const Mesh sphere = test::icosphere(5);  // 10242 vertices
  const double edge = mean_edge_length(sphere);
  for (double level : {0.1, 0.3}) {
    const double tau = level * edge;
    EXPECT_NEAR(tangential_noise_level(jittered(sphere, tau, 1)) / tau, 1.0, 0.10) << "level " << level;
    // Noise along the normals reaches the tangent planes only through
    // the noisy normals: a small part of its level.
    const Mesh along = test::noisy(sphere, level, 1);
    EXPECT_LT(tangential_noise_level(along), 0.3 * estimate_noise_level(along).sigma) << "level " << level;
  }
}

TEST(TangentialNoise, RandomDirectionNoiseReadsAsIsotropic) {
  // `bmd noise --direction random`: the same level per axis within the
  // surface as across it, so the two levels are alike.
  for (double level : {0.1, 0.3}) {
    Mesh m = test::icosphere(5);
    NoiseParams p;
    p.sigma = level;
    p.direction = NoiseDirection::Random;
    p.seed = 3;
    add_noise(m, p);
    const double ratio = tangential_noise_level(m) / estimate_noise_level(m).rms;
    EXPECT_GT(ratio, 0.85) << "level " << level;
    EXPECT_LT(ratio, 1.25) << "level " << level;
  }
}

TEST(TangentialNoise, AMeshWithoutInteriorVerticesReadsZero) {
  Mesh m;
  const auto a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(0, 1, 0));
  m.add_face(a, b, c);
  EXPECT_EQ(tangential_noise_level(m), 0.0);
}
