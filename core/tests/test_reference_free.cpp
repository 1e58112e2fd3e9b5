// The reference-free error estimate (reference_free.h): its minimum over a
// run of steps falls within one iteration of the true error's minimum, on
// generated shapes with known noise.
#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/noise.h"
#include "core/noise_level.h"
#include "core/eval/reference_free.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

namespace {

// RMS distance along the clean normals between `m` and the clean mesh.
double true_error(const Mesh& m, const Mesh& clean, const std::vector<Vec3>& n) {
  double s = 0;
  for (std::size_t i = 0; i < clean.n_vertices(); ++i) {
    const auto a = m.point(Mesh::VertexHandle(int(i))), b = clean.point(Mesh::VertexHandle(int(i)));
    const double d = (a[0] - b[0]) * n[i][0] + (a[1] - b[1]) * n[i][1] + (a[2] - b[2]) * n[i][2];
    s += d * d;
  }
  return std::sqrt(s / double(clean.n_vertices()));
}

struct Minima {
  int truth = -1, estimate = -1;
};

// Steps of the bilateral filter (sigma_s a bit over the noise, so it
// over-smooths in the end), the minimum of each curve.
Minima minima(const Mesh& clean, double sigma_edges, std::uint64_t seed, double sigma_s_edges) {
  Mesh m = clean;
  NoiseParams np;
  np.sigma = sigma_edges;
  np.seed = seed;
  add_noise(m, np);
  const auto n = filter_normals(clean, 1, NormalWeighting::Area, 1);
  ReferenceFreeEstimator est(m, estimate_noise_level(m).sigma);
  BilateralParams p;
  const double e = mean_edge_length(clean);
  p.sigma_c = 1.5 * e;
  p.sigma_s = sigma_s_edges * e;
  BilateralFilter f(m);
  double best_t = true_error(m, clean, n), best_e = est.evaluate(m).estimate;
  Minima out{0, 0};
  for (int i = 1; i <= 12; ++i) {
    f.step(m, p);
    const double t = true_error(m, clean, n), x = est.evaluate(m).estimate;
    if (t < best_t) best_t = t, out.truth = i;
    if (x < best_e) best_e = x, out.estimate = i;
  }
  return out;
}

// Over seeds and two noise levels, the estimate's minimum is within one
// iteration of the true error's (and the true error has one past the input).
void expect_minimum_near_truth(const Mesh& clean) {
  for (std::uint64_t seed : {1, 2, 3})
    for (double sigma : {0.15, 0.3}) {
      const Minima m = minima(clean, sigma, seed, 1.5 * sigma);
      EXPECT_GT(m.truth, 0) << seed << " " << sigma;
      EXPECT_LE(std::abs(m.truth - m.estimate), 1) << "seed " << seed << " sigma " << sigma << ": truth " << m.truth
                                                   << ", estimate " << m.estimate;
    }
}

}  // namespace

TEST(ReferenceFree, MinimumWithinOneIterationOfTheTrueErrorsOnASphere) { expect_minimum_near_truth(test::icosphere(4)); }

TEST(ReferenceFree, MinimumWithinOneIterationOfTheTrueErrorsOnACube) { expect_minimum_near_truth(test::cube(24)); }

namespace {

// A unit sphere with Gaussian noise of 0.2 mean edges along its normals.
struct NoisySphere {
  Mesh clean = test::icosphere(4), noisy = clean;
  double sigma = 0;
  NoisySphere() {
    NoiseParams np;
    np.sigma = 0.2;
    sigma = add_noise(noisy, np).sigma_model;
  }
};

}  // namespace

TEST(ReferenceFree, TheInputScoresItsNoiseLevelAndAPerfectResultNearZero) {
  const NoisySphere n;
  const Mesh &clean = n.clean, &noisy = n.noisy;
  const double sigma = n.sigma;
  ReferenceFreeEstimator est(noisy, sigma);
  const ReferenceFreeEstimate at_input = est.evaluate(noisy);
  EXPECT_DOUBLE_EQ(at_input.estimate, sigma);  // nothing removed: all the noise is left
  EXPECT_EQ(at_input.removed_rms, 0);
  // The clean mesh removes exactly the noise: white, of RMS sigma.
  const ReferenceFreeEstimate at_clean = est.evaluate(clean);
  EXPECT_LT(at_clean.estimate, 0.35 * sigma);  // not 0: n0 are the noisy normals
  EXPECT_NEAR(at_clean.removed_rms, sigma, 0.05 * sigma);
  // A uniform shrink removes no noise and takes surface: it scores worse.
  Mesh shrunk = noisy;
  for (auto v : shrunk.vertices()) shrunk.set_point(v, shrunk.point(v) * 0.99);
  EXPECT_GT(est.evaluate(shrunk).estimate, sigma);
  // It keeps positions, normals and the 1-ring: under 100 bytes per vertex.
  EXPECT_GT(est.bytes(), 48 * noisy.n_vertices());
  EXPECT_LT(est.bytes(), 100 * noisy.n_vertices());
}

// Restricted to a region: the clean mesh inside a cap, the noisy input
// elsewhere. Inside, the estimate is the clean mesh's (low); outside, nothing
// was removed and it is the noise level exactly; all vertices, as without a mask.
TEST(ReferenceFree, RestrictedToARegion) {
  const NoisySphere n;
  const Mesh &clean = n.clean, &noisy = n.noisy;
  const double sigma = n.sigma;
  ReferenceFreeEstimator est(noisy, sigma);
  Mesh half = noisy;
  std::vector<char> cap(clean.n_vertices(), 0), rest(clean.n_vertices(), 0), all(clean.n_vertices(), 1);
  for (auto v : clean.vertices()) {
    const auto i = std::size_t(v.idx());
    if (clean.point(v)[2] > 0.3) cap[i] = 1, half.set_point(v, clean.point(v));
    rest[i] = clean.point(v)[2] < 0.1;  // not next to a vertex of the cap
  }
  const ReferenceFreeEstimate in = est.evaluate(half, cap), out = est.evaluate(half, rest);
  EXPECT_LT(in.estimate, 0.4 * sigma);
  EXPECT_DOUBLE_EQ(out.estimate, sigma);
  EXPECT_EQ(out.removed_rms, 0);
  const ReferenceFreeEstimate a = est.evaluate(half, all), b = est.evaluate(half);
  EXPECT_EQ(a.estimate, b.estimate);
  EXPECT_THROW(est.evaluate(half, std::vector<char>(3, 1)), InvalidArgument);
}

TEST(ReferenceFree, BadInputIsRefused) {
  const Mesh m = test::icosphere(2);
  EXPECT_THROW(ReferenceFreeEstimator(m, 0), InvalidArgument);
  EXPECT_THROW(ReferenceFreeEstimator(m, std::nan("")), InvalidArgument);
  ReferenceFreeEstimator est(m, 0.01);
  EXPECT_THROW(est.evaluate(test::icosphere(1)), InvalidArgument);
}

// Reading the input's positions and 1-ring from a shared mesh and a topology
// in Morton order changes no bit of any estimate, whole or in a region, and
// keeps about 48 bytes per vertex fewer (positions 24, the 1-ring 28, less
// a slot per vertex).
TEST(ReferenceFree, ASharedMeshAndTopologyGiveTheSameBits) {
  const NoisySphere n;
  const auto input = std::make_shared<const Mesh>(n.noisy);
  const auto topology = std::make_shared<const MeshTopology>(build_topology(*input, VertexOrder::Morton));
  ASSERT_NE(topology->order[0], 0);  // a real permutation, or this checks nothing
  const ReferenceFreeEstimator own(*input, n.sigma), shared(input, topology, n.sigma);
  Mesh half = n.noisy;
  std::vector<char> cap(half.n_vertices(), 0);
  for (auto v : half.vertices()) {
    if (n.clean.point(v)[2] > 0.3) cap[std::size_t(v.idx())] = 1, half.set_point(v, n.clean.point(v));
  }
  for (const Mesh* m : {static_cast<const Mesh*>(&n.clean), static_cast<const Mesh*>(&half)}) {
    const ReferenceFreeEstimate a = own.evaluate(*m), b = shared.evaluate(*m);
    EXPECT_EQ(a.estimate, b.estimate);
    EXPECT_EQ(a.smooth_rms, b.smooth_rms);
    EXPECT_EQ(a.white_rms, b.white_rms);
    EXPECT_EQ(own.evaluate(*m, cap).estimate, shared.evaluate(*m, cap).estimate);
  }
  EXPECT_GT(own.evaluate(half).estimate, 0);
  EXPECT_GT(own.bytes() - shared.bytes(), 47 * n.noisy.n_vertices());  // x0, the ring, less the slots
  // With a boundary: an open cylinder, smoothed a little.
  const auto tube = std::make_shared<const Mesh>(test::noisy(test::open_cylinder(40, 16), 0.2));
  const ReferenceFreeEstimator tube_own(*tube, 0.01),
      tube_shared(tube, std::make_shared<const MeshTopology>(build_topology(*tube)), 0.01);
  Mesh smoothed = *tube;
  BilateralParams bp;
  bilateral_denoise(smoothed, bp);
  EXPECT_EQ(tube_own.evaluate(smoothed).estimate, tube_shared.evaluate(smoothed).estimate);
  const auto other = std::make_shared<const MeshTopology>(build_topology(test::icosphere(2)));
  EXPECT_THROW(ReferenceFreeEstimator(input, other, n.sigma), InvalidArgument);
}
