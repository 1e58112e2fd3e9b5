#include "curvature.h"

#include <cmath>

namespace bmd {

std::vector<float> mean_curvature(const Mesh& mesh) {
  const std::size_t n = mesh.n_vertices();
  std::vector<Vec3> lap(n, Vec3(0, 0, 0));  // sum (cot a + cot b)(x_i - x_j)
  std::vector<double> area(n, 0.0);         // mixed Voronoi area
  for (auto f : mesh.faces()) {
    int id[3];
    Vec3 x[3];
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      id[k] = v.idx();
      x[k] = mesh.point(v);
      ++k;
    }
    const double dbl_area = OpenMesh::cross(x[1] - x[0], x[2] - x[0]).norm();
    if (!(dbl_area > 0)) continue;  // degenerate: no angle is defined
    double cot[3];
    bool obtuse[3];
    for (int c = 0; c < 3; ++c) {
      Vec3 u = x[(c + 1) % 3] - x[c], w = x[(c + 2) % 3] - x[c];
      cot[c] = OpenMesh::dot(u, w) / dbl_area;  // |u x w| is twice the area for every corner
      obtuse[c] = OpenMesh::dot(u, w) < 0;
    }
    const bool any_obtuse = obtuse[0] || obtuse[1] || obtuse[2];
    for (int c = 0; c < 3; ++c) {
      int a = (c + 1) % 3, b = (c + 2) % 3;
      // Edge (c, a) is opposite corner b; edge (c, b) opposite corner a.
      lap[id[c]] += cot[b] * (x[c] - x[a]) + cot[a] * (x[c] - x[b]);
      if (!any_obtuse) {
        area[id[c]] += ((x[c] - x[a]).sqrnorm() * cot[b] + (x[c] - x[b]).sqrnorm() * cot[a]) / 8.0;
      } else {
        // Meyer et al.: obtuse triangles give half their area to the obtuse corner.
        area[id[c]] += dbl_area / 2.0 * (obtuse[c] ? 0.5 : 0.25);
      }
    }
  }
  const std::vector<Vec3> normals = area_weighted_vertex_normals(mesh);
  std::vector<float> h(n, 0.0f);
  for (auto v : mesh.vertices()) {
    const int i = v.idx();
    if (mesh.is_isolated(v) || mesh.is_boundary(v) || !(area[i] > 0)) continue;
    Vec3 kn = lap[i] / (2.0 * area[i]);
    double value = 0.5 * kn.norm();
    if (OpenMesh::dot(kn, normals[i]) < 0) value = -value;
    h[i] = std::isfinite(value) ? static_cast<float>(value) : 0.0f;
  }
  // Boundary vertices take the mean of their interior neighbours.
  std::vector<float> boundary_value(n, 0.0f);
  for (auto v : mesh.vertices()) {
    if (!mesh.is_boundary(v) || mesh.is_isolated(v)) continue;
    double sum = 0;
    int cnt = 0;
    for (auto w : mesh.vv_range(v)) {
      if (mesh.is_boundary(w)) continue;
      sum += h[w.idx()];
      ++cnt;
    }
    boundary_value[v.idx()] = cnt ? static_cast<float>(sum / cnt) : 0.0f;
  }
  for (auto v : mesh.vertices())
    if (mesh.is_boundary(v) && !mesh.is_isolated(v)) h[v.idx()] = boundary_value[v.idx()];
  return h;
}

}  // namespace bmd
