#include "core/filter/estimate.h"

#include "core/errors.h"
#include "core/noise.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

TEST(Estimate, GridPlaneCountsAndFlatOffsets) {
  Mesh m = test::plane(10, 10.0);  // unit grid
  int centre = 5 * 11 + 5;
  auto e = estimate_parameters(m, centre, 1.5);
  EXPECT_DOUBLE_EQ(e.sigma_c, 1.5);
  EXPECT_DOUBLE_EQ(e.rho, 3.0);
  EXPECT_EQ(e.neighbours, 9u);  // centre + 4 axis + 4 diagonal (sqrt 2 < 1.5)
  EXPECT_EQ(e.sigma_s, 0.0);
  EXPECT_EQ(e.nearest_vertex, centre);
  EXPECT_NEAR(e.normal[2], 1.0, 1e-12);
}

TEST(Estimate, SphereOffsetsMatchGeometry) {
  // On a sphere of radius R the offset of a point at chord t is -t^2/(2R).
  const double R = 2.0;
  Mesh m = test::icosphere(4, R);
  auto e = estimate_parameters(m, 0, 0.5);
  ASSERT_GT(e.neighbours, 10u);
  double m1 = 0, m2 = 0;
  for (int i : e.vertices) {
    double t2 = (m.point(m.vertex_handle(i)) - m.point(m.vertex_handle(0))).sqrnorm();
    double h = -t2 / (2 * R);
    m1 += h;
    m2 += h * h;
  }
  m1 /= e.neighbours;
  m2 /= e.neighbours;
  EXPECT_NEAR(e.sigma_s, std::sqrt(m2 - m1 * m1), 1e-3 * std::sqrt(m2 - m1 * m1) + 1e-9);
}

TEST(Estimate, NoisyPlaneSigmaSTracksNoise) {
  Mesh m = test::plane(60, 60.0);
  NoiseParams np;
  np.sigma = 0.2;
  add_noise(m, np);
  const double sigma = 0.2 * mean_edge_length(test::plane(60, 60.0));
  // Offsets are measured from the noisy vertex's own tangent plane, so a small
  // radius sees roughly the noise itself ...
  auto e = estimate_parameters(m, 30 * 61 + 30, 2.5);
  EXPECT_GT(e.sigma_s, 0.7 * sigma);
  EXPECT_LT(e.sigma_s, 1.5 * sigma);
  // ... and a large one adds the tilt of that plane.
  EXPECT_GT(estimate_parameters(m, 30 * 61 + 30, 12.0).sigma_s, 2 * e.sigma_s);
}

TEST(Estimate, FacePointAtACornerEqualsTheVertex) {
  Mesh m = test::icosphere(3);
  NoiseParams np;
  add_noise(m, np);
  auto f = m.face_handle(17);
  int corner = (*m.fv_range(f).begin()).idx();
  auto a = estimate_parameters(m, corner, 0.3);
  auto b = estimate_parameters(m, 17, Vec3(1, 0, 0), 0.3);
  EXPECT_EQ(a.neighbours, b.neighbours);
  EXPECT_DOUBLE_EQ(a.sigma_s, b.sigma_s);
  EXPECT_EQ(b.nearest_vertex, corner);
}

TEST(Estimate, ThinPartFarSideNotCounted) {
  // Two parallel planes 0.1 apart, not connected: the far one never counts.
  Mesh m = test::plane(4, 4.0);
  std::vector<Mesh::VertexHandle> vh;
  for (auto v : m.vertices()) vh.push_back(m.add_vertex(m.point(v) + Vec3(0, 0, 0.1)));
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      m.add_face(vh[j * 5 + i], vh[j * 5 + i + 1], vh[(j + 1) * 5 + i + 1]);
      m.add_face(vh[j * 5 + i], vh[(j + 1) * 5 + i + 1], vh[(j + 1) * 5 + i]);
    }
  auto e = estimate_parameters(m, 12, 1.2);
  EXPECT_EQ(e.neighbours, 5u);
  EXPECT_EQ(e.sigma_s, 0.0);
}

TEST(Estimate, ErrorsNameTheProblem) {
  Mesh m = test::icosphere(1);
  try {
    estimate_parameters(m, 42, 0.1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "vertex 42 out of range (mesh has 42 vertices)");
  }
  try {
    estimate_parameters(m, 0, -1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "radius must be a positive number (got -1.000000)");
  }
  m.add_vertex(Vec3(9, 9, 9));
  try {
    estimate_parameters(m, 42, 0.1);
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_STREQ(e.what(), "vertex 42 belongs to no face: it has no tangent plane");
  }
}

TEST(Estimate, ConvertsToFilterParameters) {
  // The one place an estimate becomes parameters: sigma_c, sigma_s, rho set,
  // everything else kept from the base.
  Mesh m = test::icosphere(3);
  auto e = estimate_parameters(m, 0, 0.3);
  BilateralParams base;
  base.adaptive = true;
  base.normal_rings = 2;
  const BilateralParams p = e.to_params(base);
  EXPECT_EQ(p.sigma_c, e.sigma_c);
  EXPECT_EQ(p.sigma_s, e.sigma_s);
  EXPECT_EQ(p.rho, e.rho);
  EXPECT_TRUE(p.adaptive);
  EXPECT_EQ(p.normal_rings, 2);
}

// The radius that reaches a second vertex, exactly: the message for a too
// small radius names it, so it must be the threshold and not near it.
TEST(Estimate, RadiusForTwoIsTheThreshold) {
  Mesh m = test::plane(10, 10.0);  // unit grid
  const int centre = 5 * 11 + 5;
  auto e = estimate_parameters(m, centre, 0.25);
  EXPECT_EQ(e.neighbours, 1u);  // the centre alone
  EXPECT_DOUBLE_EQ(e.radius_for_two, 1.0);  // its nearest neighbour, one edge away
  EXPECT_EQ(estimate_parameters(m, centre, 1.0).neighbours, 1u);  // strictly within: not yet
  EXPECT_EQ(estimate_parameters(m, centre, 1.0 + 1e-9).neighbours, 5u);
  // On a face (growth from its corners): just below the threshold at most one
  // vertex, just above it two or more (at it, sqrt's rounding decides).
  Mesh noisy = test::noisy(test::icosphere(3), 0.2);
  for (int f : {0, 17, 101}) {
    const Vec3 bary(0.7, 0.2, 0.1);
    auto p = estimate_parameters(noisy, f, bary, 1e-6);
    ASSERT_LE(p.neighbours, 1u);
    ASSERT_TRUE(std::isfinite(p.radius_for_two));
    EXPECT_LE(estimate_parameters(noisy, f, bary, p.radius_for_two * (1 - 1e-12)).neighbours, 1u) << f;
    EXPECT_GE(estimate_parameters(noisy, f, bary, p.radius_for_two * (1 + 1e-12)).neighbours, 2u) << f;
  }
}
