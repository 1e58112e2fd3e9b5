// The Evaluator against hand-computed values (core/eval/evaluator.cpp).
#include "core/errors.h"
#include "core/eval/evaluate.h"
#include "core/noise.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include "core/eval/closest_point.h"

#include <cmath>
#include <random>

using namespace bmd;

namespace {

Mesh scaled(Mesh m, double s) {
  for (auto v : m.vertices()) m.set_point(v, m.point(v) * s);
  return m;
}

}  // namespace

// Scaling an icosphere about its centre by s: every vertex moves radially by
// (s - 1) r, which lies in its normal cone, so its distance to the clean
// surface is (s - 1) r too; normals do not change; the volume goes as s^3.
TEST(EvalEvaluator, ScaledIcosphere) {
  const Mesh clean = test::icosphere(2, 1.0);
  const Mesh cur = scaled(clean, 1.01);
  Evaluator e(clean);
  auto m = e.evaluate(cur);
  EXPECT_TRUE(m.same_connectivity);
  EXPECT_NEAR(m.theta_deg, 0.0, 1e-6);
  EXPECT_NEAR(m.mean_vertex_distance, 0.01, 1e-12);
  EXPECT_NEAR(m.max_vertex_distance, 0.01, 1e-12);
  EXPECT_NEAR(m.ev, 0.01, 1e-12);
  EXPECT_NEAR(m.volume_ratio, 1.01 * 1.01 * 1.01, 1e-12);
  EXPECT_TRUE(std::isnan(m.hausdorff));  // same connectivity, Auto: not computed
  EXPECT_TRUE(std::isnan(m.surface_mean));
}

// Rotating a cube by a about z turns the normals of 4 of its 6 sides by a and
// leaves the other 2: theta = 4/6 a.
TEST(EvalEvaluator, RotatedCubeTheta) {
  const Mesh clean = test::cube(2, 1.0);
  Mesh cur = clean;
  const double a = 10.0 * M_PI / 180;
  for (auto v : cur.vertices()) {
    Vec3 p = cur.point(v);
    cur.set_point(v, Vec3(std::cos(a) * p[0] - std::sin(a) * p[1], std::sin(a) * p[0] + std::cos(a) * p[1], p[2]));
  }
  auto m = Evaluator(clean).evaluate(cur);
  EXPECT_NEAR(m.theta_deg, 10.0 * 4 / 6, 1e-9);
  EXPECT_NEAR(m.volume_ratio, 1.0, 1e-12);
  auto per_face = Evaluator(clean).face_normal_error_deg(cur);
  ASSERT_EQ(per_face.size(), cur.n_faces());
  int turned = 0;
  for (float x : per_face) {
    EXPECT_TRUE(std::abs(x) < 1e-4 || std::abs(x - 10.0f) < 1e-4) << x;
    turned += std::abs(x - 10.0f) < 1e-4;
  }
  EXPECT_EQ(turned, static_cast<int>(cur.n_faces()) * 4 / 6);
}

// A cube of half-size 0.5 against one of 0.55 with another subdivision: the
// reference's vertices all lie 0.05 inside the bigger cube; the bigger cube's
// vertices lie 0.05 (sides), 0.05 sqrt 2 (edges) or 0.05 sqrt 3 (corners) off.
TEST(EvalEvaluator, ScaledCubeTwoSidedDistance) {
  const Mesh clean = test::cube(2, 0.5);
  const Mesh cur = test::cube(3, 0.55);
  ASSERT_EQ(cur.n_vertices(), 56u);  // 8 corners, 24 on edges, 24 inside sides
  Evaluator e(clean);
  EXPECT_FALSE(e.same_connectivity(cur));
  auto m = e.evaluate(cur);
  EXPECT_FALSE(m.same_connectivity);
  EXPECT_TRUE(std::isnan(m.theta_deg));
  EXPECT_TRUE(std::isnan(m.ev));
  const double diag = std::sqrt(3.0);
  const double mean_cur = (24 * 0.05 + 24 * 0.05 * std::sqrt(2.0) + 8 * 0.05 * std::sqrt(3.0)) / 56;
  EXPECT_NEAR(m.surface_mean, 0.5 * (mean_cur + 0.05) / diag, 1e-12);
  EXPECT_NEAR(m.hausdorff, 0.05 * std::sqrt(3.0) / diag, 1e-12);
  EXPECT_TRUE(e.units_warning(cur).empty());
}

TEST(EvalEvaluator, SurfaceDistanceAlwaysAgreesWithVertexDistance) {
  const Mesh clean = test::icosphere(2, 1.0);
  EvalOptions o;
  o.surface_distance = SurfaceDistance::Always;
  auto m = Evaluator(clean).evaluate(scaled(clean, 1.02), o);
  // A clean vertex lies 0.02 h_f from a scaled face's plane (h_f < 1 the
  // face's distance from the centre), so the larger side is the scaled
  // vertices' 0.02.
  EXPECT_NEAR(m.hausdorff, 0.02 / bbox_diagonal(clean), 1e-12);
  EXPECT_NEAR(m.ev, 0.02, 1e-12);
}

TEST(EvalEvaluator, UnitsWarning) {
  const Mesh clean = test::cube(2, 0.5);
  Evaluator e(clean);
  const std::string w = e.units_warning(scaled(clean, 1000));
  EXPECT_NE(w.find("differ by more than 10x"), std::string::npos) << w;
  EXPECT_TRUE(e.units_warning(scaled(clean, 9)).empty());
}

TEST(EvalEvaluator, MatchesCompareMeshesAndThreads) {
  const Mesh clean = test::icosphere(3, 1.0);
  const Mesh noisy = test::noisy(clean, 0.3);
  Evaluator e(clean);
  auto c = Evaluator(clean).evaluate(noisy);
  EvalOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.surface_distance = two.surface_distance = SurfaceDistance::Always;
  auto a = e.evaluate(noisy, one), b = e.evaluate(noisy, two);
  EXPECT_EQ(a.theta_deg, c.theta_deg);
  EXPECT_EQ(a.ev, c.ev);
  // Bit-identical for any thread count.
  EXPECT_EQ(a.theta_deg, b.theta_deg);
  EXPECT_EQ(a.ev, b.ev);
  EXPECT_EQ(a.hausdorff, b.hausdorff);
  EXPECT_EQ(a.surface_mean, b.surface_mean);
  EXPECT_EQ(e.face_normal_error_deg(noisy, 1), e.face_normal_error_deg(noisy, 2));
  EXPECT_GT(a.theta_deg, 1.0);
}

// The exact distance agrees with a brute-force minimum over all triangles.
TEST(EvalEvaluator, DistancesMatchBruteForce) {
  const Mesh clean = test::icosphere(2, 1.0);
  Evaluator e(clean);
  std::vector<Vec3> pts = {{0, 0, 0}, {2, 0.3, -0.1}, {0.1, 0.9, 0.2}, {-0.5, -0.5, 0.7}, {0, 0, 5}};
  auto d = e.distances_to_reference(pts);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double best = 1e300;
    for (auto f : clean.faces()) {
      std::vector<Vec3> c;
      for (auto v : clean.fv_range(f)) c.push_back(clean.point(v));
      best = std::min(best, std::sqrt(detail::point_triangle_distance2(pts[i], c[0], c[1], c[2])));
    }
    EXPECT_EQ(d[i], best) << i;
  }
}

// The ring fast path (a clearance proves the ring's nearest face) gives the
// same Ev bits as a brute-force minimum over all faces, for small moves that
// take it and large ones that fall back to the BVH: 2 x 20 x 162 random
// points, moved in any direction or along the normal (as noise moves them,
// where the lifted clearances give the proof). 320 faces are one summation
// chunk, so the sums below run in its order.
TEST(EvalEvaluator, RingFastPathMatchesBruteForce) {
  const Mesh clean = test::icosphere(2, 1.0);
  Evaluator e(clean);
  std::vector<std::array<int, 3>> corners;
  for (auto f : clean.faces()) {
    auto h = clean.halfedge_handle(f);
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k, h = clean.next_halfedge_handle(h)) c[k] = clean.to_vertex_handle(h).idx();
    corners.push_back(c);
  }
  ASSERT_LT(corners.size(), 1024u);
  std::mt19937 rng(14);
  for (int trial = 0; trial < 40; ++trial) {
    const bool along_normal = trial >= 20;
    const double scale = 0.002 * std::pow(1.4, trial % 20);  // up to ~1 mean edge (0.3) and beyond
    std::normal_distribution<double> n(0, scale);
    Mesh cur = clean;
    for (auto v : cur.vertices()) {
      const Vec3 q = cur.point(v);  // on the unit sphere: q is its normal
      cur.set_point(v, q + (along_normal ? q * n(rng) : Vec3(n(rng), n(rng), n(rng))));
    }
    const Vec3* p = cur.points();
    const Vec3* q = clean.points();
    std::vector<double> d2(cur.n_vertices());
    for (std::size_t v = 0; v < d2.size(); ++v) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& c : corners) best = std::min(best, detail::point_triangle_distance2(p[v], q[c[0]], q[c[1]], q[c[2]]));
      d2[v] = best;
    }
    double num = 0, area = 0;
    for (const auto& c : corners) {
      const double a = 0.5 * OpenMesh::cross(p[c[1]] - p[c[0]], p[c[2]] - p[c[0]]).norm();
      num += a * (d2[c[0]] + d2[c[1]] + d2[c[2]]);
      area += a;
    }
    EvalOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const auto r1 = e.evaluate(cur, one), r2 = e.evaluate(cur, two);
    EXPECT_EQ(r1.ev, std::sqrt(num / (3 * area))) << "trial " << trial;
    EXPECT_EQ(r1.ev, r2.ev) << "trial " << trial;
    EXPECT_GT(r1.ev, 0);
  }
}

TEST(EvalEvaluator, ReferenceWithoutFacesRejected) {
  Mesh empty;
  empty.add_vertex(Vec3(0, 0, 0));
  try {
    Evaluator e(empty);
    FAIL() << "expected InvalidMesh";
  } catch (const InvalidMesh& x) {
    EXPECT_STREQ(x.what(), "the reference mesh has no faces");
  }
}

// A collapse never scores: a face of zero area counts 90 degrees in theta,
// the count of such faces is reported, and with no area left Ev is NaN.
TEST(EvalEvaluator, CollapsedFacesNeverScoreAsPerfect) {
  const Mesh clean = test::icosphere(2);
  Evaluator ev(clean);
  Mesh point = clean;
  for (auto v : point.vertices()) point.set_point(v, Vec3(0.1, 0.2, 0.3));
  const ReferenceMetrics all = ev.evaluate(point);
  EXPECT_NEAR(all.theta_deg, 90.0, 1e-9);
  EXPECT_EQ(all.degenerate_faces, clean.n_faces());
  EXPECT_TRUE(std::isnan(all.ev));

  // One face's corners moved onto one point: it collapses, and so do its
  // three edge neighbours (two corners each on that point).
  Mesh one = clean;
  const auto f = *one.faces().begin();
  Vec3 c(0, 0, 0);
  for (auto v : one.fv_range(f)) c += Vec3(one.point(v)) / 3.0;
  for (auto v : one.fv_range(f)) one.set_point(v, c);
  const ReferenceMetrics r = ev.evaluate(one);
  EXPECT_EQ(r.degenerate_faces, 4u);
  EXPECT_GT(r.theta_deg, 90.0 / double(clean.n_faces()));
  EXPECT_EQ(ev.evaluate(clean).degenerate_faces, 0u);
  EXPECT_EQ(ev.evaluate(clean).theta_deg, 0.0);
}
