// The mesh type of BMD Studio: an OpenMesh triangle mesh with double-precision
// points, so coordinates read from a file round-trip exactly.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstddef>
#include <vector>

namespace bmd {

// No status attributes: nothing deletes elements (a reader builds the mesh
// it keeps), and at 4 bytes per vertex, edge and face they were 24 bytes
// per vertex of every mesh. Prev halfedges stay: without them OpenMesh
// walks a face's or a hole's loop to find one.
struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};

// OpenMesh's mesh, less the "data" property it gives each kind of element
// for members a traits class may add. Ours add none, yet each such property
// holds one byte per element: 12 bytes per vertex (a vertex, six halfedges,
// three edges, two faces), 107 MB at 8.9M vertices. A Mesh drops them when
// made, and copies keep them dropped; nothing calls OpenMesh's data().
class Mesh : public OpenMesh::TriMesh_ArrayKernelT<MeshTraits> {
 public:
  Mesh();
};
using Vec3 = OpenMesh::Vec3d;

// Mean length of all edges, in model units (0 for a mesh without edges).
double mean_edge_length(const Mesh& mesh);

// Diagonal of the axis-aligned bounding box of the referenced vertices.
double bbox_diagonal(const Mesh& mesh);

// Positions of all vertices, index = vertex index.
std::vector<Vec3> positions(const Mesh& mesh);
void set_positions(Mesh& mesh, const std::vector<Vec3>& p);

// Area-weighted vertex normals from the 1-ring face normals (unit length, or
// zero for isolated vertices and vertices whose faces all have zero area):
// the filter's normals (defined once, in core/filter/normals.h).
std::vector<Vec3> area_weighted_vertex_normals(const Mesh& mesh);

// Topological facts shown by `bmd info`.
struct MeshSummary {
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t unreferenced_vertices = 0;
  std::size_t boundary_loops = 0;
  std::size_t boundary_edges = 0;
  std::size_t degenerate_faces = 0;  // area below 1e-12 of the squared mean edge length
  double mean_edge = 0;
  Vec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};  // of every vertex, unreferenced ones included
};
MeshSummary summarize(const Mesh& mesh);

// Halfedge loops of the boundary, each as vertex indices in order.
std::vector<std::vector<int>> boundary_loops(const Mesh& mesh);

// FNV-1a hash over the bits of all coordinates (64-bit words): equal meshes
// hash equal, and any change to any coordinate bit changes it (up to collisions).
std::uint64_t positions_hash(const Mesh& mesh);
// The same over positions in an array: positions_hash(positions(mesh)) ==
// positions_hash(mesh) (bmd tile hashes its input without the Mesh).
std::uint64_t positions_hash(const std::vector<Vec3>& points);

}  // namespace bmd
