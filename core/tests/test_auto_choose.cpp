// Choosing without a reference (auto_choose.h): the ranking is the same for
// any thread count, and above search_vertices the grid runs on a sample whose
// best candidates are confirmed on the whole mesh.
#include "core/eval/auto_choose.h"
#include "core/errors.h"
#include "core/eval/recorrupted.h"
#include "core/noise.h"
#include "core/noise_level.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace bmd;

TEST(AutoChoose, TheRankingIsTheSameForAnyThreadCount) {
  const Mesh m = test::noisy(test::icosphere(3), 0.2);
  AutoParams p;
  p.threads = 1;
  const AutoResult a = auto_choose(m, p);
  p.threads = 2;
  const AutoResult b = auto_choose(m, p);
  EXPECT_EQ(a.sample_vertices, 0u);
  ASSERT_EQ(a.ranked.size(), b.ranked.size());
  for (std::size_t i = 0; i < a.ranked.size(); ++i) {
    EXPECT_EQ(a.ranked[i].label, b.ranked[i].label);
    EXPECT_EQ(a.ranked[i].iterations, b.ranked[i].iterations);
    EXPECT_EQ(a.ranked[i].score, b.ranked[i].score);
    EXPECT_FALSE(a.ranked[i].on_sample);
    if (i) {
      EXPECT_LE(a.ranked[i - 1].score, a.ranked[i].score);
    }
  }
}

TEST(AutoChoose, NoiseInEveryDirectionIsAddedInEveryDirection) {
  // The same sphere with noise along the normals and with noise in random
  // directions: only the second reads as jittered within the surface, and
  // only there does the score add its noise in every direction.
  const Mesh along = test::noisy(test::icosphere(4), 0.3);
  Mesh random = test::icosphere(4);
  NoiseParams np;
  np.sigma = 0.3;
  np.direction = NoiseDirection::Random;
  add_noise(random, np);
  AutoParams p;
  p.max_iterations = 2;  // the model is chosen before any candidate runs
  const AutoResult a = auto_choose(along, p), r = auto_choose(random, p);
  EXPECT_FALSE(a.isotropic);
  EXPECT_LT(a.tangential, 0.5 * added_noise_level(a.noise, a.ranking));
  EXPECT_TRUE(r.isotropic);
  EXPECT_GE(r.tangential, kIsotropicRatio * added_noise_level(r.noise, r.ranking));
  // Searched on a sample (its patches cut out of the mesh), the same model.
  p.search_vertices = kMinSearchVertices;
  const AutoResult rs = auto_choose(random, p);
  EXPECT_GT(rs.sample_vertices, 0u);
  EXPECT_TRUE(rs.isotropic);
  // Impulses on a noiseless bulk (a plane, which the jets fit exactly):
  // nothing is added, in any direction.
  Mesh spikes = test::plane(40);
  NoiseParams ip;
  ip.sigma = 0.9;
  ip.impulsive_fraction = 0.1;
  add_noise(spikes, ip);
  p.search_vertices = AutoParams{}.search_vertices;
  const AutoResult s = auto_choose(spikes, p);
  EXPECT_EQ(s.ranking, NoiseModel::WithImpulses);
  EXPECT_EQ(added_noise_level(s.noise, s.ranking), 0.0);
  EXPECT_FALSE(s.isotropic);
}

TEST(AutoChoose, ABigMeshIsSearchedOnASampleAndTheBestConfirmed) {
  const Mesh m = test::noisy(test::icosphere(4), 0.2);  // 2562 vertices
  AutoParams p;
  p.search_vertices = 1000;
  p.confirm = 2;
  p.threads = 2;  // against one below, even on a machine of one core
  const AutoResult r = auto_choose(m, p);
  EXPECT_GT(r.sample_vertices, 800u);  // a centre inside an earlier patch adds none
  EXPECT_LE(r.sample_vertices, 1000u);
  ASSERT_GT(r.ranked.size(), 2u);
  EXPECT_FALSE(r.ranked[0].on_sample);
  EXPECT_FALSE(r.ranked[1].on_sample);
  EXPECT_LE(r.ranked[0].score, r.ranked[1].score);
  for (std::size_t i = 2; i < r.ranked.size(); ++i) EXPECT_TRUE(r.ranked[i].on_sample) << r.ranked[i].label;
  // The confirmed candidates run one at a time, each step on every thread:
  // the same bits on one thread.
  p.threads = 1;
  const AutoResult one = auto_choose(m, p);
  ASSERT_EQ(one.ranked.size(), r.ranked.size());
  for (std::size_t i = 0; i < r.ranked.size(); ++i) {
    EXPECT_EQ(one.ranked[i].label, r.ranked[i].label);
    EXPECT_EQ(one.ranked[i].iterations, r.ranked[i].iterations);
    EXPECT_EQ(one.ranked[i].score, r.ranked[i].score);
    EXPECT_EQ(one.ranked[i].estimate, r.ranked[i].estimate);
  }
}

// Confirming runs whole-mesh candidates one at a time: progress comes within
// each one's steps (the first of two ends at 0.75), and a cancel there stops
// the search with Cancelled, not as a failed candidate.
TEST(AutoChoose, ConfirmingReportsAndCancelsWithinACandidate) {
  const Mesh m = test::noisy(test::icosphere(4), 0.2);  // 2562 vertices
  AutoParams p;
  p.search_vertices = 1000;
  p.confirm = 2;
  std::vector<float> seen;
  auto progress = [&](float f) {
    seen.push_back(f);
    return f < 0.6f;
  };
  EXPECT_THROW(auto_choose(m, p, progress), Cancelled);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::any_of(seen.begin(), seen.end(), [](float f) { return f > 0.5f && f < 0.75f; }))
      << "no progress within the first confirmed candidate";
  EXPECT_GE(seen.back(), 0.6f);  // the search stopped at the first refusal
  for (std::size_t i = 0; i + 1 < seen.size(); ++i) EXPECT_LT(seen[i], 0.6f) << i;
}

// Around a vertex the sample is one patch grown from it: a disc with one
// boundary, its first vertex that one; the search then reports where it ran.
TEST(AutoChoose, AroundAVertexTheSampleIsOnePatchFromIt) {
  const Mesh m = test::icosphere(5);  // 10242 vertices
  const int v = 777;
  const SearchSample s = search_sample(m, 2000, 8, 2, v);
  EXPECT_LE(s.scored_vertices, 2000u);
  EXPECT_GT(s.scored_vertices, 1900u);
  EXPECT_EQ(s.mesh.point(Mesh::VertexHandle(0)), m.point(Mesh::VertexHandle(v)));
  EXPECT_EQ(boundary_loops(s.mesh).size(), 1u);
  EXPECT_THROW(search_sample(m, 2000, 8, 2, int(m.n_vertices())), InvalidArgument);

  const Mesh noisy = test::noisy(test::icosphere(4), 0.2);  // 2562 vertices
  AutoParams p;
  p.around = 5;
  p.around_vertices = 1000;
  const AutoResult r = auto_choose(noisy, p);
  EXPECT_EQ(r.around, 5);
  EXPECT_GT(r.sample_vertices, 900u);
  EXPECT_LE(r.sample_vertices, 1000u);
  p.around = int(noisy.n_vertices());
  EXPECT_THROW(auto_choose(noisy, p), InvalidArgument);
  p.around = 5;
  p.around_vertices = 999;
  EXPECT_THROW(auto_choose(noisy, p), InvalidArgument);

  // On a loose part too small to search the patch stops at the part, and
  // the search refuses it: spread patches would not have.
  Mesh two = noisy;
  const Mesh small = test::icosphere(1);  // 42 vertices
  std::vector<Mesh::VertexHandle> vh;
  for (auto v : small.vertices()) vh.push_back(two.add_vertex(small.point(v) + Vec3(5, 0, 0)));
  for (auto f : small.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : small.fv_range(f)) c.push_back(vh[std::size_t(v.idx())]);
    two.add_face(c);
  }
  p.around_vertices = 1000;
  p.around = int(vh.front().idx());
  try {
    auto_choose(two, p);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "vertex " + std::to_string(p.around) +
                                         " is on a connected part of 42 vertices: a search needs at least 1000");
  }
  p.around = 0;  // on the sphere of 2562: searched
  EXPECT_GT(auto_choose(two, p).sample_vertices, 900u);
}

TEST(AutoChoose, TheSampleIsPatchesOfTheMesh) {
  const Mesh m = test::icosphere(5);
  const Mesh s = search_sample(m, 2000, 4, 0).mesh;
  EXPECT_LE(s.n_vertices(), 2000u);
  EXPECT_GT(s.n_vertices(), 1900u);
  EXPECT_GT(s.n_faces(), s.n_vertices());  // patches, not scattered vertices
  std::size_t boundary = 0;
  for (auto v : s.vertices()) boundary += s.is_boundary(v);
  EXPECT_GT(boundary, 0u);
  EXPECT_LT(boundary, s.n_vertices() / 4);
  const SearchSample whole = search_sample(m, m.n_vertices(), 4);
  EXPECT_EQ(whole.mesh.n_vertices(), m.n_vertices());
  EXPECT_TRUE(whole.scored.empty());
  EXPECT_THROW(search_sample(m, 100, 0), InvalidArgument);
  EXPECT_THROW(search_sample(m, 100, 4, -1), InvalidArgument);
}

// The cores are the size asked, and the margin keeps every scored vertex
// two rings from the cut (the sphere has no boundary of its own).
TEST(AutoChoose, TheSamplesCoresAreTwoRingsFromTheCut) {
  const Mesh m = test::icosphere(5);
  const SearchSample s = search_sample(m, 2000, 4, 2);
  ASSERT_EQ(s.scored.size(), s.mesh.n_vertices());
  std::size_t scored = 0;
  for (char c : s.scored) scored += c != 0;
  EXPECT_EQ(scored, s.scored_vertices);
  EXPECT_LE(scored, 2000u);
  EXPECT_GT(scored, 1900u);
  EXPECT_GT(s.mesh.n_vertices(), scored + 200);  // two rings around four patches
  std::size_t cut = 0;
  for (auto v : s.mesh.vertices()) {
    if (!s.mesh.is_boundary(v)) continue;
    ++cut;
    EXPECT_FALSE(s.scored[std::size_t(v.idx())]) << v.idx();
    for (auto w : s.mesh.vv_range(v)) EXPECT_FALSE(s.scored[std::size_t(w.idx())]) << v.idx() << " " << w.idx();
  }
  EXPECT_GT(cut, 0u);
  // The same positions: patches cut out, nothing moved.
  const Mesh plain = search_sample(m, 2000, 4, 0).mesh;
  for (std::size_t i = 0; i < plain.n_vertices(); ++i)
    EXPECT_EQ(plain.point(Mesh::VertexHandle(int(i))), s.mesh.point(Mesh::VertexHandle(int(i))));
}

// On a sample, the winner's score is the recorrupted score of its own run
// on the sample over the cores' faces only: the margin does not count.
TEST(AutoChoose, OnASampleOnlyTheCoresAreScored) {
  const Mesh m = test::noisy(test::icosphere(4), 0.2);  // 2562 vertices
  AutoParams p;
  p.search_vertices = 1000;
  const AutoResult r = auto_choose(m, p);
  ASSERT_GT(r.sample_vertices, 0u);
  ASSERT_EQ(r.ranking, NoiseModel::Gaussian);
  const AutoCandidate& best = r.ranked.front();
  ASSERT_GT(best.iterations, 0);
  const SearchSample s = search_sample(m, p.search_vertices);
  ASSERT_EQ(s.scored_vertices, r.sample_vertices);
  const RecorruptedPair pair(s.mesh, r.noise.rms, p.alpha, 1, NoiseModel::Gaussian);
  Mesh y1 = s.mesh;
  pair.corrupt(y1);
  auto stepper = best.settings.method()->make(y1, best.settings, {});
  for (int it = 1; it <= best.iterations; ++it) stepper->step(y1, {}, true, 1);
  std::vector<char> faces(s.mesh.n_faces(), 1);
  for (auto f : s.mesh.faces())
    for (auto v : s.mesh.fv_range(f))
      if (!s.scored[std::size_t(v.idx())]) faces[std::size_t(f.idx())] = 0;
  EXPECT_EQ(best.score, pair.score(y1, faces)) << best.label;
  EXPECT_NE(best.score, pair.score(y1)) << best.label;
}
