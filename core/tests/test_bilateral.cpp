#include "core/filter/bilateral.h"

#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "core/eval/evaluate.h"
#include "core/noise.h"
#include "core/smoothing/smoothing.h"
#include "core/volume.h"
#include "core/filter/reference.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace bmd;
using test::noisy;
using test::two_sheets;

namespace {

double rms_z(const Mesh& m) {
  double s = 0;
  for (auto v : m.vertices()) s += m.point(v)[2] * m.point(v)[2];
  return std::sqrt(s / m.n_vertices());
}


BilateralParams params_edges(const Mesh& m, double sc, double ss) {
  double e = mean_edge_length(m);
  BilateralParams p;
  p.sigma_c = sc * e;
  p.sigma_s = ss * e;
  return p;
}


}  // namespace

TEST(Bilateral, ConnectedEqualsBallOnAConvexSurface) {
  // With rho below the sphere's thickness every vertex within rho is reachable
  // over edges that stay within rho, so both neighbourhoods agree.
  Mesh a = noisy(test::icosphere(3), 0.1), b = a;
  BilateralParams p = params_edges(a, 1.0, 0.5);
  bilateral_denoise(a, p, 1);
  p.neighbourhood = Neighbourhood::Ball;
  bilateral_denoise(b, p, 1);
  for (auto v : a.vertices()) EXPECT_NEAR((a.point(v) - b.point(v)).norm(), 0.0, 1e-12);
}

TEST(Bilateral, NoisyPlaneGetsFlatter) {
  Mesh m = noisy(test::plane(40, 40.0), 0.3);
  double before = rms_z(m);
  auto s = bilateral_denoise(m, params_edges(m, 1.5, 0.5), 3);
  EXPECT_LT(rms_z(m), 0.4 * before);
  EXPECT_GT(s.mean_neighbours, 6.0);
}

TEST(Bilateral, VertexOrderDoesNotMatter) {
  Mesh a = noisy(test::icosphere(3), 0.2);
  // Same mesh with vertices in a shuffled order.
  std::vector<int> perm(a.n_vertices());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  Mesh b;
  std::vector<Mesh::VertexHandle> vb(a.n_vertices());
  std::vector<int> inv(a.n_vertices());
  for (std::size_t i = 0; i < perm.size(); ++i) inv[perm[i]] = static_cast<int>(i);
  for (std::size_t i = 0; i < perm.size(); ++i) vb[i] = b.add_vertex(a.point(a.vertex_handle(perm[i])));
  for (auto f : a.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : a.fv_range(f)) c.push_back(vb[inv[v.idx()]]);
    b.add_face(c);
  }
  BilateralParams p = params_edges(a, 1.0, 0.4);
  bilateral_denoise(a, p, 2);
  bilateral_denoise(b, p, 2);
  for (std::size_t i = 0; i < perm.size(); ++i)
    EXPECT_NEAR((b.point(b.vertex_handle(i)) - a.point(a.vertex_handle(perm[i]))).norm(), 0.0, 1e-12);
}

TEST(Bilateral, VolumePreservedWithinAThousandthOnClosedMesh) {
  Mesh m = noisy(test::icosphere(4), 0.3);
  const double v0 = signed_volume(m).volume;
  BilateralParams p = params_edges(m, 1.0, 0.5);
  p.preserve_volume = true;
  auto s = bilateral_denoise(m, p, 5);
  EXPECT_NEAR(signed_volume(m).volume, v0, 1e-3 * v0);
  EXPECT_LT(s.volume_scale, 1.01);
  EXPECT_GT(s.volume_scale, 1.0);  // smoothing shrinks, so the restore scales up
  EXPECT_FALSE(s.volume_closed_virtually);
  // Without preservation the same run shrinks measurably.
  Mesh m2 = noisy(test::icosphere(4), 0.3);
  p.preserve_volume = false;
  bilateral_denoise(m2, p, 5);
  EXPECT_LT(signed_volume(m2).volume, (1 - 2e-3) * v0);
}

TEST(Bilateral, SharpCubeEdgesStaySharperThanLaplacian) {
  // The paper's setting: sigma_s from the offsets around a point in the middle
  // of a face (vertex nearest (0, 0, 1)), sigma_c one mean edge.
  Mesh clean = test::cube(12);
  Mesh a = noisy(clean, 0.1, 11), b = a;
  int centre = 0;
  for (auto v : clean.vertices())
    if ((clean.point(v) - Vec3(0, 0, 1)).norm() < 1e-9) centre = v.idx();
  const double edge = mean_edge_length(a);
  auto e = estimate_parameters(a, centre, edge);
  BilateralParams p;
  p.sigma_c = edge;
  p.sigma_s = e.sigma_s;
  bilateral_denoise(a, p, 3);
  laplacian_denoise(b, {0.5}, 3);  // the umbrella baseline
  // Error of the vertices on the cube's 12 edges (two coordinates at +-1).
  auto edge_error = [&](const Mesh& m) {
    double s = 0;
    int n = 0;
    for (auto v : clean.vertices()) {
      const Vec3& c = clean.point(v);
      int on = (std::abs(std::abs(c[0]) - 1) < 1e-12) + (std::abs(std::abs(c[1]) - 1) < 1e-12) +
               (std::abs(std::abs(c[2]) - 1) < 1e-12);
      if (on < 2) continue;
      s += (m.point(v) - c).norm();
      ++n;
    }
    return s / n;
  };
  EXPECT_LT(edge_error(a), 0.5 * edge_error(b));
  EXPECT_LT(Evaluator(clean).evaluate(a).theta_deg, Evaluator(clean).evaluate(b).theta_deg);
}

TEST(Bilateral, OpenMeshIsSafeAndBoundaryStays) {
  Mesh m = noisy(test::open_cylinder(48, 12, 1.0, 2.0), 0.2);
  BilateralParams p = params_edges(m, 1.0, 0.4);
  p.preserve_volume = true;
  auto s = bilateral_denoise(m, p, 3);
  EXPECT_TRUE(s.volume_closed_virtually);
  for (auto v : m.vertices()) {
    ASSERT_TRUE(std::isfinite(m.point(v)[0]) && std::isfinite(m.point(v)[1]) && std::isfinite(m.point(v)[2]));
    double r = std::hypot(m.point(v)[0], m.point(v)[1]);
    EXPECT_NEAR(r, 1.0, 0.1) << "vertex " << v.idx();
  }
}

TEST(Bilateral, IsolatedAndDegenerateVerticesStayPut) {
  Mesh m = noisy(test::plane(8, 8.0), 0.2);
  auto iso = m.add_vertex(Vec3(4, 4, 0.5));  // near the surface: still never a neighbour, never moved
  // A zero-area triangle far away: its corners have no normal.
  auto a = m.add_vertex(Vec3(20, 0, 0)), b = m.add_vertex(Vec3(21, 0, 0)), c = m.add_vertex(Vec3(22, 0, 0));
  m.add_face(a, b, c);
  Mesh ref = m;
  for (auto mode : {Neighbourhood::Connected, Neighbourhood::Ball}) {
    BilateralParams p = params_edges(m, 1.5, 0.5);
    p.neighbourhood = mode;
    auto s = bilateral_denoise(m, p, 1);
    EXPECT_EQ(m.point(iso), ref.point(iso));
    EXPECT_EQ(m.point(a), ref.point(a));
    EXPECT_EQ(m.point(c), ref.point(c));
    EXPECT_EQ(s.vertices_fixed, 4u);
  }
}

TEST(Bilateral, ZeroNormaliserLeavesVertexAndNoNaN) {
  // sigma_s so small that every weight underflows to 0.
  Mesh m = noisy(test::icosphere(2), 0.3);
  BilateralParams p = params_edges(m, 1.0, 1e-200);
  Mesh ref = m;
  auto s = bilateral_denoise(m, p, 1);
  EXPECT_EQ(s.vertices_fixed, m.n_vertices());  // every normaliser is 0 (or not finite)
  EXPECT_EQ(positions_hash(m), positions_hash(ref));
  for (auto v : m.vertices()) EXPECT_TRUE(std::isfinite(m.point(v)[0]));
}

TEST(Bilateral, OneAndTwoThreadsGiveIdenticalBytes) {
  Mesh base = load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj"));
  struct Case {
    Neighbourhood n;
    bool adaptive;
    int rings;
  };
  for (Case c : {Case{Neighbourhood::Connected, false, 1}, Case{Neighbourhood::Ball, false, 1},
                 Case{Neighbourhood::Connected, true, 2}}) {
    Mesh one = base, two = base;
    BilateralParams p = params_edges(base, 1.0, 0.3);
    p.neighbourhood = c.n;
    p.adaptive = c.adaptive;
    p.normal_rings = c.rings;
    p.preserve_volume = true;
    p.threads = 1;
    bilateral_denoise(one, p, 2);
    p.threads = 2;
    bilateral_denoise(two, p, 2);
    EXPECT_EQ(positions_hash(one), positions_hash(two));
    EXPECT_NE(positions_hash(one), positions_hash(base));
  }
}

TEST(Bilateral, IncludeSelfDampsTheStep) {
  Mesh a = noisy(test::icosphere(3), 0.2), b = a;
  BilateralParams p = params_edges(a, 1.0, 0.4);
  auto sa = bilateral_denoise(a, p, 1);
  p.include_self = true;
  auto sb = bilateral_denoise(b, p, 1);
  EXPECT_LT(sb.mean_displacement, sa.mean_displacement);
  EXPECT_GT(sb.mean_displacement, 0.5 * sa.mean_displacement);
}

TEST(Bilateral, AdaptiveNeedsNoParametersAndSmooths) {
  Mesh m = noisy(test::plane(40, 40.0), 0.3);
  double before = rms_z(m);
  BilateralParams p;
  p.adaptive = true;
  bilateral_denoise(m, p, 3);
  EXPECT_LT(rms_z(m), 0.8 * before);
}

TEST(Bilateral, KRingNormalsOnCurvedSurface) {
  Mesh m = test::icosphere(3);
  for (int k : {1, 2, 3}) {
    for (auto w : {NormalWeighting::Area, NormalWeighting::UnitSum}) {
      auto n = filter_normals(m, k, w, 2);
      for (auto v : m.vertices()) EXPECT_GT(OpenMesh::dot(n[v.idx()], m.point(v).normalized()), 0.999);
    }
  }
}

TEST(Bilateral, FloatAreaNormalsAreTheFiltersNormalsRounded) {
  // On an open mesh too (boundary vertices take the face-list path).
  for (Mesh m : {noisy(test::icosphere(3), 0.2), load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj"))}) {
    const MeshTopology topo = build_topology(m);
    const auto n = filter_normals(m, topo, 1, NormalWeighting::Area, 1);
    std::vector<float> f(3 * m.n_vertices(), -7.f);
    area_normals_float(m, topo, f, 2);
    for (std::size_t i = 0; i < n.size(); ++i)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(f[3 * i + k], static_cast<float>(n[i][k])) << "vertex " << i;
    std::vector<float> short_buffer(3 * m.n_vertices() - 1);
    try {
      area_normals_float(m, topo, short_buffer);
      ADD_FAILURE() << "no error";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()), "normals need " + std::to_string(3 * m.n_vertices()) + " floats (got " +
                                           std::to_string(3 * m.n_vertices() - 1) + ")");
    }
  }
}

TEST(Bilateral, BadParametersAreRejectedWithMessages) {
  Mesh m = test::icosphere(1);
  BilateralParams p;
  p.sigma_c = -1;
  p.sigma_s = 1;
  try {
    bilateral_denoise(m, p, 1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "sigma_c must be >= 0 (0 means one mean edge; got -1.000000)");
  }
  p.sigma_c = 1;
  p.normal_rings = 0;
  EXPECT_THROW(bilateral_denoise(m, p, 1), InvalidArgument);
  p.normal_rings = 1;
  EXPECT_THROW(bilateral_denoise(m, p, -1), InvalidArgument);
}

TEST(Bilateral, CancelLeavesMeshUnchanged) {
  Mesh m = noisy(test::icosphere(4), 0.2);
  auto h = positions_hash(m);
  BilateralParams p = params_edges(m, 1.0, 0.4);
  EXPECT_THROW(bilateral_denoise(m, p, 1, [](float) { return false; }), Cancelled);
  EXPECT_EQ(positions_hash(m), h);
}

TEST(Bilateral, FandiskBenchmarkWithThePapersParameters) {
  // Vertex 2220 lies inside a flat face of the fandisk; radius 1.5 mean edges.
  Mesh noisy_mesh = load_mesh(test::data_path("benchmark/Fandisk0.3/Noisy.obj"));
  Mesh clean = load_mesh(test::data_path("benchmark/Fandisk0.3/Original.obj"));
  const double before = Evaluator(clean).evaluate(noisy_mesh).theta_deg;
  EXPECT_NEAR(before, 28.4, 0.5);
  auto e = estimate_parameters(noisy_mesh, 2220, 1.5 * mean_edge_length(noisy_mesh));
  BilateralParams p = e.to_params();
  p.preserve_volume = true;
  const double ev_before = Evaluator(clean).evaluate(noisy_mesh).ev;
  bilateral_denoise(noisy_mesh, p, 3);
  auto after = Evaluator(clean).evaluate(noisy_mesh);
  EXPECT_LT(after.theta_deg, 12.0);
  EXPECT_LT(after.ev, 0.6 * ev_before);
  EXPECT_NEAR(after.volume_ratio, 1.0, 0.01);
}

TEST(Bilateral, ListedStepsMatchTheReference) {
  // Steps 2 and 3 take their neighbourhoods from the workspace's lists; every
  // step must still equal the reference from the current positions (within
  // the order-free sums' rounding, see test_reference.cpp).
  Mesh m = two_sheets();
  BilateralParams p = params_edges(m, 1.0, 0.4);
  BilateralFilter filter(m);
  for (int step = 0; step < 3; ++step) {
    auto expected = detail::reference_step(m, p);
    auto s = filter.step(m, p);
    EXPECT_EQ(s.lists_rebuilt, step == 0);
    EXPECT_GT(s.vertices_listed, m.n_vertices() * 9 / 10) << "step " << step;
    for (auto v : m.vertices())
      ASSERT_NEAR((m.point(v) - expected[v.idx()]).norm(), 0.0, 1e-9 * mean_edge_length(m))
          << "step " << step << " vertex " << v.idx();
  }
  // The ball reaches across the gap, so the two neighbourhoods really differ here.
  Mesh c = two_sheets(), b = c;
  bilateral_denoise(c, p, 1);
  p.neighbourhood = Neighbourhood::Ball;
  bilateral_denoise(b, p, 1);
  double diff = 0;
  for (auto v : c.vertices()) diff = std::max(diff, (c.point(v) - b.point(v)).norm());
  EXPECT_GT(diff, 0.01 * mean_edge_length(c));
}

TEST(Bilateral, FilterGivesTheSameBitsAsAFreshSearch) {
  // Lists are shortcuts only: with or without them, 1 or 2 threads, after a
  // change of radius, the positions are bit-identical.
  Mesh base = load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj"));
  BilateralParams p = params_edges(base, 1.0, 0.3);
  Mesh fresh = base, listed = base, listed1 = base;
  BilateralFilter filter(base), filter1(base);
  for (int step = 0; step < 4; ++step) {
    if (step == 2) p.sigma_c *= 1.3;  // new radius: lists rebuilt
    p.threads = 2;
    bilateral_denoise(fresh, p, 1);
    auto s = filter.step(listed, p);
    p.threads = 1;
    filter1.step(listed1, p);
    EXPECT_EQ(s.lists_rebuilt, step == 0 || step == 2) << "step " << step;
    if (step == 1 || step == 3) {
      EXPECT_GT(s.vertices_listed, s.vertices_moved * 95 / 100) << "step " << step;
    }
    ASSERT_EQ(positions_hash(listed), positions_hash(fresh)) << "step " << step;
    ASSERT_EQ(positions_hash(listed1), positions_hash(fresh)) << "step " << step;
  }
  // Its memory at sigma_c = 1.3 edges (lists, positions, normals, scratch),
  // about 250 bytes per vertex here; the benchmark states it for each case.
  EXPECT_GT(filter.bytes(), base.n_vertices() * 100);
  EXPECT_LT(filter.bytes(), base.n_vertices() * 500);
  // Released between steps, it gives the same bits again.
  filter.release_workspace();
  EXPECT_EQ(filter.bytes(), 0u);
  p.threads = 2;
  bilateral_denoise(fresh, p, 1);
  filter.step(listed, p);
  EXPECT_EQ(positions_hash(listed), positions_hash(fresh));
  EXPECT_GT(filter.bytes(), 0u);
  // A filter belongs to one connectivity.
  Mesh other = noisy(test::icosphere(3), 0.2);
  EXPECT_THROW(filter.step(other, p), InvalidArgument);
}

TEST(Bilateral, DefaultParametersAreRelativeToTheMeanEdge) {
  // BilateralParams{} is valid: sigma_c = 1, sigma_s = 0.35 mean edges,
  // rho = 2 sigma_c, measured before the first step (as `bmd denoise` does).
  Mesh a = noisy(test::icosphere(3), 0.2), b = a, c = a;
  const double edge = mean_edge_length(a);
  const BilateralParams r = resolve_params(BilateralParams{}, a);
  EXPECT_EQ(r.sigma_c, kDefaultSigmaCEdges * edge);
  EXPECT_EQ(r.sigma_s, kDefaultSigmaSEdges * edge);
  EXPECT_EQ(r.rho, 2 * r.sigma_c);
  bilateral_denoise(a);
  bilateral_denoise(b, r, 3);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
  // The filter measures once, so rho stays put as the mesh shrinks.
  BilateralFilter filter(c);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(filter.step(c).lists_rebuilt, i == 0);
  EXPECT_EQ(positions_hash(c), positions_hash(a));
  // Adaptive needs no edge; the others do.
  Mesh points;
  for (int i = 0; i < 3; ++i) points.add_vertex(Vec3(i, 0, 0));
  EXPECT_THROW(bilateral_denoise(points), InvalidMesh);
  BilateralParams adaptive;
  adaptive.adaptive = true;
  EXPECT_NO_THROW(bilateral_denoise(points, adaptive));
}

TEST(Bilateral, PrepareBuildsTheListsTheFirstStepUses) {
  // After prepare the first step reuses the lists (no rebuild), the
  // mesh has not moved, and the step gives the same bits as one without them.
  Mesh m = load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj")), fresh = m, twin = m;
  BilateralParams p = params_edges(m, 1.0, 0.3);
  BilateralFilter ws(m), twin_ws(m);
  const auto before = positions_hash(m);
  ws.prepare(m, p);
  EXPECT_EQ(positions_hash(m), before);
  EXPECT_GT(ws.bytes(), m.n_vertices() * 50);
  auto s = ws.step(m, p);
  EXPECT_FALSE(s.lists_rebuilt);
  EXPECT_GT(s.vertices_listed, s.vertices_moved * 95 / 100);
  bilateral_denoise(fresh, p, 1);
  EXPECT_EQ(positions_hash(m), positions_hash(fresh));
  // Lists already current: nothing to do. Lists rebuilt at the moved positions
  // would miss fewer centres in the next step than the kept ones do; the twin
  // has the same history without the second prepare.
  twin_ws.prepare(twin, p);
  twin_ws.step(twin, p);
  ws.prepare(m, p);
  const auto kept = ws.step(m, p), twin_step = twin_ws.step(twin, p);
  EXPECT_FALSE(kept.lists_rebuilt);
  EXPECT_GT(twin_step.list_misses, 0u);
  EXPECT_EQ(kept.list_misses, twin_step.list_misses);
  // Another radius: rebuilt by the prepare, not by the step.
  p.sigma_c *= 1.5;
  ws.prepare(m, p);
  EXPECT_FALSE(ws.step(m, p).lists_rebuilt);
  // Parameters are checked as for a step.
  p.sigma_s = -1;
  EXPECT_THROW(ws.prepare(m, p), InvalidArgument);
}

TEST(Bilateral, LargeRadiusFallsBackToTheSearch) {
  // Over 253 inner candidates do not fit a list: those vertices are searched
  // every step, with the same result.
  Mesh m = noisy(test::icosphere(3), 0.1), ref = m;
  BilateralParams p = params_edges(m, 6.0, 0.5);
  BilateralFilter filter(m);
  for (int step = 0; step < 2; ++step) {
    auto s = filter.step(m, p);
    bilateral_denoise(ref, p, 1);
    EXPECT_LT(s.vertices_listed, s.vertices_moved / 2);
    EXPECT_GT(s.mean_neighbours, 253.0);
    ASSERT_EQ(positions_hash(m), positions_hash(ref));
  }
}
