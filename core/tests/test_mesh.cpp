#include "core/mesh.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

TEST(Mesh, CubeSummary) {
  Mesh m = test::cube(2);
  auto s = summarize(m);
  EXPECT_EQ(s.vertices, 26u);  // 6*9 grid points minus shared edges and corners
  EXPECT_EQ(s.faces, 48u);
  EXPECT_EQ(s.boundary_loops, 0u);
  EXPECT_EQ(s.unreferenced_vertices, 0u);
  EXPECT_EQ(s.degenerate_faces, 0u);
  EXPECT_DOUBLE_EQ(s.bbox_min[0], -1.0);
  EXPECT_DOUBLE_EQ(s.bbox_max[2], 1.0);
  EXPECT_NEAR(bbox_diagonal(m), 2 * std::sqrt(3.0), 1e-12);
}

// Every property a Mesh holds has a known element size, so its bytes are
// n_elements x element_size: OpenMesh's empty "data" properties (one byte per
// element, of unknown size to it) are gone, in copies too; the points are
// the one property left.
TEST(Mesh, HoldsNoPropertyOfUnknownSize) {
  const Mesh made = test::cube(2);
  const Mesh copied = made;
  Mesh assigned;
  assigned = made;
  for (const Mesh* m : std::initializer_list<const Mesh*>{&made, &copied, &assigned}) {
    int props = 0;
    auto check = [&](auto begin, auto end) {
      for (auto it = begin; it != end; ++it) {
        if (!*it) continue;
        ++props;
        const std::size_t unknown = OpenMesh::BaseProperty::UnknownSize;  // a copy: the member has no definition
        EXPECT_NE((*it)->element_size(), unknown) << (*it)->name();
      }
    };
    check(m->vprops_begin(), m->vprops_end());
    check(m->hprops_begin(), m->hprops_end());
    check(m->eprops_begin(), m->eprops_end());
    check(m->fprops_begin(), m->fprops_end());
    EXPECT_EQ(props, 1);  // v:points
  }
}

TEST(Mesh, OpenCylinderHasTwoBoundaryLoops) {
  Mesh m = test::open_cylinder(16, 4);
  auto loops = boundary_loops(m);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].size(), 16u);
  EXPECT_EQ(loops[1].size(), 16u);
  EXPECT_EQ(summarize(m).boundary_edges, 32u);
}

TEST(Mesh, MeanEdgeLengthOfUnitGrid) {
  Mesh m = test::plane(4, 4.0);  // unit squares split by a diagonal
  // 40 axis edges of length 1 and 16 diagonals of sqrt 2.
  EXPECT_NEAR(mean_edge_length(m), (40 + 16 * std::sqrt(2.0)) / 56.0, 1e-12);
}

TEST(Mesh, IsolatedVertexCountedAndNormalZero) {
  Mesh m = test::plane(2);
  m.add_vertex(Vec3(100, 100, 100));
  auto s = summarize(m);
  EXPECT_EQ(s.unreferenced_vertices, 1u);
  EXPECT_DOUBLE_EQ(s.bbox_max[0], 100.0);  // the box covers every vertex, the isolated one too
  EXPECT_DOUBLE_EQ(s.bbox_min[0], 0.0);
  EXPECT_NEAR(bbox_diagonal(m), std::sqrt(2.0), 1e-12);  // the surface only
  auto n = area_weighted_vertex_normals(m);
  EXPECT_EQ(n.back(), Vec3(0, 0, 0));
  EXPECT_NEAR(n[0][2], 1.0, 1e-12);
}

TEST(Mesh, PositionsHashChangesWithOneBit) {
  Mesh m = test::icosphere(1);
  auto h0 = positions_hash(m);
  EXPECT_EQ(h0, positions_hash(test::icosphere(1)));
  auto v = m.vertex_handle(5);
  Vec3 p = m.point(v);
  p[1] = std::nextafter(p[1], 10.0);
  m.set_point(v, p);
  EXPECT_NE(h0, positions_hash(m));
}

TEST(Mesh, PositionsHashOfTheArrayIsTheMeshs) {
  Mesh m = test::noisy(test::icosphere(2), 0.2);
  EXPECT_EQ(positions_hash(positions(m)), positions_hash(m));
  auto p = positions(m);
  p.back()[2] = std::nextafter(p.back()[2], 10.0);
  EXPECT_NE(positions_hash(p), positions_hash(m));
}
