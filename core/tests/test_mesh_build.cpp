// The direct mesh build against the face-by-face one (add_face in order):
// wherever the direct build accepts a soup, every link must be the one
// add_face leaves; wherever add_face refuses a face, the direct build must
// decline (and build_mesh then takes the face-by-face path). builds_directly
// (the verdict without a mesh) must say the same every time.
#include "core/io/io.h"
#include "core/io/mesh_build.h"
#include "core/io/readers.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>
#include <string>

using namespace bmd;

namespace {

void expect_same(const Mesh& a, const Mesh& b, const std::string& what) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices()) << what;
  ASSERT_EQ(a.n_edges(), b.n_edges()) << what;
  ASSERT_EQ(a.n_faces(), b.n_faces()) << what;
  std::size_t bad = 0;
  for (auto v : a.all_vertices()) {
    const Mesh::VertexHandle w(v.idx());
    bad += a.point(v) != b.point(w) || a.halfedge_handle(v) != b.halfedge_handle(w);
  }
  for (auto h : a.all_halfedges()) {
    const Mesh::HalfedgeHandle g(h.idx());
    bad += a.to_vertex_handle(h) != b.to_vertex_handle(g) || a.face_handle(h) != b.face_handle(g) ||
           a.next_halfedge_handle(h) != b.next_halfedge_handle(g) ||
           a.prev_halfedge_handle(h) != b.prev_halfedge_handle(g);
  }
  for (auto f : a.all_faces()) bad += a.halfedge_handle(f) != b.halfedge_handle(Mesh::FaceHandle(f.idx()));
  EXPECT_EQ(bad, 0u) << what;
}

// Builds both ways; true if the direct build accepted the soup.
bool compare(const io::Soup& s, const std::string& what) {
  LoadReport rep;
  LoadOptions lo;
  io::Progress progress(lo);
  Mesh slow;
  io::build_face_by_face(s, slow, rep, progress);
  Mesh fast;
  io::Soup moved = s;
  const bool accepted = io::build_connectivity_direct(moved, fast, progress);
  // The positions move into the mesh (expect_same compares them below), or
  // stay in the soup for the face-by-face build.
  if (accepted) EXPECT_TRUE(moved.vertices.empty()) << what;
  else EXPECT_EQ(moved.vertices, s.vertices) << what;
  // The verdict without the mesh, over vertex ranges of every size: the
  // same, and (accepted) each edge at its first use, in the mesh's order.
  // (Each range scans every face: ranges of a few corners on small soups only.)
  std::vector<int> parts = {static_cast<int>(std::max<std::size_t>(1, 3 * s.triangles.size() / 5)), 1 << 23};
  if (s.triangles.size() < 500) parts.insert(parts.end(), {1, 7});
  for (int part : parts) {
    std::vector<char> first;
    EXPECT_EQ(io::builds_directly(s, &first, part), accepted) << what << ", parts of " << part << " corners";
    if (!accepted) continue;
    EXPECT_EQ(first.size(), 3 * s.triangles.size()) << what;
    if (first.size() != 3 * s.triangles.size()) continue;
    std::size_t e = 0, bad = 0;
    for (std::size_t slot = 0; slot < first.size(); ++slot) {
      if (!first[slot]) continue;
      const auto& t = s.triangles[slot / 3];
      const auto h = fast.halfedge_handle(Mesh::EdgeHandle(static_cast<int>(e++)), 0);
      bad += fast.from_vertex_handle(h).idx() != t[slot % 3] || fast.to_vertex_handle(h).idx() != t[(slot % 3 + 1) % 3];
    }
    EXPECT_EQ(e, fast.n_edges()) << what;
    EXPECT_EQ(bad, 0u) << what;
  }
  if (accepted) {
    EXPECT_EQ(rep.faces_on_split_vertices, 0u) << what << ": add_face refused a face the direct build accepted";
    expect_same(fast, slow, what);
  } else {
    EXPECT_GT(rep.faces_on_split_vertices, 0u) << what << ": the direct build declined a soup add_face takes";
  }
  return accepted;
}

io::Soup soup_of_mesh(const Mesh& m) { return io::soup_of(m, "test"); }

// Fixed permutation (own generator: the same on every standard library).
void shuffle_blocks(io::Soup& s, std::size_t block, std::uint64_t seed) {
  auto& t = s.triangles;
  std::uint64_t x = seed;
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return x;
  };
  for (std::size_t b = 0; b < t.size(); b += block) {
    const std::size_t e = std::min(t.size(), b + block);
    for (std::size_t i = e - 1; i > b; --i) std::swap(t[i], t[b + next() % (i - b + 1)]);
  }
}

}  // namespace

TEST(MeshBuild, DirectEqualsFaceByFaceOnFilesInTheirOrder) {
  for (const auto& p : {test::data_path("spot.obj"), test::asset_path("fandisk-noisy.obj"),
                        test::data_path("benchmark/Bunny0.2/Noisy.obj")}) {
    if (!std::filesystem::exists(p)) GTEST_SKIP() << p << " missing";
    EXPECT_TRUE(compare(soup_of_mesh(load_mesh(p)), p.filename().string()));
    // The soup-level load is the soup the mesh is built from.
    LoadReport rep;
    const io::Soup s = io::load_soup(p, rep);
    const io::Soup m = soup_of_mesh(load_mesh(p));
    EXPECT_TRUE(s.vertices == m.vertices && s.triangles == m.triangles) << p;
    EXPECT_EQ(rep.format, "obj");
  }
  EXPECT_TRUE(compare(soup_of_mesh(test::open_cylinder(24, 6)), "cylinder"));
  EXPECT_TRUE(compare(soup_of_mesh(test::plane(12)), "plane"));
}

TEST(MeshBuild, ShuffledFacesLinkAsAddFaceDoes) {
  // Faces out of order make vertices with several gaps: patch relinking and
  // adjust_outgoing_halfedge; add_face takes all of these.
  int accepted = 0;
  const Mesh shapes[] = {test::icosphere(2), test::plane(10), test::open_cylinder(16, 5), test::cube(3)};
  for (std::size_t k = 0; k < std::size(shapes); ++k)
    for (std::size_t block : {4, 16, 64, 100000})
      for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        io::Soup s = soup_of_mesh(shapes[k]);
        shuffle_blocks(s, block, seed * 7919 + k);
        accepted += compare(s, "shape " + std::to_string(k) + " block " + std::to_string(block) + " seed " +
                                   std::to_string(seed));
      }
  EXPECT_EQ(accepted, 96);
  // An extra face on a closed vertex: add_face refuses it (complex vertex).
  io::Soup s = soup_of_mesh(test::icosphere(1));
  s.vertices.push_back({2, 0, 0});
  s.vertices.push_back({2, 1, 0});
  const int n = static_cast<int>(s.vertices.size());
  s.triangles.push_back({0, n - 2, n - 1});
  EXPECT_FALSE(compare(s, "face on a closed vertex"));
}

TEST(MeshBuild, RandomSmallSoups) {
  // Random triangles over few vertices: every kind of refusal, relinks that
  // succeed and relinks that fail, in every order.
  int accepted = 0, declined = 0;
  std::uint64_t x = 88172645463325252ull;
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return x;
  };
  for (int round = 0; round < 4000; ++round) {
    io::Soup s;
    const int nv = 5 + static_cast<int>(next() % 6);
    for (int i = 0; i < nv; ++i) s.vertices.push_back({double(i), double(i * i % 7), double(i % 3)});
    const int nf = 2 + static_cast<int>(next() % 9);
    while (static_cast<int>(s.triangles.size()) < nf) {
      const int a = static_cast<int>(next() % nv), b = static_cast<int>(next() % nv), c = static_cast<int>(next() % nv);
      if (a != b && b != c && a != c) s.triangles.push_back({a, b, c});
    }
    (compare(s, "round " + std::to_string(round)) ? accepted : declined)++;
    if (HasFailure()) break;
  }
  EXPECT_GT(accepted, 500);
  EXPECT_GT(declined, 500);
}

TEST(MeshBuild, NonManifoldSoups) {
  io::Soup s;
  s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}};
  // Bowtie: two fans meeting at vertex 0 only (add_face takes it).
  s.triangles = {{0, 1, 2}, {0, 4, 3}};
  EXPECT_TRUE(compare(s, "bowtie"));
  s.triangles = {{0, 1, 2}, {0, 4, 3}, {0, 2, 4}, {0, 3, 1}};  // the gaps filled later, both orders
  compare(s, "bowtie closed");
  // An edge in the same direction twice, an edge of three faces, a repeated corner.
  s.triangles = {{0, 1, 2}, {0, 1, 5}};
  EXPECT_FALSE(compare(s, "same direction"));
  s.triangles = {{0, 1, 2}, {1, 0, 5}, {1, 0, 6}};
  EXPECT_FALSE(compare(s, "three faces on an edge"));
  s.triangles = {{0, 1, 1}};
  EXPECT_FALSE(compare(s, "repeated corner"));
  // Isolated vertices: no halfedge either way.
  s.triangles = {{0, 1, 2}};
  EXPECT_TRUE(compare(s, "isolated vertices"));
}

TEST(MeshBuild, DirectBuildReportsProgressAndCanBeCancelled) {
  io::Soup s = soup_of_mesh(test::icosphere(3));
  const io::Soup copy = s;  // the build takes the positions
  std::vector<float> seen;
  LoadOptions lo;
  lo.progress = [&](float f) {
    seen.push_back(f);
    return true;
  };
  io::Progress progress(lo);
  Mesh m;
  ASSERT_TRUE(io::build_connectivity_direct(s, m, progress));
  ASSERT_GE(seen.size(), 5u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_GT(seen.front(), 0.8f);
  EXPECT_LT(seen.back(), 1.0f);
  // Stopping in the middle of the build throws, as the face-by-face build does.
  lo.progress = [](float f) { return f < 0.9f; };
  io::Progress stopping(lo);
  Mesh n;
  s = copy;
  EXPECT_THROW(io::build_connectivity_direct(s, n, stopping), Cancelled);
  EXPECT_EQ(s.vertices, copy.vertices);  // a stopped build leaves the soup as it was
}
