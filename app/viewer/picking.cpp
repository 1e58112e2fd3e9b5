#include "picking.h"

#include <cmath>
#include <limits>

namespace bmd::viewer {

bool intersect_triangle(const Ray& ray, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                        double& t, double& u, double& v) {
  glm::dvec3 e1 = b - a, e2 = c - a;
  glm::dvec3 p = glm::cross(ray.dir, e2);
  double det = glm::dot(e1, p);
  // Relative threshold: model units vary by orders of magnitude between meshes.
  double scale = glm::dot(e1, e1) + glm::dot(e2, e2);
  if (std::abs(det) <= 1e-14 * scale) return false;
  double inv = 1.0 / det;
  glm::dvec3 s = ray.origin - a;
  u = glm::dot(s, p) * inv;
  if (u < 0 || u > 1) return false;
  glm::dvec3 q = glm::cross(s, e1);
  v = glm::dot(ray.dir, q) * inv;
  if (v < 0 || u + v > 1) return false;
  t = glm::dot(e2, q) * inv;
  return t > 0;
}

std::optional<Hit> pick(const Mesh& mesh, std::span<const std::uint32_t> triangles, const Ray& ray) {
  Hit best;
  best.t = std::numeric_limits<double>::infinity();
  const std::size_t n = triangles.size() / 3;
  for (std::size_t f = 0; f < n; ++f) {
    const auto ia = triangles[3 * f], ib = triangles[3 * f + 1], ic = triangles[3 * f + 2];
    glm::dvec3 a = to_glm(mesh.point(Mesh::VertexHandle(int(ia))));
    glm::dvec3 b = to_glm(mesh.point(Mesh::VertexHandle(int(ib))));
    glm::dvec3 c = to_glm(mesh.point(Mesh::VertexHandle(int(ic))));
    double t, u, v;
    if (intersect_triangle(ray, a, b, c, t, u, v) && t < best.t) {
      best.t = t;
      best.face = int(f);
      best.bary = {1 - u - v, u, v};
      best.point = a * best.bary.x + b * best.bary.y + c * best.bary.z;
    }
  }
  if (best.face < 0) return std::nullopt;
  return best;
}

}  // namespace bmd::viewer
