// Filtering a region (region.h): outside the region and its border every
// method leaves the vertices bit-identical; far inside, the result is the
// whole-mesh run's; the border's weights are continuous; the sidecar file
// round-trips and names its problems.
#include "core/errors.h"
#include "core/methods/methods.h"
#include "core/region/region.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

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

TEST(Region, FarInsideIsTheWholeMeshRun) {
  // One uniform Laplacian step reads the 1-ring: a vertex whose ring is all
  // inside gets exactly the whole-mesh step's position.
  const Case c;
  const std::vector<float> w = region_weights(c.mesh, select_region(c.mesh, c.region, "test"));
  Mesh whole = c.mesh, part = c.mesh;
  const MethodInfo& lap = method("laplacian");
  step_in_region(lap, part, w, 1);
  MethodSettings s(lap);
  lap.make(whole, s, {})->step(whole, {}, false, 1);
  std::size_t checked = 0;
  for (auto v : part.vertices()) {
    bool ring_inside = w[static_cast<std::size_t>(v.idx())] == 1.f;
    for (auto u : part.vv_range(v)) ring_inside = ring_inside && w[static_cast<std::size_t>(u.idx())] == 1.f;
    if (!ring_inside) continue;
    EXPECT_EQ(part.point(v), whole.point(v)) << v.idx();
    ++checked;
  }
  EXPECT_GT(checked, 10u);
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
