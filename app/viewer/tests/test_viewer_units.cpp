// Unit tests of the viewer's GL-free pieces: camera, picking, colour map,
// render arrays, JSON dump. No window needed (label viewer).
#include "camera.h"
#include "colormap.h"
#include "history_codec.h"
#include "picking.h"
#include "render_arrays.h"
#include "state_dump.h"

#include "core/curvature.h"
#include "core/topology.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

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

std::shared_ptr<const bmd::MeshTopology> topology_of(const bmd::Mesh& m) {
  return std::make_shared<const bmd::MeshTopology>(bmd::build_topology(m));
}

// The reference written independently of picking.cpp: every face's corners
// from OpenMesh's face-vertex circulator, Möller-Trumbore in double, the
// nearest hit (ties: the smaller face index).
std::optional<Hit> brute_force(const bmd::Mesh& m, const Ray& ray) {
  std::optional<Hit> best;
  for (auto f : m.faces()) {
    Hit h;
    glm::dvec3 p[3];
    int k = 0;
    for (auto v : m.fv_range(f)) h.corners[std::size_t(k)] = v.idx(), p[k++] = to_glm(m.point(v));
    double t, u, w;
    if (!intersect_triangle(ray, p[0], p[1], p[2], t, u, w)) continue;
    if (best && !(t < best->t)) continue;
    h.face = f.idx();
    h.t = t;
    h.bary = {1 - u - w, u, w};
    h.point = p[0] * h.bary.x + p[1] * h.bary.y + p[2] * h.bary.z;
    best = h;
  }
  return best;
}

// Two wavy sheets over [0,1]^2, n x n quads each, the upper one 0.05 above:
// rays from above must stop at the upper sheet, rays from below at the lower.
bmd::Mesh wavy_sheets(int n, double phase) {
  bmd::Mesh m;
  for (int layer = 0; layer < 2; ++layer) {
    std::vector<bmd::Mesh::VertexHandle> v;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double x = double(i) / n, y = double(j) / n;
        v.push_back(m.add_vertex({x, y, 0.05 * layer + 0.03 * std::sin(7 * x + phase) * std::cos(5 * y)}));
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        auto at = [&](int a, int b) { return v[std::size_t(b * (n + 1) + a)]; };
        m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
        m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
      }
  }
  return m;
}

// Random rays through the sheets' box from above, below and the sides.
std::vector<Ray> random_rays(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 1.2), w(-1, 1);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    glm::dvec3 target(u(rng), u(rng), 0.05 * u(rng));
    glm::dvec3 dir = glm::normalize(glm::dvec3(0.6 * w(rng), 0.6 * w(rng), w(rng) < 0 ? -1 : 1));
    rays.push_back({target - 3.0 * dir, dir});
  }
  return rays;
}

// The BVH's answer must be the brute force's: same face, corners, t,
// barycentrics and point (and pick_brute_force's too).
int expect_same_as_brute_force(PickScene& scene, const bmd::Mesh& m,
                               const std::shared_ptr<const bmd::MeshTopology>& topo, const PickKey& key,
                               const std::vector<Ray>& rays) {
  int hits = 0;
  for (const Ray& r : rays) {
    auto want = brute_force(m, r);
    auto plain = pick_brute_force(m, *topo, r);
    auto got = scene.pick(m, topo, key, r);
    EXPECT_EQ(want.has_value(), got.has_value());
    EXPECT_EQ(want.has_value(), plain.has_value());
    if (!want || !got || !plain) continue;
    ++hits;
    for (const Hit* h : {&*got, &*plain}) {
      EXPECT_EQ(h->face, want->face);
      EXPECT_EQ(h->corners, want->corners);
      EXPECT_EQ(h->t, want->t);
      EXPECT_EQ(h->bary, want->bary);
      EXPECT_EQ(h->point, want->point);
    }
  }
  return hits;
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
  const auto topo = topology_of(m);
  Ray r{{0.8, 0.3, 5}, {0, 0, -1}};
  auto hit = pick_brute_force(m, *topo, r);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->face, 0);
  EXPECT_NEAR(hit->t, 5.0, 1e-12);
  EXPECT_NEAR(hit->point.x, 0.8, 1e-12);
  EXPECT_NEAR(hit->point.y, 0.3, 1e-12);
  EXPECT_NEAR(hit->bary.x + hit->bary.y + hit->bary.z, 1.0, 1e-12);
  Ray miss{{1.5, 0.5, 5}, {0, 0, -1}};
  EXPECT_FALSE(pick_brute_force(m, *topo, miss));
  Ray behind{{0.5, 0.5, -1}, {0, 0, -1}};
  EXPECT_FALSE(pick_brute_force(m, *topo, behind));
}

TEST(Picking, EmbreeAgreesWithBruteForceAndFollowsSteps) {
  bmd::Mesh m = wavy_sheets(40, 0);
  const auto topo = topology_of(m);
  const auto rays = random_rays(2000, 7);
  PickScene scene;
  PickKey key{topo->id, 100};
  const int hits = expect_same_as_brute_force(scene, m, topo, key, rays);
  EXPECT_GT(hits, 1000);  // most rays cross the sheets; the rest miss beside them
  EXPECT_LT(hits, 2000);
  EXPECT_FALSE(scene.last_update_positions_only());

  // A "step": every vertex moves; a new positions key rebuilds from the new positions.
  const bmd::Mesh moved = wavy_sheets(40, 1.3);
  for (auto v : m.vertices()) m.set_point(v, moved.point(v));
  key.positions = 101;
  EXPECT_FALSE(scene.ready(key));
  EXPECT_GT(expect_same_as_brute_force(scene, m, topo, key, rays), 1000);
  EXPECT_TRUE(scene.last_update_positions_only());
  EXPECT_TRUE(scene.ready(key));

  // Rays from above stop at the upper sheet (z >= 0.02), from below at the lower.
  Ray down{{0.5, 0.5, 2}, {0, 0, -1}}, up{{0.5, 0.5, -2}, {0, 0, 1}};
  auto top = scene.pick(m, topo, key, down), bottom = scene.pick(m, topo, key, up);
  ASSERT_TRUE(top && bottom);
  EXPECT_GT(top->point.z, 0.02);
  EXPECT_LT(bottom->point.z, 0.03);
  EXPECT_GE(top->face, int(m.n_faces() / 2));  // the upper sheet's faces come second
  EXPECT_LT(bottom->face, int(m.n_faces() / 2));
}

// Rays aimed exactly at the sheets' vertices and edge midpoints (where two
// or six faces tie), from far away, on a mesh far from the origin: the
// float boxes and the float ray must still give the brute force's answer.
TEST(Picking, ExactThroughEdgesAndVerticesFarAway) {
  for (const double offset : {0.0, 1e4}) {
    bmd::Mesh m = wavy_sheets(24, 0.4);
    for (auto v : m.vertices()) m.set_point(v, m.point(v) + bmd::Vec3(offset, -0.3 * offset, 0.05 * offset));
    const auto topo = topology_of(m);
    std::vector<Ray> rays;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> w(-1, 1);
    for (std::size_t f = 0; f < m.n_faces(); f += 3) {
      const auto h = m.halfedge_handle(bmd::Mesh::FaceHandle(int(f)));
      const glm::dvec3 a = to_glm(m.point(m.from_vertex_handle(h))), b = to_glm(m.point(m.to_vertex_handle(h)));
      for (const glm::dvec3& target : {a, 0.5 * (a + b)}) {
        const glm::dvec3 dir = glm::normalize(glm::dvec3(0.5 * w(rng), 0.5 * w(rng), w(rng) < 0 ? -1 : 1));
        const double far = f % 2 ? 3.0 : 2000.0;  // near, and a camera zoomed far out
        rays.push_back({target - far * dir, dir});
      }
    }
    PickScene scene;
    const PickKey key{topo->id, 5};
    EXPECT_GT(expect_same_as_brute_force(scene, m, topo, key, rays), int(rays.size() * 9 / 10)) << offset;
  }
}

TEST(Picking, ReleaseFreesTheScene) {
  const bmd::Mesh m = wavy_sheets(150, 0);  // big enough for the BVH to outweigh Embree's fixed objects
  const auto topo = topology_of(m);
  const auto rays = random_rays(300, 3);
  PickScene scene;
  const PickKey key{topo->id, 7};
  for (const Ray& r : rays) {
    auto want = pick_brute_force(m, *topo, r);
    auto got = scene.pick(m, topo, key, r);
    ASSERT_EQ(want.has_value(), got.has_value());
    if (want) {
      EXPECT_EQ(got->face, want->face);
    }
  }
  EXPECT_TRUE(scene.holds(key));
  EXPECT_FALSE(scene.holds({topo->id, 8}));
  const std::size_t held = scene.bytes();
  EXPECT_GT(held, 0u);
  EXPECT_TRUE(scene.release_if_idle());
  EXPECT_FALSE(scene.holds(key));
  EXPECT_LT(scene.bytes(), held / 4);  // the BVH, the float positions and the cluster order are gone
  EXPECT_TRUE(scene.pick(m, topo, key, rays[0]).has_value() == pick_brute_force(m, *topo, rays[0]).has_value());
}

TEST(Picking, SharesTheRenderPositionsWhenTheyAreTheMeshs) {
  const bmd::Mesh m = wavy_sheets(150, 0);
  const auto topo = topology_of(m);
  const auto rays = random_rays(200, 4);
  VertexArrays arrays;
  compute_arrays(m, arrays, false, topo.get());
  auto positions = std::make_shared<const std::vector<float>>(arrays.positions);
  PickScene copied, shared, wrong;
  const PickKey key{topo->id, 9};
  EXPECT_GT(expect_same_as_brute_force(copied, m, topo, key, rays), 50);  // rays that hit, else this proves little
  // Every ray picks through `scene`, given `pos`, what the copying scene picks.
  auto same_as_copied = [&](PickScene& scene, std::shared_ptr<const std::vector<float>> pos) {
    for (const Ray& r : rays) {
      auto want = copied.pick(m, topo, key, r);
      auto got = scene.pick(m, topo, key, r, pos);
      ASSERT_EQ(want.has_value(), got.has_value());
      if (want) {
        EXPECT_EQ(got->face, want->face);
        EXPECT_EQ(got->t, want->t);
      }
    }
  };
  same_as_copied(shared, positions);
  // Held while the build reads them, and let go once it is done (a pick waits for it).
  shared.update(m, topo, {topo->id, 10}, positions);
  EXPECT_GE(positions.use_count(), 2);
  ASSERT_TRUE(shared.pick(m, topo, {topo->id, 10}, rays[0], positions).has_value() ==
              copied.pick(m, topo, key, rays[0]).has_value());
  EXPECT_EQ(positions.use_count(), 1);
  // Built, no scene keeps float positions: the BVH and the cluster order only.
  const double nv = double(m.n_vertices());
  EXPECT_LT(double(copied.bytes()), 40 * nv);
  // Positions that are not the mesh's (one float off) are not used: copied.
  auto off = std::make_shared<std::vector<float>>(arrays.positions);
  (*off)[3 * 7 + 2] += 0.5f;
  same_as_copied(wrong, off);
  EXPECT_EQ(off.use_count(), 1);
}

TEST(Picking, NewConnectivityRebuilds) {
  bmd::Mesh a = unit_square();
  const auto ta = topology_of(a);
  PickScene scene;
  Ray r{{0.2, 0.7, 5}, {0, 0, -1}};
  auto h = scene.pick(a, ta, {ta->id, 0}, r);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->face, 1);
  bmd::Mesh b = wavy_sheets(3, 0);
  const auto tb = topology_of(b);
  auto g = scene.pick(b, tb, {tb->id, 0}, r);
  EXPECT_FALSE(scene.last_update_positions_only());
  auto want = brute_force(b, r);
  ASSERT_TRUE(g && want);
  EXPECT_EQ(g->face, want->face);
  EXPECT_EQ(g->t, want->t);
}

TEST(RenderArrays, DrawIndicesKeepEveryFaceAndSimplifyTheProxy) {
  bmd::Mesh m = wavy_sheets(40, 0);
  const bmd::MeshTopology topo = bmd::build_topology(m);
  VertexArrays arr;
  compute_arrays(m, arr, false, &topo);
  const DrawIndices d = draw_indices(topo, arr.positions, 1000);
  // Every face once, with its corners in their cyclic (facing) order.
  auto canonical = [](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::array<std::uint32_t, 3> t{a, b, c};
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::multiset<std::array<std::uint32_t, 3>> want, got;
  for (const auto& f : topo.faces) want.insert(canonical(std::uint32_t(f[0]), std::uint32_t(f[1]), std::uint32_t(f[2])));
  ASSERT_EQ(d.full.size(), 3 * topo.faces.size());
  for (std::size_t i = 0; i < d.full.size(); i += 3) got.insert(canonical(d.full[i], d.full[i + 1], d.full[i + 2]));
  EXPECT_EQ(got, want);
  // The proxy: at most the target, not degenerate, over the same vertices.
  EXPECT_LE(d.proxy.size(), 3u * 1000);
  EXPECT_GE(d.proxy.size(), 3u * 300);
  EXPECT_EQ(d.proxy.size() % 3, 0u);
  for (std::uint32_t i : d.proxy) EXPECT_LT(i, topo.order.size());
  EXPECT_LT(d.proxy_error, 0.02);
  // No proxy for a mesh already small enough.
  EXPECT_TRUE(draw_indices(topo, arr.positions, topo.faces.size()).proxy.empty());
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

TEST(Colormap, BytesAreTheFloatsRounded) {
  const std::vector<float> values = {-2.f, -0.7f, -0.1f, 0.f, 0.3f, 0.9f, 4.f, NAN};
  for (bool symmetric : {true, false}) {
    std::vector<float> rgb;
    std::vector<std::uint8_t> rgba;
    if (symmetric) {
      colorize_symmetric(values, 1.f, rgb);
      colorize_symmetric(values, 1.f, rgba);
    } else {
      colorize_sequential(values, 1.f, rgb);
      colorize_sequential(values, 1.f, rgba);
    }
    ASSERT_EQ(rgba.size(), 4 * values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(int(rgba[4 * i + std::size_t(k)]), int(std::lround(rgb[3 * i + std::size_t(k)] * 255.f))) << i;
      EXPECT_EQ(rgba[4 * i + 3], 255);
    }
  }
}

TEST(Colormap, AbsPercentile) {
  std::vector<float> v;
  for (int i = -100; i <= 100; ++i) v.push_back(float(i));
  EXPECT_NEAR(abs_percentile(v, 100), 100, 1e-6);
  EXPECT_NEAR(abs_percentile(v, 50), 50, 1.0);
  EXPECT_EQ(abs_percentile({}, 95), 0);
}

TEST(StateDump, AtomicWrite) {
  const std::string text = "{\"a\":1}\n";
  auto path = std::filesystem::temp_directory_path() / "bmd-viewer-dump-test.json";
  std::string err;
  ASSERT_TRUE(write_file_atomically(path, text, err)) << err;
  std::ifstream f(path);
  std::string back((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(back, text);
  std::filesystem::remove(path);
  EXPECT_FALSE(write_file_atomically("/nonexistent-dir/x.json", text, err));
  EXPECT_NE(err.find("/nonexistent-dir/x.json"), std::string::npos) << err;
}

TEST(RenderArrays, PackedNormalsComeBackWithinAFifthOfADegree) {
  // Unit vectors over the sphere, the axes and their negatives included.
  double worst = 0;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 100; ++j) {
      const double phi = 2 * M_PI * i / 200, th = M_PI * j / 100;
      const double n[3] = {std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th)};
      const auto b = unpack_normal(pack_normal(float(n[0]), float(n[1]), float(n[2])));
      const double len = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
      const double c = (n[0] * b[0] + n[1] * b[1] + n[2] * b[2]) / len;
      worst = std::max(worst, std::acos(std::min(c, 1.0)) * 180 / M_PI);
    }
  EXPECT_LT(worst, 0.2);
  EXPECT_GT(worst, 0.01);  // 10 bits: not exact, else the packing did nothing
  const auto z = unpack_normal(pack_normal(0.f, 0.f, 0.f));
  EXPECT_EQ(z[0], 0.f);
  EXPECT_EQ(z[1], 0.f);
  EXPECT_EQ(z[2], 0.f);
  const auto m = unpack_normal(pack_normal(-1.f, 1.f, -1.f));
  EXPECT_EQ(m[0], -1.f);
  EXPECT_EQ(m[1], 1.f);
  EXPECT_EQ(m[2], -1.f);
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
      EXPECT_NEAR(unpack_normal(a.normals[s])[std::size_t(k)], nrm[std::size_t(vi)][k], 1.0 / 1000);
    }
    EXPECT_EQ(a.curvature[s], mesh_curv[std::size_t(vi)]);
  }
}

// The history's packing is lossless for every bit pattern, and refuses
// mismatched sizes.
TEST(HistoryCodec, RoundTripsEveryBitPattern) {
  std::vector<double> base{1.0, -0.0, 3.25, std::numeric_limits<double>::infinity(), 1e-310, 7.0};
  std::vector<double> values{1.0000001, 0.0, std::numeric_limits<double>::quiet_NaN(), -2.5, 1e-300, 7.0};
  const PackedArray p = pack_doubles(values, base);
  EXPECT_EQ(p.words, values.size());
  std::vector<double> out(values.size());
  unpack_doubles(p, base, out);
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(out[i]), std::bit_cast<std::uint64_t>(values[i])) << i;
  unpack_doubles(p, base, base);  // in place over the base
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(base[i]), std::bit_cast<std::uint64_t>(values[i])) << i;

  std::vector<float> f{0.5f, -1e-40f, 3.0f};
  const PackedArray pf = pack_floats(f);
  std::vector<float> fo(3);
  unpack_floats(pf, fo);
  for (std::size_t i = 0; i < f.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint32_t>(fo[i]), std::bit_cast<std::uint32_t>(f[i]));

  // Equal states pack to almost nothing: the delta is all zero bytes.
  std::vector<double> big(30000, 0.123456789);
  EXPECT_LT(pack_doubles(big, big).size_bytes(), big.size() * sizeof(double) / 100);

  std::vector<double> short_base{1.0};
  try {
    pack_doubles(values, short_base);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "pack_words: base of another length");
  }
  std::vector<double> wrong(2);
  EXPECT_THROW(unpack_doubles(p, {}, wrong), std::invalid_argument);
  // One stream per byte plane; their lengths must add up to the bytes.
  ASSERT_EQ(p.plane_bytes.size(), 8u);
  PackedArray cut = p;
  cut.plane_bytes[3] += 1;
  try {
    unpack_doubles(cut, base, out);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "unpack_words: corrupt history entry");
  }
}
