#include "closest_point.h"

#include "errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace bmd {
namespace {

// The nearest point of segment [s, e] to p as the weight of e.
double segment_weight(const Vec3& p, const Vec3& s, const Vec3& e) {
  const Vec3 d = e - s;
  const double l2 = d.sqrnorm();
  if (!(l2 > 0)) return 0;
  return std::clamp(OpenMesh::dot(p - s, d) / l2, 0.0, 1.0);
}

}  // namespace

// The Voronoi regions of the triangle's corners, edges and interior, tested in
// turn with dot products of the edge vectors (Ericson, Real-Time Collision
// Detection, 5.1.5): the first region that holds p gives the weights.
Vec3 closest_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const Vec3 cp = p - c;
  const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0) || !std::isfinite(denom)) {
    // No area: the best of the three edges.
    const Vec3 corner[3] = {a, b, c};
    Vec3 best(1, 0, 0);
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const double t = segment_weight(p, corner[i], corner[j]);
      const double d2 = (corner[i] + (corner[j] - corner[i]) * t - p).sqrnorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = Vec3(0, 0, 0);
        best[i] = 1 - t;
        best[j] = t;
      }
    }
    return best;
  }
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {  // edge ab
    const double t = d1 / (d1 - d3);
    return {1 - t, t, 0};
  }
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {  // edge ac
    const double t = d2 / (d2 - d6);
    return {1 - t, 0, t};
  }
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {  // edge bc
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - t, t};
  }
  const double v = vb / denom, w = vc / denom;  // interior
  return {1 - v - w, v, w};
}

SurfacePoint closest_surface_point(const Mesh& mesh, const Vec3& query) {
  if (!std::isfinite(query[0]) || !std::isfinite(query[1]) || !std::isfinite(query[2]))
    throw InvalidArgument("the query point must be finite");
  SurfacePoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (auto f : mesh.faces()) {
    Vec3 c[3];
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k == 3) break;
      c[k++] = mesh.point(v);
    }
    if (k < 3) continue;
    const Vec3 w = closest_barycentric(query, c[0], c[1], c[2]);
    const Vec3 x = c[0] * w[0] + c[1] * w[1] + c[2] * w[2];
    const double d2 = (x - query).sqrnorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.face = f.idx();
      best.barycentric = w;
      best.point = x;
    }
  }
  if (best.face >= 0) {
    best.distance = (best.point - query).norm();
  } else if (mesh.n_faces() > 0) {
    // Every distance overflowed (a query at 1e155 beside a unit mesh): say
    // so, rather than let "no face" stand for it.
    char q[96];
    std::snprintf(q, sizeof q, "(%g, %g, %g)", query[0], query[1], query[2]);
    throw InvalidArgument(std::string("the query point ") + q +
                          " lies too far from the mesh: its squared distance to every face overflows a double");
  }
  return best;
}

}  // namespace bmd
