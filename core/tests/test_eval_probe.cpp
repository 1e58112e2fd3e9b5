// The noise probe (core/eval/probe.cpp): the sigma_s estimate re-run.
#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/eval/probe.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bmd;

TEST(EvalProbe, IsTheEstimateAtVertexAndFacePoint) {
  const Mesh m = test::noisy(test::plane(20), 0.2);
  const double r = 2.5 * mean_edge_length(m);
  ProbePoint p;
  p.vertex = 220;
  p.radius = r;
  EXPECT_EQ(probe_sigma(m, p), estimate_parameters(m, 220, r).sigma_s);
  const Vec3 bary(0.2, 0.3, 0.5);
  EXPECT_EQ(probe_sigma(m, 100, bary, r), estimate_parameters(m, 100, bary, r).sigma_s);
}

TEST(EvalProbe, FlatPlaneReadsZero) {
  const Mesh m = test::plane(10);
  EXPECT_EQ(probe_sigma(m, 12, Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3), 0.3), 0.0);
}

TEST(EvalProbe, FallsAsTheFilterRemovesNoise) {
  Mesh m = test::noisy(test::plane(24), 0.3);
  ProbePoint p;
  p.vertex = 312;
  p.radius = 2 * mean_edge_length(m);
  const double before = probe_sigma(m, p);
  bilateral_denoise(m, {}, 2);
  EXPECT_LT(probe_sigma(m, p), 0.8 * before);
}

TEST(EvalProbe, BadIndexOrRadiusThrows) {
  const Mesh m = test::plane(4);
  ProbePoint p;
  p.vertex = 1000;
  p.radius = 0.5;
  EXPECT_THROW(probe_sigma(m, p), InvalidArgument);
  p.vertex = 3;
  p.radius = 0;
  EXPECT_THROW(probe_sigma(m, p), InvalidArgument);
}
