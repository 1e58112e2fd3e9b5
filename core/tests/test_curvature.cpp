#include "core/curvature.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace bmd;

TEST(Curvature, SphereIsOneOverRadius) {
  for (double r : {0.5, 1.0, 3.0}) {
    Mesh m = test::icosphere(4, r);
    auto h = mean_curvature(m);
    ASSERT_EQ(h.size(), m.n_vertices());
    double mean = 0;
    for (float x : h) {
      EXPECT_NEAR(x, 1.0 / r, 0.02 / r);
      mean += x;
    }
    EXPECT_NEAR(mean / h.size(), 1.0 / r, 0.005 / r);
  }
}

TEST(Curvature, PlaneIsZeroIncludingBoundary) {
  auto h = mean_curvature(test::plane(6));
  for (float x : h) EXPECT_NEAR(x, 0.0f, 1e-9f);
}

TEST(Curvature, CylinderIsHalfOverRadiusAndBoundaryTakesNeighbours) {
  // H = 1/(2r) on a cylinder; the boundary rows copy their interior neighbours
  // instead of reporting the boundary curve's curvature.
  Mesh m = test::open_cylinder(64, 8, 2.0, 4.0);
  auto h = mean_curvature(m);
  for (auto v : m.vertices()) EXPECT_NEAR(h[v.idx()], 0.25, 0.01) << "vertex " << v.idx();
}

TEST(Curvature, InsideOutSphereIsNegative) {
  Mesh m = test::icosphere(3);
  Mesh flipped;
  for (auto v : m.vertices()) flipped.add_vertex(m.point(v));
  for (auto f : m.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : m.fv_range(f)) c.push_back(v);
    flipped.add_face(c[0], c[2], c[1]);
  }
  auto h = mean_curvature(flipped);
  EXPECT_LT(*std::max_element(h.begin(), h.end()), -0.9f);
}

TEST(Curvature, IsolatedVertexIsZero) {
  Mesh m = test::icosphere(2);
  m.add_vertex(Vec3(5, 5, 5));
  auto h = mean_curvature(m);
  EXPECT_EQ(h.back(), 0.0f);
}

TEST(Curvature, ThreadsAndTopologyOverloadAgree) {
  Mesh m = test::open_cylinder(64, 8, 2.0, 4.0);
  for (auto v : m.vertices()) m.set_point(v, m.point(v) * (1.0 + 0.01 * std::sin(v.idx() * 0.7)));
  auto topo = build_topology(m);
  auto a = mean_curvature(m, topo, 1), b = mean_curvature(m, topo, 2), c = mean_curvature(m);
  ASSERT_EQ(a.size(), m.n_vertices());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}
