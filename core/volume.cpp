#include "volume.h"

#include <cmath>

namespace bmd {

VolumeInfo signed_volume(const Mesh& mesh) {
  VolumeInfo info;
  // Sum of signed tetrahedra (origin, a, b, c); exact for closed meshes. A
  // reference point near the mesh keeps the terms small and well conditioned.
  const Vec3 o = vertex_centroid(mesh);
  double six_v = 0;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    Vec3 a = mesh.point(mesh.to_vertex_handle(h)) - o;
    h = mesh.next_halfedge_handle(h);
    Vec3 b = mesh.point(mesh.to_vertex_handle(h)) - o;
    h = mesh.next_halfedge_handle(h);
    Vec3 c = mesh.point(mesh.to_vertex_handle(h)) - o;
    six_v += OpenMesh::dot(a, OpenMesh::cross(b, c));
  }
  // Close each boundary loop with a fan to its centroid; the virtual faces use the
  // boundary halfedges' direction, which is the orientation a filling face would have.
  for (const auto& loop : boundary_loops(mesh)) {
    Vec3 c(0, 0, 0);
    for (int v : loop) c += mesh.point(Mesh::VertexHandle(v));
    c = c / static_cast<double>(loop.size()) - o;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      Vec3 a = mesh.point(Mesh::VertexHandle(loop[(i + loop.size() - 1) % loop.size()])) - o;
      Vec3 b = mesh.point(Mesh::VertexHandle(loop[i])) - o;
      six_v += OpenMesh::dot(a, OpenMesh::cross(b, c));
    }
    ++info.loops_closed;
  }
  info.volume = six_v / 6.0;
  return info;
}

Vec3 vertex_centroid(const Mesh& mesh) {
  Vec3 c(0, 0, 0);
  std::size_t n = 0;
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    c += mesh.point(v);
    ++n;
  }
  return n ? c / static_cast<double>(n) : c;
}

void scale_about_centroid(Mesh& mesh, double factor) {
  const Vec3 c = vertex_centroid(mesh);
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    mesh.set_point(v, c + (mesh.point(v) - c) * factor);
  }
}

double restore_volume(Mesh& mesh, double target_volume) {
  const double v = signed_volume(mesh).volume;
  // Opposite signs or a flat mesh: no real cube root makes sense; leave it.
  if (!(std::abs(v) > 0) || !(std::abs(target_volume) > 0) || (v > 0) != (target_volume > 0)) return 1;
  const double factor = std::cbrt(target_volume / v);
  if (!std::isfinite(factor)) return 1;
  scale_about_centroid(mesh, factor);
  return factor;
}

}  // namespace bmd
