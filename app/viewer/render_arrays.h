// The per-vertex arrays the renderer draws and the overlay colours: built from
// a mesh in plain floats, off the frame loop (on the load and step workers).
#pragma once

#include "core/mesh.h"
#include "core/topology.h"

#include <cstdint>
#include <vector>

namespace bmd::viewer {

// Everything the viewer derives from vertex positions, as plain arrays.
struct VertexArrays {
  std::vector<float> positions;  // xyz per vertex
  std::vector<float> normals;    // xyz per vertex (area-weighted)
  std::vector<float> curvature;  // signed mean curvature per vertex
};

// `topology` (optional) lets the curvature reuse the adjacency and all cores.
void compute_arrays(const Mesh& mesh, VertexArrays& out, bool with_curvature = true,
                    const MeshTopology* topology = nullptr);

// Corners of every face in halfedge order (the order picking's barycentric
// weights refer to), index = mesh vertex.
std::vector<std::uint32_t> triangle_indices(const Mesh& mesh);

}  // namespace bmd::viewer
