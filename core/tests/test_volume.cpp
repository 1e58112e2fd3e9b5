#include "core/volume.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

TEST(Volume, CubeIsExact) {
  auto v = signed_volume(test::cube(3, 1.0));
  EXPECT_NEAR(v.volume, 8.0, 1e-12);
  EXPECT_EQ(v.loops_closed, 0u);
}

TEST(Volume, FlippedOrientationIsNegative) {
  Mesh m = test::cube(1);
  Mesh flipped;
  for (auto v : m.vertices()) flipped.add_vertex(m.point(v));
  for (auto f : m.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : m.fv_range(f)) c.push_back(v);
    flipped.add_face(c[0], c[2], c[1]);
  }
  EXPECT_NEAR(signed_volume(flipped).volume, -8.0, 1e-12);
}

TEST(Volume, IcosphereApproachesBall) {
  double r = 2.0;
  auto v = signed_volume(test::icosphere(5, r));
  EXPECT_NEAR(v.volume, 4.0 / 3.0 * M_PI * r * r * r, 0.002 * 4.0 / 3.0 * M_PI * r * r * r);
}

TEST(Volume, OpenCylinderClosedVirtually) {
  // Boundary loops are closed by fans to their centroids: the volume is that of
  // the inscribed prism, pi r^2 h in the limit.
  Mesh m = test::open_cylinder(64, 4, 1.0, 2.0);
  auto v = signed_volume(m);
  EXPECT_EQ(v.loops_closed, 2u);
  double prism = 64 * 0.5 * std::sin(2 * M_PI / 64) * 2.0;
  EXPECT_NEAR(std::abs(v.volume), prism, 1e-9);
}

TEST(Volume, RestoreVolumeScalesAboutCentroid) {
  Mesh m = test::cube(2);
  scale_about_centroid(m, 0.5);
  EXPECT_NEAR(signed_volume(m).volume, 1.0, 1e-12);
  double f = restore_volume(m, 8.0);
  EXPECT_NEAR(f, 2.0, 1e-12);
  EXPECT_NEAR(signed_volume(m).volume, 8.0, 1e-12);
  EXPECT_NEAR(vertex_centroid(m)[0], 0.0, 1e-12);
}

TEST(Volume, UnreferencedVertexNeverMovesWhenScaling) {
  Mesh m = test::cube(1);
  auto iso = m.add_vertex(Vec3(10, 10, 10));
  scale_about_centroid(m, 0.5);
  EXPECT_EQ(m.point(iso), Vec3(10, 10, 10));
}
