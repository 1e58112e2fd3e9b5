// Closest point on a triangle (internal): the exact query behind Ev, the
// surface distances and point_triangle_distance.
#pragma once

#include "core/mesh.h"

#include <algorithm>
#include <cmath>

namespace bmd::detail {

// By the Voronoi regions of the corners and edges (Ericson, Real-Time Collision
// Detection, 5.1.5); a degenerate triangle falls back to its nearest edge.
inline Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vec3 bp = p - b;
  double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  Vec3 cp = p - c;
  double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {
    auto seg = [&](const Vec3& s, const Vec3& e) {
      Vec3 d = e - s;
      double l2 = d.sqrnorm();
      double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - s, d) / l2, 0.0, 1.0) : 0.0;
      return s + d * t;
    };
    Vec3 q[3] = {seg(a, b), seg(b, c), seg(c, a)};
    return *std::min_element(q, q + 3, [&](const Vec3& x, const Vec3& y) { return (x - p).sqrnorm() < (y - p).sqrnorm(); });
  }
  double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

inline double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (closest_on_triangle(p, a, b, c) - p).sqrnorm();
}

}  // namespace bmd::detail
