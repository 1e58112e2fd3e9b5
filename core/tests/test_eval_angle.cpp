// The evaluator's angle (core/eval/angle.h) against std::atan2: the fast
// path is tested against the plain formula.
#include "core/eval/angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace bmd {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

TEST(EvalAngle, MatchesAtan2WithinFourUlps) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-30, 30);
  int worst_ulps = 0;
  for (int i = 0; i < 200000; ++i) {
    const double y = std::abs(std::ldexp(mantissa(rng), exponent(rng)));
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    const double want = std::atan2(y, x), got = detail::atan2_upper(y, x);
    const double ulps = std::abs(got - want) / (kEps * std::abs(want));
    ASSERT_LE(ulps, 4.0) << "atan2(" << y << ", " << x << "): " << got << " against " << want;
    worst_ulps = std::max(worst_ulps, static_cast<int>(std::ceil(ulps)));
  }
  EXPECT_LE(worst_ulps, 4);
}

TEST(EvalAngle, EdgesOfTheRange) {
  EXPECT_EQ(detail::atan2_upper(0, 1), 0.0);
  EXPECT_EQ(detail::atan2_upper(0, -1), M_PI);
  EXPECT_EQ(detail::atan2_upper(1, 0), M_PI_2);
  EXPECT_NEAR(detail::atan2_upper(1, 1), M_PI_4, kEps);
  EXPECT_NEAR(detail::atan2_upper(1, -1), 3 * M_PI_4, 4 * kEps);
  EXPECT_EQ(detail::atan2_upper(0, 0), 0.0);
  EXPECT_TRUE(std::isnan(detail::atan2_upper(std::nan(""), 1)));
  EXPECT_TRUE(std::isnan(detail::atan2_upper(1, std::nan(""))));
  EXPECT_EQ(detail::atan2_upper(std::numeric_limits<double>::infinity(), 1), M_PI_2);
}

TEST(EvalAngle, BetweenVectors) {
  EXPECT_EQ(detail::angle_between(Vec3(0, 0, 2), Vec3(0, 0, 5)), 0.0);
  EXPECT_NEAR(detail::angle_between(Vec3(1, 0, 0), Vec3(0, 3, 0)), M_PI_2, 4 * kEps);
  EXPECT_NEAR(detail::angle_between(Vec3(1, 0, 0), Vec3(-1, 0, 0)), M_PI, 4 * kEps);
  // 10 degrees about z, as the evaluator's tests turn faces.
  const double a = 10 * M_PI / 180;
  EXPECT_NEAR(detail::angle_between(Vec3(1, 0, 0), Vec3(std::cos(a), std::sin(a), 0)), a, 8 * kEps);
}

}  // namespace
}  // namespace bmd
