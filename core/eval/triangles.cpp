#include "triangles.h"

namespace bmd::detail {

std::vector<std::array<int, 3>> face_corners(const Mesh& mesh) {
  std::vector<std::array<int, 3>> out(mesh.n_faces());
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    auto& c = out[f.idx()];
    for (int k = 0; k < 3; ++k) {
      c[k] = mesh.to_vertex_handle(h).idx();
      h = mesh.next_halfedge_handle(h);
    }
  }
  return out;
}

std::vector<Triangle> face_triangles(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners) {
  std::vector<Triangle> out(corners.size());
  const Vec3* pts = mesh.points();
  for (std::size_t f = 0; f < corners.size(); ++f)
    for (int k = 0; k < 3; ++k) out[f].p[k] = pts[corners[f][k]];
  return out;
}

}  // namespace bmd::detail
