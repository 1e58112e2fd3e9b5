// The per-vertex arrays the renderer draws and the overlay colours: built from
// a mesh in floats (the normals packed), off the frame loop (on the load and step workers).
//
// They are in the topology's slot order (MeshTopology::order: slot s holds
// mesh vertex order[s]), which is the order of the renderer's vertex buffers,
// so an upload is a plain copy and the frame loop never permutes anything.
// Positions are written straight into that order; the normals and the
// curvature come from core in mesh order and are permuted here, on the worker.
#pragma once

#include "core/mesh.h"
#include "core/topology.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace bmd::viewer {

struct VertexArrays {
  std::vector<float> positions;         // xyz per slot
  std::vector<std::uint32_t> normals;   // per slot (area-weighted), packed: pack_normal
  std::vector<float> curvature;         // signed mean curvature per slot
};

// A normal as GL_INT_2_10_10_10_REV with x, y, z as 10-bit signed
// normalised integers (value / 511, as GL 4.2 and later and Mesa read them;
// earlier GLs' (2 value + 1) / 1023 is within 1/1023; w = 0): what the renderer's attribute
// reads, 4 bytes per vertex in the render arrays and in GL instead of 12.
// Shading cannot tell: a unit vector comes back within 0.2 degrees.
std::uint32_t pack_normal(float x, float y, float z);
// The normal as GL 4.2 reads it back (not renormalised).
std::array<float, 3> unpack_normal(std::uint32_t packed);

enum class NormalSource {
  Filter,  // core's area_normals_float on the adjacency: parallel, what steps use
  Mesh,    // area_weighted_vertex_normals over the faces: what undo and redo have always used
};

// Positions and normals, plus the curvature when `with_curvature`, in the
// slot order of `topology` (required, the adjacency of `mesh`).
void compute_arrays(const Mesh& mesh, VertexArrays& out, bool with_curvature, const MeshTopology* topology,
                    NormalSource normals = NormalSource::Filter);

// The mean curvature of `mesh` in slot order (a step's overlay).
std::vector<float> slot_curvature(const Mesh& mesh, const MeshTopology& topology, int threads = 0);

// `components` values per vertex, from mesh order into slot order.
void to_slot_order(const MeshTopology& topology, std::span<const float> mesh_order, std::size_t components,
                   std::vector<float>& out);

// PaneId of each mesh vertex (the inverse of MeshTopology::order).
std::vector<int> slots_of_vertices(const MeshTopology& topology);

// The renderer's index buffers, in slot indices, built with meshoptimizer off
// the frame loop. `full` is every face in vertex-cache order (llvmpipe shades
// vertices in runs of ~1024 indices through a small cache keyed by index, so
// reuse within a run saves most vertex work); `proxy` is a simplification of
// it to about `proxy_triangles` faces over the same vertices, empty when the
// mesh has no more faces than that. The proxy's indices refer to the full
// vertex buffer, so it follows every step's positions and colours with no
// work of its own; only a new mesh rebuilds it.
inline constexpr std::size_t kProxyTriangles = 200'000;  // the proxy's target size (faces)

struct DrawIndices {
  std::vector<std::uint32_t> full, proxy;
  double proxy_error = 0;  // meshopt's deviation, relative to the mesh extent
  double ms = 0;           // time to build both
  double cache_ms = 0;     // of which the full mesh's cache order
};
// Faces flattened as they are in `topology` (what is drawn until the
// optimised order is ready).
std::vector<std::uint32_t> plain_indices(const MeshTopology& topology);
// `positions`: xyz per slot, the mesh the proxy simplifies.
DrawIndices draw_indices(const MeshTopology& topology, std::span<const float> positions,
                         std::size_t proxy_triangles);


}  // namespace bmd::viewer
