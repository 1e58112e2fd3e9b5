// Discrete mean curvature (Meyer, Desbrun, Schroeder, Barr 2003).
#pragma once

#include "mesh.h"
#include "topology.h"

#include <vector>

namespace bmd {

// Signed mean curvature per vertex, 1/model units: cotangent Laplace-Beltrami
// K = 1/(2 A_mixed) sum (cot a + cot b)(x_i - x_j), H = |K|/2, positive where K
// points along the vertex normal (a sphere of radius r with outward normals: +1/r).
// Boundary vertices: the cotangent sum there measures the boundary curve, not
// the surface, so they get the mean H of their interior neighbours (0 if none).
// Isolated vertices and vertices with zero mixed area get 0.
// Size = n_vertices. On all hardware threads, like every parallel function of
// the core (threads = 0); the result is identical for any thread count.
std::vector<float> mean_curvature(const Mesh& mesh);

// The same with adjacency built once by the caller, on `threads` threads
// (0 = all); the result is identical for any thread count.
std::vector<float> mean_curvature(const Mesh& mesh, const MeshTopology& topology, int threads = 0);

}  // namespace bmd
