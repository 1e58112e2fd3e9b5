#include "core/eval/evaluate.h"

#include "core/errors.h"
#include "core/eval/closest_point.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

namespace {
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(detail::point_triangle_distance2(p, a, b, c));
}
}  // namespace

TEST(Metrics, PointTriangleDistanceRegions) {
  Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(point_triangle_distance(Vec3(0.2, 0.2, 3), a, b, c), 3.0, 1e-15);    // face
  EXPECT_NEAR(point_triangle_distance(Vec3(-1, -1, 0), a, b, c), std::sqrt(2.0), 1e-15);  // vertex a
  EXPECT_NEAR(point_triangle_distance(Vec3(0.5, -2, 0), a, b, c), 2.0, 1e-15);     // edge ab
  EXPECT_NEAR(point_triangle_distance(Vec3(1, 1, 0), a, b, c), std::sqrt(0.5), 1e-15);  // edge bc
  // Degenerate (collinear) triangle: distance to the segment.
  EXPECT_NEAR(point_triangle_distance(Vec3(0.5, 1, 0), a, b, Vec3(2, 0, 0)), 1.0, 1e-15);
}

TEST(Metrics, IdenticalMeshesHaveZeroError) {
  Mesh m = test::icosphere(2);
  auto e = Evaluator(m).evaluate(m);
  EXPECT_EQ(e.theta_deg, 0.0);
  EXPECT_EQ(e.ev, 0.0);
  EXPECT_EQ(e.mean_vertex_distance, 0.0);
  EXPECT_DOUBLE_EQ(e.volume_ratio, 1.0);
}

TEST(Metrics, LiftedPlaneVertex) {
  // One interior vertex lifted by d: Ev uses the true distance to the clean
  // plane (d), weighted by the areas of the faces around it.
  Mesh clean = test::plane(4, 4.0), res = clean;
  auto v = res.vertex_handle(12);  // centre of the 5x5 grid
  res.set_point(v, res.point(v) + Vec3(0, 0, 0.5));
  auto e = Evaluator(clean).evaluate(res);
  double area_around = 0, total = 0;
  for (auto f : res.faces()) total += res.calc_face_area(f);
  for (auto f : res.vf_range(v)) area_around += res.calc_face_area(f);
  EXPECT_NEAR(e.ev, std::sqrt(area_around * 0.25 / (3 * total)), 1e-12);
  EXPECT_NEAR(e.mean_vertex_distance, 0.5 / 25, 1e-12);
  EXPECT_GT(e.theta_deg, 0.0);
}

TEST(Metrics, TangentialMoveHasNoEvButVertexDistance) {
  Mesh clean = test::plane(4, 4.0), res = clean;
  auto v = res.vertex_handle(12);
  res.set_point(v, res.point(v) + Vec3(0.1, 0, 0));
  auto e = Evaluator(clean).evaluate(res);
  EXPECT_NEAR(e.ev, 0.0, 1e-15);
  EXPECT_NEAR(e.mean_vertex_distance, 0.1 / 25, 1e-12);
}

TEST(Metrics, ScaledSphereVolumeRatio) {
  Mesh clean = test::icosphere(2, 1.0), res = test::icosphere(2, 0.5);
  EXPECT_NEAR(Evaluator(clean).evaluate(res).volume_ratio, 0.125, 1e-12);
}

TEST(Metrics, DifferentSizesRejected) {
  try {
    require_same_connectivity(test::icosphere(1), test::icosphere(2));
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_STREQ(e.what(), "meshes differ in size: result has 42 vertices / 80 faces, reference has 162 / 320");
  }
}
