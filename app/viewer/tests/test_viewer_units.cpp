// Unit tests of the viewer's GL-free pieces: camera, picking, colour map,
// render arrays, JSON dump. No window needed (label viewer).
#include "camera.h"
#include "colormap.h"
#include "picking.h"
#include "render_arrays.h"
#include "state_dump.h"

#include "core/curvature.h"
#include "core/topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

using namespace bmd::viewer;

namespace {

bmd::Mesh unit_square() {
  // Two triangles in z = 0 covering [0,1]^2.
  bmd::Mesh m;
  auto a = m.add_vertex({0, 0, 0}), b = m.add_vertex({1, 0, 0}), c = m.add_vertex({1, 1, 0}),
       d = m.add_vertex({0, 1, 0});
  m.add_face(a, b, c);
  m.add_face(a, c, d);
  return m;
}

std::vector<std::uint32_t> tris_of(const bmd::Mesh& m) {
  std::vector<std::uint32_t> t;
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) t.push_back(std::uint32_t(v.idx()));
  return t;
}

}  // namespace

TEST(Camera, RayThroughProjectionHitsThePoint) {
  Camera cam;
  cam.rotation = glm::angleAxis(0.7, glm::normalize(glm::dvec3(0.3, 1, 0.2)));
  cam.fit({1, 2, 3}, 2.0, 1.5f);
  Rect vp{100, 50, 600, 400};
  glm::dvec3 p(1.4, 2.3, 2.2);
  glm::vec2 px = cam.project(p, vp);
  Ray r = cam.ray(px, vp);
  glm::dvec3 to_p = glm::normalize(p - r.origin);
  EXPECT_NEAR(glm::dot(to_p, r.dir), 1.0, 1e-9);
}

TEST(Camera, ZoomKeepsTheAnchorOnScreen) {
  Camera cam;
  cam.fit({0, 0, 0}, 1.0, 1.0f);
  Rect vp{0, 0, 500, 500};
  glm::dvec3 anchor(0.3, -0.2, 0.1);
  glm::vec2 before = cam.project(anchor, vp);
  cam.zoom_toward(anchor, 0.5);
  glm::vec2 after = cam.project(anchor, vp);
  EXPECT_NEAR(before.x, after.x, 1e-3);
  EXPECT_NEAR(before.y, after.y, 1e-3);
}

TEST(Camera, FitBoxShowsAllCorners) {
  Camera cam;
  cam.rotation = glm::angleAxis(0.5, glm::dvec3(0, 1, 0));
  glm::dvec3 lo(-1, -2, -0.5), hi(3, 1, 0.5);
  Rect vp{0, 0, 800, 400};
  cam.fit_box(lo, hi, vp.aspect());
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    glm::vec2 s = cam.project(p, vp);
    EXPECT_GE(s.x, 0);
    EXPECT_LE(s.x, vp.w);
    EXPECT_GE(s.y, 0);
    EXPECT_LE(s.y, vp.h);
  }
}

TEST(Picking, HitsTheRightFaceWithBarycentrics) {
  bmd::Mesh m = unit_square();
  auto tris = tris_of(m);
  Ray r{{0.8, 0.3, 5}, {0, 0, -1}};
  auto hit = pick(m, tris, r);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->face, 0);
  EXPECT_NEAR(hit->t, 5.0, 1e-12);
  EXPECT_NEAR(hit->point.x, 0.8, 1e-12);
  EXPECT_NEAR(hit->point.y, 0.3, 1e-12);
  EXPECT_NEAR(hit->bary.x + hit->bary.y + hit->bary.z, 1.0, 1e-12);
  Ray miss{{1.5, 0.5, 5}, {0, 0, -1}};
  EXPECT_FALSE(pick(m, tris, miss));
  Ray behind{{0.5, 0.5, -1}, {0, 0, -1}};
  EXPECT_FALSE(pick(m, tris, behind));
}

TEST(Colormap, DivergingEndsAndCentre) {
  float c[3];
  diverging_color(-1, c);
  EXPECT_GT(c[2], c[0] + 0.3f);  // blue
  diverging_color(1, c);
  EXPECT_GT(c[0], c[2] + 0.3f);  // red
  diverging_color(0, c);
  EXPECT_NEAR(c[0], c[2], 1e-6);  // neutral
  diverging_color(5, c);          // clamped
  float e[3];
  diverging_color(1, e);
  EXPECT_FLOAT_EQ(c[0], e[0]);
}

TEST(Colormap, AbsPercentile) {
  std::vector<float> v;
  for (int i = -100; i <= 100; ++i) v.push_back(float(i));
  EXPECT_NEAR(abs_percentile(v, 100), 100, 1e-6);
  EXPECT_NEAR(abs_percentile(v, 50), 50, 1.0);
  EXPECT_EQ(abs_percentile({}, 95), 0);
}

TEST(StateDump, JsonAndAtomicWrite) {
  JsonWriter j;
  j.key("a").value(1).key("s").value("q\"x").key("p").value(std::optional<glm::dvec3>{});
  j.key("o").begin_object().key("x").value(0.5).end_object();
  EXPECT_EQ(j.str(), "{\"a\": 1, \"s\": \"q\\\"x\", \"p\": null, \"o\": {\"x\": 0.5}}\n");
  auto path = std::filesystem::temp_directory_path() / "bmd-viewer-dump-test.json";
  std::string err;
  ASSERT_TRUE(write_file_atomically(path, j.str(), err)) << err;
  std::ifstream f(path);
  std::string text((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(text, j.str());
  std::filesystem::remove(path);
}

TEST(RenderArrays, AreInSlotOrder) {
  // A 6x6 grid, bent so that curvature and normals vary per vertex.
  bmd::Mesh m;
  const int n = 6;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.add_vertex({double(i), double(j), 0.1 * i * i + 0.05 * j});
  auto v = [&](int i, int j) { return bmd::Mesh::VertexHandle(j * n + i); };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      m.add_face(v(i, j), v(i + 1, j), v(i + 1, j + 1));
      m.add_face(v(i, j), v(i + 1, j + 1), v(i, j + 1));
    }
  const bmd::MeshTopology topo = bmd::build_topology(m);
  VertexArrays a;
  compute_arrays(m, a, true, &topo);
  ASSERT_EQ(a.positions.size(), 3u * n * n);
  ASSERT_FALSE(std::is_sorted(topo.order.begin(), topo.order.end()));  // else this proves nothing
  const std::vector<int> slot = slots_of_vertices(topo);
  std::vector<float> mesh_curv = bmd::mean_curvature(m, topo);
  std::vector<bmd::Vec3> nrm = bmd::area_weighted_vertex_normals(m);
  for (int vi = 0; vi < n * n; ++vi) {
    const std::size_t s = std::size_t(slot[std::size_t(vi)]);
    EXPECT_EQ(topo.order[s], vi);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.positions[3 * s + k], float(m.point(bmd::Mesh::VertexHandle(vi))[k]));
      EXPECT_NEAR(a.normals[3 * s + k], nrm[std::size_t(vi)][k], 1e-6);
    }
    EXPECT_EQ(a.curvature[s], mesh_curv[std::size_t(vi)]);
  }
}
