#include "core/closest_point.h"

#include "core/errors.h"
#include "core/io/io.h"
#include "core/eval/closest_point.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace bmd;

namespace {
void expect_weights(const Vec3& got, const Vec3& want) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-15) << "weight " << k;
}
}  // namespace

TEST(ClosestPoint, EachRegionOfATriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  expect_weights(closest_barycentric(Vec3(0.25, 0.5, 3), a, b, c), Vec3(0.25, 0.25, 0.5));  // above the inside
  expect_weights(closest_barycentric(Vec3(-1, -2, 1), a, b, c), Vec3(1, 0, 0));           // beyond corner a
  expect_weights(closest_barycentric(Vec3(3, -1, 0), a, b, c), Vec3(0, 1, 0));            // beyond b
  expect_weights(closest_barycentric(Vec3(0.1, 5, -2), a, b, c), Vec3(0, 0, 1));          // beyond c
  expect_weights(closest_barycentric(Vec3(0.25, -1, 0), a, b, c), Vec3(0.75, 0.25, 0));   // off edge ab
  expect_weights(closest_barycentric(Vec3(-1, 0.5, 7), a, b, c), Vec3(0.5, 0, 0.5));      // off edge ac
  expect_weights(closest_barycentric(Vec3(1, 1, 0), a, b, c), Vec3(0, 0.5, 0.5));         // off edge bc
  // Collinear corners: the nearest point of the segment they span (several
  // weights name it; the point is what counts).
  const Vec3 p(0, 0, 0), q(2, 0, 0), r(1, 0, 0);
  const Vec3 w = closest_barycentric(Vec3(0.5, 1, 0), p, q, r);
  EXPECT_NEAR((p * w[0] + q * w[1] + r * w[2] - Vec3(0.5, 0, 0)).norm(), 0, 1e-15);
  EXPECT_DOUBLE_EQ(w[0] + w[1] + w[2], 1.0);
}

TEST(ClosestPoint, AboveAFaceOfAConvexMeshIsThatFace) {
  Mesh m = test::icosphere(3);
  for (int f : {0, 40, 1279}) {
    Vec3 c[3];
    int k = 0;
    for (auto v : m.fv_range(m.face_handle(f))) c[k++] = m.point(v);
    const Vec3 centroid = (c[0] + c[1] + c[2]) / 3;
    const Vec3 n = OpenMesh::cross(c[1] - c[0], c[2] - c[0]).normalized();
    auto s = closest_surface_point(m, centroid + n * 0.5);
    EXPECT_EQ(s.face, f);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.barycentric[i], 1.0 / 3, 1e-12);
    EXPECT_NEAR(s.distance, 0.5, 1e-12);
    EXPECT_NEAR((s.point - centroid).norm(), 0, 1e-12);
  }
}

TEST(ClosestPoint, AgreesWithEveryTriangleDistance) {
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 20; ++i) {
    const Vec3 q(u(rng), u(rng), u(rng));
    double best = INFINITY;
    for (auto f : m.faces()) {
      Vec3 c[3];
      int k = 0;
      for (auto v : m.fv_range(f)) c[k++] = m.point(v);
      best = std::min(best, std::sqrt(detail::point_triangle_distance2(q, c[0], c[1], c[2])));
    }
    auto s = closest_surface_point(m, q);
    ASSERT_GE(s.face, 0);
    EXPECT_NEAR(s.distance, best, 1e-12);
    EXPECT_NEAR(s.barycentric[0] + s.barycentric[1] + s.barycentric[2], 1.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_GE(s.barycentric[k], -1e-15);
  }
}

TEST(ClosestPoint, NoFacesOrABadQuery) {
  Mesh empty;
  empty.add_vertex(Vec3(1, 2, 3));
  auto s = closest_surface_point(empty, Vec3(0, 0, 0));
  EXPECT_EQ(s.face, -1);
  EXPECT_TRUE(std::isinf(s.distance));
  Mesh m = test::icosphere(1);
  try {
    closest_surface_point(m, Vec3(0, NAN, 0));
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "the query point must be finite");
  }
}
