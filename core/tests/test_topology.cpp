#include "core/topology.h"

#include "core/errors.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <cmath>
#include <cstdlib>
#include <set>

using namespace bmd;

TEST(Topology, SlotsArePermutationAndAdjacencyMatchesTheMesh) {
  Mesh m = test::open_cylinder(12, 5);
  m.add_vertex(Vec3(9, 9, 9));  // isolated
  const MeshTopology t = build_topology(m);
  ASSERT_EQ(t.n_vertices, m.n_vertices());
  ASSERT_EQ(t.n_faces, m.n_faces());
  std::vector<int> sorted = t.order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], static_cast<int>(i));
  std::vector<int> slot(t.n_vertices);
  for (std::size_t s = 0; s < t.n_vertices; ++s) slot[t.order[s]] = static_cast<int>(s);
  for (auto v : m.vertices()) {
    const int s = slot[v.idx()];
    std::set<int> expect, got;
    for (auto w : m.vv_range(v)) expect.insert(slot[w.idx()]);
    for (int k = t.vv_off[s]; k < t.vv_off[s + 1]; ++k) got.insert(t.vv[k]);
    EXPECT_EQ(got, expect) << "vertex " << v.idx();
    int faces = 0;
    for (auto f : m.vf_range(v)) (void)f, ++faces;
    EXPECT_EQ(t.vf_off[s + 1] - t.vf_off[s], faces);
    EXPECT_EQ(t.isolated[s] != 0, faces == 0);
  }
  for (auto f : m.faces()) {
    std::set<int> expect, got(t.faces[f.idx()].begin(), t.faces[f.idx()].end());
    for (auto v : m.fv_range(f)) expect.insert(slot[v.idx()]);
    EXPECT_EQ(got, expect);
  }
  EXPECT_GT(topology_bytes(t), 0u);
}

TEST(Topology, ABowtieVertexListsBothFansInCirculationOrder) {
  // Two triangles that share one vertex only: that vertex has two boundary
  // fans (counts come from the faces and the boundary halfedges, not from a
  // circulation), and every list follows OpenMesh's circulation.
  Mesh m;
  std::vector<Mesh::VertexHandle> v;
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0)})
    v.push_back(m.add_vertex(p));
  m.add_face(v[0], v[1], v[2]);
  m.add_face(v[0], v[3], v[4]);
  const MeshTopology t = build_topology(m, VertexOrder::Mesh);
  EXPECT_EQ(t.vv_off[1] - t.vv_off[0], 4);
  EXPECT_EQ(t.vf_off[1] - t.vf_off[0], 2);
  for (auto w : m.vertices()) {
    std::vector<int> expect;
    for (auto h : m.voh_range(w)) expect.push_back(m.to_vertex_handle(h).idx());
    const std::vector<int> got(t.vv.begin() + t.vv_off[std::size_t(w.idx())], t.vv.begin() + t.vv_off[std::size_t(w.idx()) + 1]);
    EXPECT_EQ(got, expect) << "vertex " << w.idx();
    EXPECT_TRUE(t.boundary[std::size_t(w.idx())]);
  }
}

TEST(Topology, MeshOrderKeepsIndicesAndFlagsTheBoundary) {
  // The smoothing methods' adjacency: slot = mesh vertex, neighbour and face
  // lists in OpenMesh's circulation order, OpenMesh's boundary flag.
  Mesh m = test::open_cylinder(12, 5);
  m.add_vertex(Vec3(9, 9, 9));  // isolated: OpenMesh calls it a boundary vertex
  const MeshTopology t = build_topology(m, VertexOrder::Mesh);
  for (std::size_t i = 0; i < t.n_vertices; ++i) ASSERT_EQ(t.order[i], static_cast<int>(i));
  int boundary = 0;
  for (auto v : m.vertices()) {
    const auto s = static_cast<std::size_t>(v.idx());
    std::vector<int> vv, vf;
    for (auto w : m.vv_range(v)) vv.push_back(w.idx());
    for (auto f : m.vf_range(v)) vf.push_back(f.idx());
    EXPECT_EQ(std::vector<int>(t.vv.begin() + t.vv_off[s], t.vv.begin() + t.vv_off[s + 1]), vv);
    EXPECT_EQ(std::vector<int>(t.vf.begin() + t.vf_off[s], t.vf.begin() + t.vf_off[s + 1]), vf);
    EXPECT_EQ(t.boundary[s] != 0, m.is_boundary(v));
    boundary += t.boundary[s];
  }
  EXPECT_EQ(boundary, 2 * 12 + 1);  // the cylinder's two rims and the isolated vertex
  // Corners start at the from-vertex of the face's halfedge.
  for (auto f : m.faces()) {
    auto h = m.halfedge_handle(f);
    for (int k = 0; k < 3; ++k, h = m.next_halfedge_handle(h))
      EXPECT_EQ(t.faces[std::size_t(f.idx())][k], m.from_vertex_handle(h).idx());
  }
}

TEST(Topology, CheckConnectivityNamesWhoWasBuiltForAnotherMesh) {
  const Mesh a = test::open_cylinder(12, 5), b = test::open_cylinder(12, 6);
  const MeshTopology t = build_topology(a);
  EXPECT_NO_THROW(check_connectivity(a, t, "Filter"));
  try {
    check_connectivity(b, t, "Filter");
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "Filter was built for another mesh (" + std::to_string(a.n_vertices()) +
                                         " vertices, " + std::to_string(a.n_faces()) + " faces)");
  }
}

TEST(Topology, MortonOrderRestoresLocalityOfAShuffledMesh) {
  // A 64x64 grid whose vertices are stored in random order: in file order,
  // neighbours are ~n/3 apart; in slot order they must be close again.
  Mesh grid = test::plane(64, 64.0);
  std::vector<int> perm(grid.n_vertices());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  std::vector<int> where(perm.size());
  Mesh m;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    m.add_vertex(grid.point(grid.vertex_handle(perm[i])));
    where[perm[i]] = static_cast<int>(i);
  }
  for (auto f : grid.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : grid.fv_range(f)) c.push_back(m.vertex_handle(where[v.idx()]));
    m.add_face(c);
  }
  auto mean_gap = [](const MeshTopology& t, bool slots) {
    double gap = 0;
    for (std::size_t s = 0; s < t.n_vertices; ++s)
      for (int k = t.vv_off[s]; k < t.vv_off[s + 1]; ++k)
        gap += slots ? std::abs(t.vv[k] - static_cast<int>(s)) : std::abs(t.order[t.vv[k]] - t.order[s]);
    return gap / static_cast<double>(t.vv.size());
  };
  const MeshTopology t = build_topology(m);
  const double n = static_cast<double>(t.n_vertices);
  EXPECT_GT(mean_gap(t, false), 0.25 * n);  // the file order is scattered
  EXPECT_LT(mean_gap(t, true), 0.02 * n);   // the slot order is local
}

TEST(Topology, CountingOrderSortsByKeyThenIndex) {
  const std::vector<int> key = {3, 0, 2, 0, 3, 1};
  EXPECT_EQ(bmd::counting_order(key, 4), (std::vector<int>{1, 3, 5, 2, 0, 4}));
  EXPECT_TRUE(bmd::counting_order({}, 0).empty());
}
