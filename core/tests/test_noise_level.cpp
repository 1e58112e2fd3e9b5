#include "core/noise_level.h"

#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "core/noise.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

using namespace bmd;

namespace {

// Fine tessellations (over 10K vertices), so a patch of 3 mean edges is small
// against the shape and there are thousands of patches.
Mesh fine_plane() { return test::plane(100, 1.0); }    // 10201 vertices
Mesh fine_sphere() { return test::icosphere(5); }      // 10242 vertices
Mesh fandisk() { return load_mesh(test::asset_path("fandisk-clean.obj")); }

// The clean mesh with noise of `sigma_edges` mean edges of the CLEAN mesh;
// the truth in model units (NoiseStats::sigma_model): the noisy mesh's own
// mean edge is longer, so comparing in mean edges would mix two units.
struct Noisy {
  Mesh mesh;
  double sigma = 0;  // model units
};
Noisy with_noise(Mesh m, double sigma_edges, std::uint64_t seed) {
  NoiseParams p;
  p.sigma = sigma_edges;
  p.seed = seed;
  const double sigma = add_noise(m, p).sigma_model;
  return {std::move(m), sigma};
}

// Every level and seed: the estimate within `tolerance` of the truth, and
// the mean error over the seeds within `bias` (measured over all levels: 0.5
// and 0.7 % low on the plane and sphere with the cubic jet, under 0.5 % with
// the quadric; a patch cut by a ball instead of the tangent-plane cylinder
// reads 1.5 % low at 0.3, which a 10 % bound alone would not see).
void expect_accurate(const Mesh& clean, const char* name, double tolerance, double bias) {
  for (double level : {0.1, 0.2, 0.3}) {
    double mean_error = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Noisy n = with_noise(clean, level, seed);
      const NoiseLevel r = estimate_noise_level(n.mesh);
      EXPECT_NEAR(r.sigma, n.sigma, tolerance * n.sigma) << name << " sigma " << level << " seed " << seed;
      // sigma_edges is relative to the mesh as given, noise included.
      EXPECT_DOUBLE_EQ(r.mean_edge, mean_edge_length(n.mesh));
      EXPECT_DOUBLE_EQ(r.sigma_edges, r.sigma / r.mean_edge);
      EXPECT_EQ(r.patches, 4000u);
      EXPECT_GT(r.patches_used, 0u);
      mean_error += (r.sigma / n.sigma - 1) / 5;
    }
    EXPECT_LT(std::abs(mean_error), bias) << name << " sigma " << level;
  }
}

}  // namespace

TEST(NoiseLevel, NoisyPlaneWithinTenPercent) { expect_accurate(fine_plane(), "plane", 0.10, 0.01); }

TEST(NoiseLevel, NoisySphereWithinTenPercent) {
  // Curvature is what the quadric takes out: a plane fit would read the
  // sphere's sag as noise.
  expect_accurate(fine_sphere(), "sphere", 0.10, 0.01);
}

TEST(NoiseLevel, GaussianNoiseHasAnRmsNearSigma) {
  for (double level : {0.1, 0.3}) {
    const Noisy n = with_noise(fine_sphere(), level, 2);
    const NoiseLevel r = estimate_noise_level(n.mesh);
    EXPECT_GE(r.rms, r.sigma);
    EXPECT_LT(r.rms, 1.03 * r.sigma) << "sigma " << level;
    EXPECT_DOUBLE_EQ(r.rms_edges, r.rms / r.mean_edge);
  }
}

TEST(NoiseLevel, ImpulsesReadLowButTheirRmsIsMeasured) {
  // 10 % of the vertices moved by sigma: the RMS is sqrt(0.1) sigma. The
  // robust level reads the untouched bulk (near zero on a plane, exactly
  // zero on the cube's faces); the RMS counts the impulses, within 20 %.
  for (const Mesh& clean : {fine_sphere(), fine_plane(), test::cube(40)}) {
    for (double level : {0.3, 0.9}) {
      Mesh m = clean;
      NoiseParams p;
      p.sigma = level;
      p.impulsive_fraction = 0.1;
      p.seed = 4;
      const double truth = std::sqrt(0.1) * add_noise(m, p).sigma_model;
      const NoiseLevel r = estimate_noise_level(m);
      EXPECT_LT(r.sigma, 0.6 * truth) << "level " << level;
      EXPECT_NEAR(r.rms, truth, 0.2 * truth) << "level " << level << " " << m.n_vertices() << " vertices";
    }
  }
}

TEST(NoiseLevel, CleanShapesReadNearZero) {
  for (const Mesh& m : {fine_sphere(), fine_plane(), test::cube(40)}) {
    const NoiseLevel r = estimate_noise_level(m);
    EXPECT_LT(r.sigma_edges, 0.02);
    EXPECT_GE(r.sigma_edges, 0.0);
  }
}

TEST(NoiseLevel, CubeEdgesDoNotInflateIt) {
  // About a quarter of the patches of a 40 x 40 cube reach an edge; the plain
  // median of the patches reads 7 % high, the rejection brings it to 1 %.
  const Mesh cube = test::cube(40);
  for (double level : {0.1, 0.3}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Noisy n = with_noise(cube, level, seed);
      const NoiseLevel r = estimate_noise_level(n.mesh);
      EXPECT_LT(r.sigma, 1.05 * n.sigma) << "sigma " << level << " seed " << seed;
      EXPECT_GT(r.sigma, 0.95 * n.sigma) << "sigma " << level << " seed " << seed;
      EXPECT_LT(r.patches_used, r.patches);  // some patches were left out as across an edge
    }
  }
}

TEST(NoiseLevel, FandiskFeaturesInflateItByUnderFifteenPercent) {
  // Most Fandisk patches meet a crease or curvature a quadric cannot follow:
  // their plain median reads 0.1 mean edges as about 0.29.
  const Mesh clean = fandisk();
  for (double level : {0.1, 0.2, 0.3}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Noisy n = with_noise(clean, level, seed);
      const NoiseLevel r = estimate_noise_level(n.mesh);
      EXPECT_LT(r.sigma, 1.15 * n.sigma) << "sigma " << level << " seed " << seed;
      EXPECT_GT(r.sigma, 0.95 * n.sigma) << "sigma " << level << " seed " << seed;
    }
  }
}

// A plane corrugated like an egg box, one period every `period` grid steps:
// detail that a patch's quadric cannot follow, smooth at the scale of an edge.
Mesh egg_box(double amplitude, double period) {
  Mesh m = fine_plane();
  const double k = 2 * M_PI * 100 / period;  // the grid spans 1 in 100 steps
  for (auto v : m.vertices()) {
    Vec3 p = m.point(v);
    p[2] = amplitude * std::sin(k * p[0]) * std::sin(k * p[1]);
    m.set_point(v, p);
  }
  return m;
}

TEST(NoiseLevel, DetailAQuadricLeavesDoesNotCountAsNoise) {
  // Periods of 12 grid steps, 0.006 high: in a pick of 3 mean edges the clean
  // surface's quadric residuals are about 0.6 of the noise at 0.1 mean edges,
  // so a level read from the quadric came out 19 % high at 0.1 and 10 % at
  // 0.2; the cubic jet follows the detail (1.6 to 1.9 % high at 0.1, 0 at
  // 0.2; both measured).
  const Mesh clean = egg_box(0.006, 12);
  const double edge = mean_edge_length(clean);
  const PickNoiseLevel detail = pick_noise_level(clean, estimate_parameters(clean, 50 * 101 + 47, 3 * edge));
  EXPECT_GT(detail.std_dev, 0.5 * 0.1 * edge);  // the quadric leaves detail of half the noise and more
  for (double level : {0.1, 0.2}) {
    double mean_error = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Noisy n = with_noise(clean, level, seed);
      const NoiseLevel r = estimate_noise_level(n.mesh);
      EXPECT_NEAR(r.sigma, n.sigma, 0.08 * n.sigma) << "sigma " << level << " seed " << seed;
      mean_error += (r.sigma / n.sigma - 1) / 3;
    }
    EXPECT_LT(std::abs(mean_error), 0.04) << "sigma " << level;
  }
}

TEST(NoiseLevel, BundledNoisyFandiskMatchesItsPair) {
  // assets/README.md: the benchmark's noise is 0.3 mean edges along the
  // normal; the truth is the RMS of this file's displacements from the clean one.
  const Mesh clean = fandisk(), noisy = load_mesh(test::asset_path("fandisk-noisy.obj"));
  ASSERT_EQ(clean.n_vertices(), noisy.n_vertices());
  double sum2 = 0;
  for (auto v : clean.vertices()) sum2 += (noisy.point(v) - clean.point(v)).sqrnorm();
  const double truth = std::sqrt(sum2 / static_cast<double>(clean.n_vertices()));
  EXPECT_NEAR(truth / mean_edge_length(clean), 0.3, 0.01);
  const NoiseLevel r = estimate_noise_level(noisy);
  // Measured: 1.03. Selecting the patches by the cubic too (its creases fit
  // better, so more of them pass) read 1.13.
  EXPECT_LT(r.sigma, 1.08 * truth);
  EXPECT_GT(r.sigma, 0.95 * truth);
}

TEST(NoiseLevel, SameForAnyThreadCount) {
  // Over 4000 patches parallel_chunks hands out 4 chunks, so 2 and 3 threads
  // really split the work.
  for (const Mesh& m : {with_noise(fandisk(), 0.2, 3).mesh, with_noise(fine_sphere(), 0.1, 2).mesh}) {
    NoiseLevelParams p;
    p.threads = 1;
    const NoiseLevel one = estimate_noise_level(m, p);
    for (int t : {2, 3, 0}) {
      p.threads = t;
      const NoiseLevel other = estimate_noise_level(m, p);
      EXPECT_EQ(other.sigma, one.sigma) << t << " threads";  // bit for bit
      EXPECT_EQ(other.patches_used, one.patches_used) << t << " threads";
    }
  }
}

TEST(NoiseLevel, PatchCentresAreEvenlySpacedFaceVertices) {
  Mesh m = with_noise(test::plane(30, 1.0), 0.2, 1).mesh;  // 961 vertices
  m.add_vertex(Vec3(5, 5, 5));                              // isolated: no centre
  NoiseLevelParams p;
  p.max_patches = 100000;
  EXPECT_EQ(estimate_noise_level(m, p).patches, 961u);
  p.max_patches = 1;
  const NoiseLevel one = estimate_noise_level(m, p);
  EXPECT_EQ(one.patches, 1u);
  EXPECT_EQ(one.patches_used, 1u);  // the middle vertex: a full patch
  // Same mesh, same answer: nothing random.
  p.max_patches = 200;
  EXPECT_EQ(estimate_noise_level(m, p).sigma, estimate_noise_level(m, p).sigma);
}

TEST(NoiseLevel, NoPatchLargeEnoughGivesNaN) {
  Mesh m;
  auto a = m.add_vertex(Vec3(0, 0, 0)), b = m.add_vertex(Vec3(1, 0, 0)), c = m.add_vertex(Vec3(0, 1, 0));
  m.add_face(a, b, c);
  const NoiseLevel r = estimate_noise_level(m);
  EXPECT_EQ(r.patches, 3u);
  EXPECT_EQ(r.patches_used, 0u);
  EXPECT_TRUE(std::isnan(r.sigma));
  EXPECT_TRUE(std::isnan(r.sigma_edges));
}

TEST(NoiseLevel, RejectsMeshesWithoutFacesOrEdgeLength) {
  Mesh empty;
  try {
    estimate_noise_level(empty);
    FAIL() << "no throw";
  } catch (const InvalidMesh& e) {
    EXPECT_NE(std::string(e.what()).find("no face"), std::string::npos) << e.what();
  }
  Mesh points;
  points.add_vertex(Vec3(0, 0, 0));
  points.add_vertex(Vec3(1, 0, 0));
  EXPECT_THROW(estimate_noise_level(points), InvalidMesh);
  Mesh collapsed;  // one face whose corners coincide
  auto a = collapsed.add_vertex(Vec3(1, 1, 1)), b = collapsed.add_vertex(Vec3(1, 1, 1)),
       c = collapsed.add_vertex(Vec3(1, 1, 1));
  collapsed.add_face(a, b, c);
  try {
    estimate_noise_level(collapsed);
    FAIL() << "no throw";
  } catch (const InvalidMesh& e) {
    EXPECT_NE(std::string(e.what()).find("no edge of non-zero length"), std::string::npos) << e.what();
  }
}

TEST(NoiseLevel, RejectsParametersOutOfRange) {
  const Mesh m = test::plane(10, 1.0);
  NoiseLevelParams p;
  p.patch_radius_edges = 0;
  EXPECT_THROW(estimate_noise_level(m, p), InvalidArgument);
  p.patch_radius_edges = std::nan("");
  EXPECT_THROW(estimate_noise_level(m, p), InvalidArgument);
  p = {};
  p.max_patches = 0;
  EXPECT_THROW(estimate_noise_level(m, p), InvalidArgument);
  p = {};
  p.threads = -1;
  EXPECT_THROW(estimate_noise_level(m, p), InvalidArgument);
  EXPECT_NO_THROW(estimate_noise_level(m, NoiseLevelParams{}));
}

TEST(PickNoiseLevel, PlanePicksOfThreeMeanEdges) {
  // One pick holds about 37 vertices, so one pick's sigma scatters by about
  // 12 % (a quarter of the picks are off by more than 15 %: no bound on a
  // single pick would be honest). The typical pick is held to 15 %, as is
  // the spread, and most picks must fall within 15 %.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Noisy n = with_noise(fine_plane(), 0.2, seed);
    const double radius = 3 * mean_edge_length(n.mesh);
    std::vector<double> ratio;
    int within = 0;
    for (int j = 10; j <= 90; j += 8) {
      for (int i = 10; i <= 90; i += 8) {
        const EstimatedParams e = estimate_parameters(n.mesh, j * 101 + i, radius);
        const PickNoiseLevel p = pick_noise_level(n.mesh, e);
        EXPECT_EQ(p.vertices, e.vertices.size());
        EXPECT_GE(p.vertices, 30u);
        EXPECT_FALSE(p.few_vertices);
        ratio.push_back(p.sigma / n.sigma);
        within += std::abs(p.sigma / n.sigma - 1) < 0.15;
      }
    }
    std::sort(ratio.begin(), ratio.end());
    const double median = ratio[ratio.size() / 2];
    EXPECT_NEAR(median, 1.0, 0.15) << "seed " << seed;
    EXPECT_NEAR(median, 1.0, 0.04) << "seed " << seed;  // measured: -1.5 %
    // The middle half of the picks within 15 % (measured: 12 % spread).
    EXPECT_GT(ratio[ratio.size() / 4], 0.85) << "seed " << seed;
    EXPECT_LT(ratio[3 * ratio.size() / 4], 1.15) << "seed " << seed;
    EXPECT_GT(within, static_cast<int>(ratio.size()) * 6 / 10) << "seed " << seed;
  }
}

TEST(PickNoiseLevel, RobustToAFewWildVertices) {
  Noisy n = with_noise(fine_plane(), 0.2, 1);
  const EstimatedParams e = estimate_parameters(n.mesh, 50 * 101 + 50, 3 * mean_edge_length(n.mesh));
  const PickNoiseLevel before = pick_noise_level(n.mesh, e);
  // Two vertices of the pick (not the centre) thrown 10 sigma off the plane.
  for (int k : {5, 17}) {
    auto v = n.mesh.vertex_handle(e.vertices[static_cast<std::size_t>(k)]);
    n.mesh.set_point(v, n.mesh.point(v) + Vec3(0, 0, 10 * n.sigma));
  }
  const PickNoiseLevel after = pick_noise_level(n.mesh, e);
  EXPECT_NEAR(after.sigma, before.sigma, 0.1 * before.sigma);
  EXPECT_GT(after.std_dev, 1.3 * before.std_dev);  // the plain one is pulled up
}

TEST(PickNoiseLevel, TinyRadiusHasFewVertices) {
  const Noisy n = with_noise(fine_plane(), 0.2, 1);
  const double edge = mean_edge_length(n.mesh);
  const int centre = 50 * 101 + 50;
  const PickNoiseLevel alone = pick_noise_level(n.mesh, estimate_parameters(n.mesh, centre, 0.5 * edge));
  EXPECT_EQ(alone.vertices, 1u);
  EXPECT_TRUE(alone.few_vertices);
  EXPECT_EQ(alone.sigma, 0.0);
  EXPECT_EQ(alone.std_dev, 0.0);
  // The centre and about its 4 axis neighbours (the diagonals lie near the
  // radius, at 1.41 grid steps): a plane fit, flagged.
  const PickNoiseLevel ring = pick_noise_level(n.mesh, estimate_parameters(n.mesh, centre, 1.2 * edge));
  EXPECT_GE(ring.vertices, 4u);
  EXPECT_LT(ring.vertices, 8u);
  EXPECT_TRUE(ring.few_vertices);
  EXPECT_TRUE(std::isfinite(ring.sigma));
  EXPECT_GT(ring.std_dev, 0.0);
}

TEST(PickNoiseLevel, RejectsVertexOutOfRange) {
  const Mesh m = test::plane(10, 1.0);
  EstimatedParams e = estimate_parameters(m, 60, 0.35);
  e.vertices.push_back(static_cast<int>(m.n_vertices()));
  EXPECT_THROW(pick_noise_level(m, e), InvalidArgument);
  e.vertices.back() = -1;
  EXPECT_THROW(pick_noise_level(m, e), InvalidArgument);
}
