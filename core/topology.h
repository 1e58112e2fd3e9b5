// Compressed adjacency of a mesh (CSR arrays), built once per connectivity and
// reused by every filter iteration: the filter's hot loops walk these flat
// arrays instead of OpenMesh's halfedge circulators.
#pragma once

#include "mesh.h"

#include <array>
#include <cstddef>
#include <vector>

namespace bmd {

struct MeshTopology {
  std::size_t n_vertices = 0;
  std::vector<int> vv_off, vv;  // 1-ring neighbours of v: vv[vv_off[v] .. vv_off[v+1])
  std::vector<int> vf_off, vf;  // faces incident to v, same layout
  std::vector<std::array<int, 3>> faces;  // corners in halfedge order
  std::vector<char> isolated;             // 1 = belongs to no face
};

// Neighbour order follows OpenMesh's outgoing-halfedge circulation, so it is
// fixed for a given mesh.
MeshTopology build_topology(const Mesh& mesh);

// Heap bytes held by the arrays.
std::size_t topology_bytes(const MeshTopology& t);

}  // namespace bmd
