// Render arrays from a mesh: float positions, the filter's own normals, and
// the mean curvature the overlay colours.
#include "render_arrays.h"

#include "core/bilateral.h"
#include "core/curvature.h"

namespace bmd::viewer {

void compute_arrays(const Mesh& mesh, VertexArrays& out, bool with_curvature, const MeshTopology* topology) {
  const std::size_t n = mesh.n_vertices();
  out.positions.resize(3 * n);
  out.normals.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = mesh.point(Mesh::VertexHandle(int(i)));
    for (int k = 0; k < 3; ++k) out.positions[3 * i + k] = float(p[k]);
  }
  // The filter's own 1-ring area-weighted normals, on the shared adjacency when
  // there is one (parallel, straight into floats; OpenMesh's circulators are
  // several times slower).
  if (topology) {
    area_normals_float(mesh, *topology, out.normals);
  } else {
    std::vector<Vec3> nrm = area_weighted_vertex_normals(mesh);
    for (std::size_t i = 0; i < n && i < nrm.size(); ++i)
      for (int k = 0; k < 3; ++k) out.normals[3 * i + k] = float(nrm[i][k]);
  }
  if (with_curvature) out.curvature = topology ? mean_curvature(mesh, *topology) : mean_curvature(mesh);
}

std::vector<std::uint32_t> triangle_indices(const Mesh& mesh) {
  std::vector<std::uint32_t> tris;
  tris.reserve(mesh.n_faces() * 3);
  for (auto f : mesh.faces()) {
    // Halfedge order, the order core's barycentric weights refer to.
    for (auto v : mesh.fv_range(f)) tris.push_back(std::uint32_t(v.idx()));
  }
  return tris;
}

}  // namespace bmd::viewer
