#include "core/height_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace bmd;
using detail::fit_height_field;
using detail::Residual;

namespace {

// A reproducible stream of offsets in [-1, 1] (no std:: distribution: the same
// on every platform).
struct Offsets {
  std::uint64_t state = 12345;
  double next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / static_cast<double>(1ull << 53) * 2 - 1;
  }
};

double sum_of_squares(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return s;
}

}  // namespace

TEST(HeightField, ACubicFollowsACubicSurfaceAQuadricDoesNot) {
  // A monkey saddle on a bowl, z = 0.3 r^3 cos 3t + 0.05 r^2, sampled on
  // rings of 12 points: its PCA plane is the xy plane (z is orthogonal to x
  // and y over the rings), so in that frame the cubic's terms hold it
  // exactly and the quadric's leave the third order.
  std::vector<Vec3> pts{Vec3(0, 0, 0)};
  for (int k = 1; k <= 5; ++k)
    for (int m = 0; m < 12; ++m) {
      const double r = 0.1 * k, t = M_PI * m / 6;
      pts.emplace_back(r * std::cos(t), r * std::sin(t), 0.3 * r * r * r * std::cos(3 * t) + 0.05 * r * r);
    }
  std::vector<double> cubic, quadric;
  ASSERT_TRUE(fit_height_field(pts, 10, cubic));
  ASSERT_TRUE(fit_height_field(pts, 6, quadric));
  ASSERT_EQ(cubic.size(), pts.size());
  EXPECT_LT(std::sqrt(sum_of_squares(cubic) / double(pts.size())), 1e-14);
  EXPECT_GT(std::sqrt(sum_of_squares(quadric) / double(pts.size())), 1e-3);  // 0.3 r^3 at r = 0.5: 0.04
  // Too few points for 10 terms, and a term count the fit does not know.
  EXPECT_FALSE(fit_height_field(std::vector<Vec3>(pts.begin(), pts.begin() + 10), 10, cubic));
  EXPECT_FALSE(fit_height_field(pts, 7, cubic));
}

TEST(HeightField, NormalResidualsAreTheOffsetsAlongTheSurfaceNormal) {
  // A parabolic cylinder z = x^2 / 2 (a quadric, so the fit holds it) whose
  // points are moved by small known offsets e along its own normal. Where it
  // slopes (up to 1 at the rim) the height residuals are e sqrt(1 + slope^2);
  // the normal ones are e, up to what the fit itself absorbs (6 of 441).
  std::vector<Vec3> pts;
  std::vector<double> e;
  Offsets rnd;
  for (int j = -10; j <= 10; ++j)
    for (int i = -10; i <= 10; ++i) {
      const double x = 0.1 * i, y = 0.1 * j, off = 1e-4 * rnd.next();
      const double g = x, len = std::sqrt(1 + g * g);  // the surface's gradient and normal's length
      pts.emplace_back(x - off * g / len, y, 0.5 * x * x + off / len);
      e.push_back(off);
    }
  std::vector<double> height, normal;
  ASSERT_TRUE(fit_height_field(pts, 6, height));
  ASSERT_TRUE(fit_height_field(pts, 6, normal, {}, nullptr, nullptr, Residual::Normal));
  const double truth = sum_of_squares(e);
  EXPECT_NEAR(sum_of_squares(normal) / truth, 1.0, 0.05);
  // The mean of 1 + x^2 over the grid is 1.35 (less the fit's share).
  EXPECT_GT(sum_of_squares(height) / truth, 1.2);
  // The cubic's residuals are along the normal of the same quadric slope.
  std::vector<double> cubic;
  ASSERT_TRUE(fit_height_field(pts, 10, cubic, {}, nullptr, nullptr, Residual::Normal));
  EXPECT_NEAR(sum_of_squares(cubic) / truth, 1.0, 0.06);
  // Points evaluated against the fit get the same conversion.
  std::vector<double> eval;
  ASSERT_TRUE(fit_height_field(pts, 6, normal, pts, &eval, nullptr, Residual::Normal));
  ASSERT_EQ(eval.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(eval[i], normal[i], 1e-15);
}
