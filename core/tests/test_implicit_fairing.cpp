// Implicit fairing, Desbrun et al. 1999 (core/smoothing.h).
#include "core/errors.h"
#include "core/smoothing/smoothing.h"
#include "core/volume.h"
#include "fixtures.h"
#include "smoothing_checks.h"

#include <gtest/gtest.h>

using namespace bmd;
using test::noisy;

namespace {

// LDLT's solution satisfies the system to rounding: well below this.
constexpr double kLdltResidual = 1e-10;

}  // namespace

TEST(ImplicitFairing, OneLargeStepOnANoisySphereStaysASphere) {
  const Mesh input = noisy(test::icosphere(4), 0.3);
  const auto before = test::radius_spread(input);
  const double v0 = signed_volume(input).volume;
  for (auto op : {FairingOperator::Umbrella, FairingOperator::Cotangent}) {
    Mesh m = input;
    ImplicitFairingParams p;
    p.op = op;
    p.dt = 50;
    auto s = implicit_fairing(m, p, 1);
    const auto after = test::radius_spread(m);
    const char* name = op == FairingOperator::Umbrella ? "umbrella" : "cotangent";
    EXPECT_LT(after.stddev / after.mean, 0.3 * before.stddev / before.mean) << name;  // falls 3x (measured 5x, 7x)
    EXPECT_NEAR(after.mean, before.mean, 0.01) << name;                              // and the radius stays
    EXPECT_LT(s.residual, kLdltResidual) << name;
    EXPECT_NEAR(s.volume_after / v0, 1.0, 1e-9) << name;  // Desbrun's rescaling restores the volume
    EXPECT_NEAR(signed_volume(m).volume / v0, 1.0, 1e-9) << name;
    EXPECT_NE(s.volume_scale, 1.0) << name;
    EXPECT_EQ(s.vertices_fixed, 0u) << name;
  }
}

TEST(ImplicitFairing, ConjugateGradientReachesItsToleranceAndAgreesWithLdlt) {
  const Mesh input = noisy(test::icosphere(4), 0.3);
  Mesh a = input, b = input;
  ImplicitFairingParams p;
  p.dt = 20;
  auto sa = implicit_fairing(a, p, 1);
  p.solver = FairingSolver::ConjugateGradient;
  p.cg_tolerance = 1e-10;
  auto sb = implicit_fairing(b, p, 1);
  EXPECT_LT(sb.residual, 2e-10);  // Eigen stops at |r| <= tol |b|; measured again here
  EXPECT_GT(sb.solver_iterations, 0);
  EXPECT_EQ(sa.solver_iterations, 0);
  for (auto v : a.vertices()) EXPECT_LT((a.point(v) - b.point(v)).norm(), 1e-7);
  // Too few iterations: refused with the reason, the mesh unchanged.
  Mesh c = input;
  p.cg_max_iterations = 1;
  try {
    implicit_fairing(c, p, 1);
    FAIL() << "no error";
  } catch (const InvalidMesh& e) {
    EXPECT_NE(std::string(e.what()).find("conjugate gradient did not reach cg_tolerance 1e-10 in 1 iterations"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(positions_hash(c), positions_hash(input));
}

TEST(ImplicitFairing, UmbrellaStepIsTheBackwardEulerEquation) {
  // (I - dt U) x' = x, row by row: x'_i - dt (mean of x'_j - x'_i) = x_i.
  Mesh m = noisy(test::icosphere(3), 0.3);
  const Mesh before = m;
  ImplicitFairingParams p;
  p.op = FairingOperator::Umbrella;
  p.dt = 5;
  p.preserve_volume = false;
  implicit_fairing(m, p, 1);
  double worst = 0;
  for (auto v : m.vertices()) {
    Vec3 c(0, 0, 0);
    int k = 0;
    for (auto w : m.vv_range(v)) c += m.point(w), ++k;
    const Vec3 lhs = m.point(v) - 5.0 * (c / k - m.point(v));
    worst = std::max(worst, (lhs - before.point(v)).norm());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(ImplicitFairing, OpenMeshKeepsItsBoundaryAndIsolatedVerticesStay) {
  Mesh m = noisy(test::open_cylinder(48, 24), 0.3);
  auto iso = test::add_isolated_vertex(m);
  const Mesh before = m;
  ImplicitFairingParams p;
  p.dt = 20;
  auto s = implicit_fairing(m, p, 2);
  std::size_t fixed = 0;
  for (auto v : m.vertices())
    if (m.is_boundary(v) || v == iso) {
      EXPECT_EQ(m.point(v), before.point(v));
      ++fixed;
    }
  EXPECT_EQ(fixed, 2u * 48u + 1u);
  EXPECT_EQ(s.vertices_fixed, fixed);
  EXPECT_EQ(s.volume_scale, 1.0);  // no rescaling where the boundary is held
  EXPECT_LT(s.residual, kLdltResidual);
  EXPECT_TRUE(test::all_finite(m));
}

TEST(ImplicitFairing, OneAndTwoThreadsGiveIdenticalBits) {
  const Mesh input = noisy(test::icosphere(5), 0.3);
  for (auto op : {FairingOperator::Umbrella, FairingOperator::Cotangent}) {
    Mesh a = input, b = input;
    ImplicitFairingParams p;
    p.op = op;
    p.threads = 1;
    implicit_fairing(a, p, 2);
    p.threads = 2;
    implicit_fairing(b, p, 2);
    EXPECT_EQ(positions_hash(a), positions_hash(b));
    EXPECT_NE(positions_hash(a), positions_hash(input));
  }
}

TEST(ImplicitFairing, StepperKeepsTheUmbrellaFactorisation) {
  // Two steps with the kept factorisation equal two fresh one-step calls.
  const Mesh input = noisy(test::icosphere(3), 0.3);
  ImplicitFairingParams p;
  p.op = FairingOperator::Umbrella;
  Mesh a = input, b = input;
  ImplicitFairing f(a);
  f.step(a, p);
  f.step(a, p);
  implicit_fairing(b, p, 1);
  implicit_fairing(b, p, 1);
  EXPECT_EQ(positions_hash(a), positions_hash(b));
}

TEST(ImplicitFairing, BadParametersAreRefusedNamingThem) {
  Mesh m = test::icosphere(1);
  auto message = [&](ImplicitFairingParams p, int it = 1) {
    try {
      implicit_fairing(m, p, it);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.dt = 0}), "dt must be > 0 (got 0)");
  EXPECT_EQ(message({.dt = -1}), "dt must be > 0 (got -1)");
  EXPECT_EQ(message({.dt = NAN}), "dt must be > 0 (got nan)");
  EXPECT_EQ(message({.cg_tolerance = 1}), "cg_tolerance must be in (0, 1) (got 1)");
  EXPECT_EQ(message({.cg_max_iterations = 0}), "cg_max_iterations must be >= 1 (got 0)");
  EXPECT_EQ(message({}, -2), "iterations must be >= 0 (got -2)");
  EXPECT_EQ(positions_hash(m), positions_hash(test::icosphere(1)));
}

TEST(ImplicitFairing, CancelLeavesTheMeshUnchanged) {
  Mesh m = noisy(test::icosphere(4), 0.3);
  const auto h = positions_hash(m);
  for (int at : {1, 2, 3, 4}) {
    test::CancelAt cancel{at};
    EXPECT_THROW(implicit_fairing(m, {}, 1, cancel.fn()), Cancelled) << at;
    EXPECT_EQ(cancel.calls, at);
    EXPECT_EQ(positions_hash(m), h) << at;
  }
}

TEST(ImplicitFairing, DegenerateFacesAddNothingAndLeaveNoNaN) {
  // A sphere with one face collapsed to a point: its cotangents are
  // undefined, so it adds nothing to the operator; no NaN leaves the step.
  Mesh m = noisy(test::icosphere(3), 0.2);
  auto f = *m.faces().begin();
  auto h = m.halfedge_handle(f);
  auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h), c = m.to_vertex_handle(m.next_halfedge_handle(h));
  m.set_point(b, m.point(a));
  m.set_point(c, m.point(a));
  auto s = implicit_fairing(m, {}, 1);
  EXPECT_TRUE(test::all_finite(m));
  EXPECT_LT(s.residual, kLdltResidual);
}

TEST(ImplicitFairing, SeparatePartsSolveTogether) {
  // Two spheres in one mesh: the system stays positive definite (the mass
  // matrix), so isolated parts need no special case; each stays a sphere.
  Mesh m = noisy(test::icosphere(3), 0.3, 1);
  const Mesh other = noisy(test::icosphere(3), 0.3, 2);
  std::vector<Mesh::VertexHandle> vh;
  for (auto v : other.vertices()) vh.push_back(m.add_vertex(other.point(v) + Vec3(5, 0, 0)));
  for (auto f : other.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : other.fv_range(f)) c.push_back(vh[static_cast<std::size_t>(v.idx())]);
    m.add_face(c);
  }
  for (auto op : {FairingOperator::Umbrella, FairingOperator::Cotangent}) {
    Mesh r = m;
    auto s = implicit_fairing(r, {.dt = 20, .op = op}, 1);
    EXPECT_LT(s.residual, kLdltResidual);
    EXPECT_EQ(s.vertices_fixed, 0u);
    EXPECT_NEAR(signed_volume(r).volume / signed_volume(m).volume, 1.0, 1e-9);
    EXPECT_TRUE(test::all_finite(r));
  }
}
