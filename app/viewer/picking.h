// Exact ray-triangle picking on the CPU (core has no spatial queries for rays).
#pragma once

#include "camera.h"

#include "core/mesh.h"

#include <cstdint>
#include <optional>
#include <span>

namespace bmd::viewer {

inline glm::dvec3 to_glm(const Vec3& v) { return {v[0], v[1], v[2]}; }

struct Hit {
  int face = -1;
  glm::dvec3 bary{0};   // weights of the face's corners in halfedge order
  glm::dvec3 point{0};  // model space
  double t = 0;         // distance along the ray
};

// Nearest hit of the ray with the triangles (3 vertex indices each, face order).
// Brute force: ~70k triangles cost well under a millisecond, which is cheaper
// than keeping a BVH in sync with every filter step.
std::optional<Hit> pick(const Mesh& mesh, std::span<const std::uint32_t> triangles, const Ray& ray);

// Möller-Trumbore; returns t and barycentrics (of b, c) on a hit in front of the origin.
bool intersect_triangle(const Ray& ray, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                        double& t, double& u, double& v);

}  // namespace bmd::viewer
