// A mesh's faces as plain arrays (internal): corner indices in halfedge order
// and corner positions, what the BVH and the exact tests read.
#pragma once

#include "core/mesh.h"

#include "box_pairs.h"

#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <vector>

namespace bmd::detail {

struct Triangle {
  Vec3 p[3];
};

// The float nearest to x on the side away from a box's inside: boxes rounded
// this way hold the exact double ones, so float tests never lose a candidate.
// (The step to the neighbouring float is done on the bits: std::nextafter
// is a library call, and six per face were a fifth of preparing them.)
inline float float_step(float f, bool up) {
  if (f == 0) return up ? std::numeric_limits<float>::denorm_min() : -std::numeric_limits<float>::denorm_min();
  if (std::isnan(f) || (std::isinf(f) && (f > 0) == up)) return f;
  auto bits = std::bit_cast<std::uint32_t>(f);
  bits = ((f > 0) == up) ? bits + 1 : bits - 1;  // away from zero, or towards it
  return std::bit_cast<float>(bits);
}
inline float round_down(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? float_step(f, false) : f;
}
inline float round_up(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? float_step(f, true) : f;
}

FloatBox float_box(const Triangle& t);

std::vector<std::array<int, 3>> face_corners(const Mesh& mesh, int threads = 0);  // 0 = all hardware threads

// The faces in the order of their first corner along the vertices' Morton
// curve (ties by index): entry k is a face index. Spatial neighbours end up
// close in memory, which is what the BVH passes are bound by. With `slot`:
// also each vertex's place on the curve.
std::vector<int> faces_along_curve(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners,
                                   std::vector<int>* slot = nullptr);
std::vector<Triangle> face_triangles(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners);

}  // namespace bmd::detail
