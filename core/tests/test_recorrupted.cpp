// The recorrupted-to-recorrupted score (recorrupted.h): on generated shapes
// with known Gaussian noise along the normals, it follows the true error of
// the face normals up to a constant the method does not change, and it ranks
// results the way that error does.
#include "core/errors.h"
#include "core/eval/recorrupted.h"
#include "core/methods/methods.h"
#include "core/noise.h"
#include "core/noise_level.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

using namespace bmd;

namespace {

// Mean squared difference of unit face normals between two meshes of the
// same connectivity: the truth the score stands for.
double normal_error(const Mesh& m, const Mesh& clean) {
  double s = 0;
  std::size_t n = 0;
  for (auto f : m.faces()) {
    const Vec3 a = m.calc_face_normal(f), b = clean.calc_face_normal(f);
    if (a.sqrnorm() == 0 || b.sqrnorm() == 0) continue;
    s += (a - b).sqrnorm();
    ++n;
  }
  return s / double(n);
}

struct Curves {
  std::vector<double> truth, score;
};

// `steps` steps of a registry method on y1 of a noisy copy of `clean`, the
// score and the true normal error after each.
Curves run(const Mesh& clean, const std::string& method, const std::string& options, double sigma_edges,
           std::uint64_t seed, int steps) {
  NoiseStats ns;
  const Mesh in = test::noisy(clean, sigma_edges, seed, &ns);
  const RecorruptedPair pair(in, ns.sigma_model, 0.5, seed + 100);
  MethodSettings s(bmd::method(method));
  apply_options(s, options);
  Mesh y1 = in;
  pair.corrupt(y1);
  auto st = s.method()->make(y1, s, {});
  Curves c;
  for (int it = 0; it <= steps; ++it) {
    if (it > 0) st->step(y1, {}, true, 1);
    c.truth.push_back(normal_error(y1, clean));
    c.score.push_back(pair.score(y1));
  }
  return c;
}

std::size_t argmin(const std::vector<double>& v) {
  return std::size_t(std::min_element(v.begin(), v.end()) - v.begin());
}

// 0-6 steps of the Laplacian and of bilateral normal filtering from `in`:
// each result's true normal error, and the score each pair gives the same
// steps run on its own y1 (the orders match: truth[k] beside scores[p][k]).
struct TwoModels {
  std::vector<double> truth, first, second;
};
TwoModels score_two_models(const Mesh& in, const Mesh& clean, const RecorruptedPair& first,
                           const RecorruptedPair& second) {
  TwoModels out;
  for (const char* name : {"laplacian", "normal-bilateral"}) {
    const MethodSettings s(bmd::method(name));
    Mesh x = in, y1 = in, y2 = in;
    first.corrupt(y1);
    second.corrupt(y2);
    auto a = s.method()->make(x, s, {}), b = s.method()->make(y1, s, {}), c = s.method()->make(y2, s, {});
    for (int it = 0; it <= 6; ++it) {
      if (it > 0) a->step(x, {}, true, 1), b->step(y1, {}, true, 1), c->step(y2, {}, true, 1);
      out.truth.push_back(normal_error(x, clean));
      out.first.push_back(first.score(y1));
      out.second.push_back(second.score(y2));
    }
  }
  return out;
}

}  // namespace

TEST(Recorrupted, IsAnAffineFunctionOfTheNormalErrorOnASphere) {
  // Laplacian steps on a noisy sphere (0.2 mean edges), four seeds. The
  // header's model: score = kappa0 truth + a constant, kappa0 = E n(x0).n*,
  // 1 - half the input's own normal error (0.93 here). Measured: the
  // least-squares line through (truth, score) over the steps leaves
  // residuals of 0.1-1.4 % of the score's range (held to 4 %), its slope
  // is 0.94-1.11 (1.01-1.19 times kappa0; held to 1.25; y2's exact normals
  // gave 0.60-0.70, shrunk by their added noise), and the score's minimum is
  // at the truth's.
  const Mesh clean = test::icosphere(4);
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Curves c = run(clean, "laplacian", "", 0.2, seed, 8);
    const double n = double(c.truth.size());
    double mt = 0, ms = 0;
    for (std::size_t i = 0; i < c.truth.size(); ++i) mt += c.truth[i] / n, ms += c.score[i] / n;
    double stt = 0, sts = 0;
    for (std::size_t i = 0; i < c.truth.size(); ++i)
      stt += (c.truth[i] - mt) * (c.truth[i] - mt), sts += (c.truth[i] - mt) * (c.score[i] - ms);
    const double slope = sts / stt, offset = ms - slope * mt;
    const double range = *std::max_element(c.score.begin(), c.score.end()) -
                         *std::min_element(c.score.begin(), c.score.end());
    for (std::size_t i = 0; i < c.truth.size(); ++i)
      EXPECT_LT(std::abs(offset + slope * c.truth[i] - c.score[i]), 0.04 * range) << "seed " << seed << ", step " << i;
    const Mesh in = test::noisy(clean, 0.2, seed);
    const double kappa0 = 1 - normal_error(in, clean) / 2;
    EXPECT_GT(slope / kappa0, 1.0 / 1.25) << "seed " << seed;
    EXPECT_LT(slope / kappa0, 1.25) << "seed " << seed;
    EXPECT_EQ(argmin(c.score), argmin(c.truth)) << "seed " << seed;
  }
}

TEST(Recorrupted, TheAddedNoiseAveragesOutOfTheScoresDifferences) {
  // The target is linear in the added noise, so over its draws the score of
  // a fixed result is its normal error against the input plus the same
  // constant for every result: the difference between two results' mean
  // scores is the difference of those errors, neither shrunk nor tilted by
  // y2's noise (y2's exact normals, 2.2 times the input's noise here, gave
  // 0.63 of it). A sphere at 0.3 mean edges, 2 and 6 Laplacian steps, 256
  // draws: measured 0.99 of it (0.96 with 64 draws), held to 5 %.
  NoiseStats ns;
  const Mesh in = test::noisy(test::icosphere(3), 0.3, 5, &ns);
  const MethodSettings s(bmd::method("laplacian"));
  Mesh r1 = in, r2 = in;
  auto a = s.method()->make(r1, s, {}), b = s.method()->make(r2, s, {});
  for (int it = 0; it < 6; ++it) {
    if (it < 2) a->step(r1, {}, true, 1);
    b->step(r2, {}, true, 1);
  }
  double mean = 0;
  for (std::uint64_t draw = 1; draw <= 256; ++draw) {
    const RecorruptedPair pair(in, ns.sigma_model, 0.5, draw);
    mean += (pair.score(r1) - pair.score(r2)) / 256;
  }
  const double truth = normal_error(r1, in) - normal_error(r2, in);
  EXPECT_NEAR(mean / truth, 1.0, 0.05) << mean << " against " << truth;
}

TEST(Recorrupted, TheTargetIsY2sNormalToFirstOrder) {
  // At a small level the target is y2's face normal up to second order:
  // y2 = x0 - (y1 - x0) / alpha^2 itself scores about sigma^4 against the
  // input's sigma^2 (a wrong sign, term or projection in the linear part
  // would leave the input's order). A noisy sphere, the pair at 0.01 mean
  // edges: the ratio measured 0.08 %, held below 1 %.
  const Mesh in = test::noisy(test::icosphere(3), 0.1, 2);
  const double alpha = 0.5;
  const RecorruptedPair pair(in, 0.01 * mean_edge_length(in), alpha, 3);
  Mesh y1 = in, y2 = in;
  pair.corrupt(y1);
  for (auto v : in.vertices())
    y2.set_point(v, in.point(v) - (y1.point(v) - in.point(v)) / (alpha * alpha));
  EXPECT_GT(pair.score(in), 0.0);
  EXPECT_LT(pair.score(y2), 0.01 * pair.score(in)) << pair.score(y2) << " against " << pair.score(in);
}

TEST(Recorrupted, RanksAFeatureFilterAboveSmoothingOnACube) {
  // A noisy cube: one step of bilateral normal filtering keeps the edges,
  // three Laplacian steps round them; the score orders them as the truth.
  const Mesh clean = test::cube(24);
  const Curves a = run(clean, "normal-bilateral", "", 0.2, 3, 1);
  const Curves b = run(clean, "laplacian", "", 0.2, 3, 3);
  EXPECT_LT(a.truth.back(), b.truth.back());
  EXPECT_LT(a.score.back(), b.score.back());
}

TEST(Recorrupted, WithImpulsesOrdersResultsAsTheTruthBetterThanTheGaussianModel) {
  // Impulses only (one vertex in ten, 0.9 mean edges) on a sphere, three
  // seeds: 0-6 steps of the Laplacian and of bilateral normal filtering
  // from the same input, ranked by each model's score against their true
  // normal error. With the impulses repaired in y2 the score's best is the
  // truth's on every seed; the Gaussian model (at the RMS) finds it on seed 1
  // only, and on seeds 2 and 3 prefers results of 2.6 and 27 times the best
  // error (measured; held to more than 2 on two seeds of three), and it
  // orders no more pairs of results as the truth does (measured: 0.88-0.99
  // of the pairs whose errors differ by a fifth, against 0.99-1).
  const Mesh clean = test::icosphere(4);
  int gauss_misses = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Mesh in = clean;
    NoiseParams np;
    np.sigma = 0.9;
    np.impulsive_fraction = 0.1;
    np.seed = seed;
    add_noise(in, np);
    const NoiseLevel nl = estimate_noise_level(in);
    const RecorruptedPair gauss(in, nl.rms, 0.5, 7), impulses(in, nl.sigma, 0.5, 7, NoiseModel::WithImpulses);
    EXPECT_GT(impulses.impulses(), 0u);
    const auto [truth, by_gauss, by_impulses] = score_two_models(in, clean, gauss, impulses);
    auto in_order = [&](const std::vector<double>& score) {
      std::size_t agree = 0, pairs = 0;
      for (std::size_t i = 0; i < truth.size(); ++i)
        for (std::size_t j = i + 1; j < truth.size(); ++j) {
          // Pairs whose errors differ by a fifth or more (the last steps of
          // a normal filter differ by less than the one draw's scatter).
          if (std::max(truth[i], truth[j]) < 1.2 * std::min(truth[i], truth[j])) continue;
          ++pairs;
          agree += (truth[i] < truth[j]) == (score[i] < score[j]);
        }
      return double(agree) / double(pairs);
    };
    EXPECT_EQ(argmin(by_impulses), argmin(truth)) << "seed " << seed;
    gauss_misses += truth[argmin(by_gauss)] > 2 * truth[argmin(truth)];
    EXPECT_LE(in_order(by_gauss), in_order(by_impulses)) << "seed " << seed;
  }
  EXPECT_GE(gauss_misses, 2);
}

TEST(Recorrupted, NoiseInEveryDirectionIsScoredBestByAddingItInEveryDirection) {
  // Random-direction noise (bmd noise --direction random, 0.3 mean edges)
  // on a sphere, three seeds: 0-6 steps of the Laplacian and of bilateral
  // normal filtering from the same input, ranked by the score with its
  // added noise along the normals only and in every direction (at the
  // normal level), against their true normal error. The jitter within the
  // surface then sits in both copies of the normals-only score, which
  // favours the results that keep it.
  const Mesh clean = test::icosphere(4);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Mesh in = clean;
    NoiseParams np;
    np.sigma = 0.3;
    np.direction = NoiseDirection::Random;
    np.seed = seed;
    add_noise(in, np);
    const double level = estimate_noise_level(in).rms;
    const RecorruptedPair along(in, level, 0.5, 7), every(in, level, 0.5, 7, NoiseModel::Gaussian, level);
    const auto [truth, by_along, by_every] = score_two_models(in, clean, along, every);
    // Measured: in every direction the truth's best on each seed; along the
    // normals results of 5.4 to 7.6 times its error (held to 3).
    EXPECT_EQ(argmin(by_every), argmin(truth)) << "seed " << seed;
    EXPECT_GT(truth[argmin(by_along)], 3 * truth[argmin(truth)]) << "seed " << seed;
  }
}

TEST(Recorrupted, BadArgumentsAreRefused) {
  const Mesh m = test::icosphere(2);
  EXPECT_THROW(RecorruptedPair(m, 0.0), InvalidArgument);
  EXPECT_THROW(RecorruptedPair(m, std::nan("")), InvalidArgument);
  EXPECT_THROW(RecorruptedPair(m, 0.1, 0.0), InvalidArgument);
  // A bulk of none is a level the impulse model takes, the Gaussian one not.
  EXPECT_NO_THROW(RecorruptedPair(m, 0.0, 0.5, 1, NoiseModel::WithImpulses));
  EXPECT_THROW(RecorruptedPair(m, -0.1, 0.5, 1, NoiseModel::WithImpulses), InvalidArgument);
  EXPECT_THROW(RecorruptedPair(m, 0.1, 0.5, 1, NoiseModel::Gaussian, -0.1), InvalidArgument);
  EXPECT_THROW(RecorruptedPair(m, 0.1, 0.5, 1, NoiseModel::Gaussian, std::nan("")), InvalidArgument);
  const RecorruptedPair p(m, 0.1);
  Mesh other = test::icosphere(1);
  EXPECT_THROW(p.corrupt(other), InvalidArgument);
  EXPECT_THROW(p.score(other), InvalidArgument);
  EXPECT_THROW(p.score(m, std::vector<char>(m.n_faces() - 1, 1)), InvalidArgument);
}

// A face mask counts those faces only: all of them is the plain score, and
// the two halves' scores average to it by their face counts.
TEST(Recorrupted, AFaceMaskScoresThoseFacesOnly) {
  const Mesh clean = test::icosphere(3);
  const Mesh m = test::noisy(clean, 0.2);
  const RecorruptedPair p(m, 0.2 * mean_edge_length(m));
  Mesh y1 = m;
  p.corrupt(y1);
  const std::size_t nf = m.n_faces();
  std::vector<char> all(nf, 1), upper(nf, 0), lower(nf, 0);
  std::size_t n_upper = 0;
  for (auto f : m.faces()) {
    const bool up = m.calc_face_centroid(f)[2] > 0;
    (up ? upper : lower)[std::size_t(f.idx())] = 1;
    n_upper += up;
  }
  ASSERT_GT(n_upper, nf / 4);
  ASSERT_LT(n_upper, 3 * nf / 4);
  EXPECT_EQ(p.score(y1, all), p.score(y1));
  const double mixed = (p.score(y1, upper) * double(n_upper) + p.score(y1, lower) * double(nf - n_upper)) / double(nf);
  EXPECT_NEAR(mixed, p.score(y1), 1e-12 * p.score(y1));
  EXPECT_NE(p.score(y1, upper), p.score(y1, lower));
}
