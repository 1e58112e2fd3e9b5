// The angle between two vectors (internal): the per-face term of theta, the
// mean normal error, summed over every face after every step.
#pragma once

#include "core/mesh.h"

#include <array>
#include <cmath>

namespace bmd::detail {

namespace angle_table {
// atan(j / 8), j = 0..8: the centres the argument is reduced to.
inline const std::array<double, 9> kAtanOfEighths = [] {
  std::array<double, 9> a{};
  for (int j = 0; j <= 8; ++j) a[static_cast<std::size_t>(j)] = std::atan(j / 8.0);
  return a;
}();
}  // namespace angle_table

// atan2(y, x) for y >= 0, in [0, pi], within a few ulps of std::atan2 and
// about twice as fast: reduced to t = min/max in [0, 1], then to
// u = (t - c) / (1 + t c) around the nearest c = j/8 (|u| < 1/15), whose
// series atan u = u - u^3/3 + ... is below an ulp after seven terms.
inline double atan2_upper(double y, double x) {
  const double ax = std::abs(x);
  const bool steep = y > ax;  // past 45 degrees: pi/2 - atan(ax / y)
  const double t = steep ? ax / y : y / ax;
  if (!(t >= 0 && t <= 1)) return std::atan2(y, x);  // zeros, infinities, NaN
  const int j = static_cast<int>(t * 8 + 0.5);
  const double c = j / 8.0;
  const double u = (t - c) / (1 + t * c), u2 = u * u;
  const double series =
      u * (1 + u2 * (-1.0 / 3 + u2 * (1.0 / 5 + u2 * (-1.0 / 7 + u2 * (1.0 / 9 + u2 * (-1.0 / 11 + u2 * (1.0 / 13)))))));
  double a = angle_table::kAtanOfEighths[static_cast<std::size_t>(j)] + series;
  if (steep) a = M_PI_2 - a;
  return x < 0 ? M_PI - a : a;
}

// The angle between a and b in radians, [0, pi]; 0 for equal directions.
inline double angle_between(const Vec3& a, const Vec3& b) {
  return atan2_upper(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b));
}

}  // namespace bmd::detail
