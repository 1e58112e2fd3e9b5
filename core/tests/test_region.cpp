// Filtering a region (region.h): outside the region and its border every
// method leaves the vertices bit-identical; far inside, the result is the
// whole-mesh run's; the border's weights are continuous; the sidecar file
// round-trips and names its problems.
#include "core/errors.h"
#include "core/methods/methods.h"
#include "core/region/region.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

// A noisy sphere and a region around its +z pole.
struct Case {
  Mesh mesh = test::noisy(test::icosphere(4), 0.3);
  RegionSpec region;
  Case() { region.spheres.push_back({0, 0, 1, 0.5}); }
};

void step_in_region(const MethodInfo& m, Mesh& mesh, const std::vector<float>& w, int steps) {
  MethodSettings s(m);
  auto stepper = m.make(mesh, s, {});
  for (int i = 0; i < steps; ++i) {
    const std::vector<Vec3> before = positions(mesh);
    stepper->step(mesh, {}, i + 1 < steps, 1);
    apply_region(mesh, before, w);
  }
}

}  // namespace

TEST(Region, EveryMethodLeavesTheOutsideBitIdentical) {
  const Case c;
  const std::vector<float> w = region_weights(c.mesh, select_region(c.mesh, c.region, "test"));
  const RegionCounts n = count_region(w);
  ASSERT_GT(n.inside, 20u);
  ASSERT_GT(n.border, 20u);
  ASSERT_GT(n.outside, 1000u);
  for (const MethodInfo& m : methods()) {
    Mesh mesh = c.mesh;
    step_in_region(m, mesh, w, 2);
    std::size_t moved_inside = 0;
    for (auto v : mesh.vertices()) {
      const auto i = static_cast<std::size_t>(v.idx());
      if (w[i] == 0.f) {
        EXPECT_EQ(mesh.point(v), c.mesh.point(v)) << m.name << " moved vertex " << i << " outside the region";
      } else if (w[i] == 1.f) {
        moved_inside += mesh.point(v) != c.mesh.point(v);
      }
    }
    EXPECT_GT(moved_inside, n.inside / 2) << m.name;
  }
}

// Each method's reach per step, in vertex rings at the settings below: how far
// from a vertex one step reads. A vertex whose whole R-ring is inside the
// region gets, over two steps, exactly the whole-mesh run's position. The test
// measures the largest ring distance from the region's edge at which a vertex
// still differs from the whole-mesh run, and holds it to the stated reach.
// Implicit fairing and L0 solve one system over the whole mesh: their reach is
// the mesh, so far inside is never the whole-mesh run.
TEST(Region, FarInsideIsTheWholeMeshRunWithinEachMethodsReach) {
  struct Reach {
    const char* method;
    const char* options;
    int rings;
  };
  const Reach stated[] = {
      {"laplacian", "", 1},  // the 1-ring
      {"taubin", "", 2},     // a lambda and a mu step, each the 1-ring
      {"bilateral", "", 3},  // neighbours within rho = 2 mean edges (2 to 3 rings here)
      {"jones", "", 6},      // faces within 2 sigma_f = 2 mean edges, normals from positions mollified as far
      // A face ring per normal iteration, a vertex ring per vertex iteration: 2 + 2.
      {"normal-bilateral", "normal-iterations=2,vertex-iterations=2", 4},
      {"sun", "normal-iterations=2,vertex-iterations=2", 4},
      // Each normal iteration reads its ring's guidance, from patches a ring further: 2 x 3 + 2.
      {"guided", "normal-iterations=2,vertex-iterations=2", 8},
  };
  Mesh input = test::noisy(test::icosphere(4), 0.3);
  RegionSpec spec;
  spec.spheres.push_back({0, 0, 1, 0.9});
  const std::vector<float> w = region_weights(input, select_region(input, spec, "test"));
  // Ring distance of every vertex from the nearest vertex not fully inside.
  std::vector<int> hops(input.n_vertices(), -1);
  std::vector<int> queue;
  for (auto v : input.vertices())
    if (w[std::size_t(v.idx())] < 1.f) hops[std::size_t(v.idx())] = 0, queue.push_back(v.idx());
  for (std::size_t k = 0; k < queue.size(); ++k)
    for (auto u : input.vv_range(Mesh::VertexHandle(queue[k])))
      if (hops[std::size_t(u.idx())] < 0) hops[std::size_t(u.idx())] = hops[std::size_t(queue[k])] + 1, queue.push_back(u.idx());
  const int deepest = *std::max_element(hops.begin(), hops.end());
  ASSERT_GE(deepest, 9);
  for (const Reach& r : stated) {
    const MethodInfo& m = method(r.method);
    MethodSettings s(m);
    apply_options(s, r.options);
    Mesh part = input, whole = input;
    auto ps = m.make(part, s, {}), ws = m.make(whole, s, {});
    for (int i = 0; i < 2; ++i) {
      const std::vector<Vec3> before = positions(part);
      ps->step(part, {}, i == 0, 1);
      apply_region(part, before, w);
      ws->step(whole, {}, i == 0, 1);
    }
    int measured = 0;
    std::size_t equal = 0;
    for (auto v : part.vertices()) {
      const int h = hops[std::size_t(v.idx())];
      if (h <= 0) continue;
      if (part.point(v) == whole.point(v)) ++equal;
      else measured = std::max(measured, h);
    }
    std::cout << r.method << ": differs up to ring " << measured << " inside the region (stated " << r.rings << ")\n";
    EXPECT_LE(measured, r.rings) << r.method;
    EXPECT_GT(equal, 100u) << r.method;
  }
}

TEST(Region, TheBorderHasNoStep) {
  // Weights of neighbours differ by at most the smoothstep's slope (1.5)
  // times their distance over the border's width.
  const Case c;
  RegionParams p;
  p.border_edges = 3;
  const std::vector<float> w = region_weights(c.mesh, select_region(c.mesh, c.region, "test"), p);
  const double border = 3 * mean_edge_length(c.mesh);
  for (auto e : c.mesh.edges()) {
    const auto a = c.mesh.from_vertex_handle(c.mesh.halfedge_handle(e, 0)),
               b = c.mesh.to_vertex_handle(c.mesh.halfedge_handle(e, 0));
    const double d = (c.mesh.point(a) - c.mesh.point(b)).norm();
    EXPECT_LE(std::fabs(w[static_cast<std::size_t>(a.idx())] - w[static_cast<std::size_t>(b.idx())]),
              1.5 * d / border + 1e-6);
  }
  // Protect is the complement.
  p.protect = true;
  const std::vector<float> q = region_weights(c.mesh, select_region(c.mesh, c.region, "test"), p);
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(q[i], 1.f - w[i], 1e-6f);
}

TEST(Region, SidecarFileRoundTrips) {
  auto dir = test::scratch_dir("region_file");
  Case c;
  RegionSpec r;
  r.vertices = {3, 1, 4, 1, 5};
  r.spheres.push_back({0.1, -2, 3.25, 0.5});
  r.boxes.push_back({-1, -1, -1, 1, 1, 0});
  r.mesh_vertices = c.mesh.n_vertices();
  r.mesh_hash = positions_hash(c.mesh);
  write_region(dir / "r.region", r);
  const RegionSpec b = read_region(dir / "r.region");
  EXPECT_EQ(b.vertices, r.vertices);
  EXPECT_EQ(b.spheres, r.spheres);
  EXPECT_EQ(b.boxes, r.boxes);
  EXPECT_EQ(b.mesh_vertices, r.mesh_vertices);
  EXPECT_EQ(b.mesh_hash, r.mesh_hash);
  EXPECT_NO_THROW(select_region(c.mesh, b, "r.region"));
}

TEST(Region, BadRegionsAreRefusedWithTheReason) {
  auto dir = test::scratch_dir("region_bad");
  auto expect_io = [&](const std::string& text, const std::string& reason) {
    test::write_text(dir / "r.region", text);
    try {
      read_region(dir / "r.region");
      ADD_FAILURE() << "read: " << text;
    } catch (const IoError& e) {
      EXPECT_EQ(e.reason(), reason) << text;
    }
  };
  expect_io("vertices 1 2\n", "line 1: not a region file (the first line must be 'bmd-region 1')");
  expect_io("bmd-region 1\nsphere 0 0 1\n", "line 2: 'sphere' needs 4 numbers, found 3");
  expect_io("bmd-region 1\nsphere 0 0 nan 1\n", "line 2: bad number 'nan'");
  expect_io("bmd-region 1\nsphere 0 0 0 -1\n", "line 2: a sphere's radius must be positive");
  expect_io("bmd-region 1\nvertices 1 -2\n", "line 2: bad vertex index '-2'");
  expect_io("bmd-region 1\nlasso 1 2\n", "line 2: unknown line 'lasso' (expected vertices, sphere, box or mesh)");
  const Mesh m = test::icosphere(1);  // 42 vertices
  auto expect_refused = [&](const RegionSpec& r, const std::string& what) {
    try {
      select_region(m, r, "r.region");
      ADD_FAILURE() << what;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()), what);
    }
  };
  expect_refused(RegionSpec{}, "r.region: the region is empty (no vertices, spheres or boxes)");
  RegionSpec beyond;
  beyond.vertices = {41, 42};
  expect_refused(beyond, "r.region: vertex 42 is beyond the mesh (42 vertices)");
  RegionSpec other;
  other.vertices = {1};
  other.mesh_vertices = 43;
  expect_refused(other, "r.region: the region is of a mesh of 43 vertices, this one has 42");
  other.mesh_vertices = 42;
  other.mesh_hash = positions_hash(m) ^ 1;
  expect_refused(other, "r.region: the region is of another mesh (its positions hash differs): pick it again");
  RegionSpec far;
  far.spheres.push_back({10, 10, 10, 1});
  expect_refused(far, "r.region: the region holds no vertex of the mesh's surface");
}
