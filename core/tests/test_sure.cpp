// SURE (sure.h): on generated shapes with known Gaussian noise along the
// normals, its estimate of the mean squared error matches the true one, and
// it ranks results the way the true error does.
#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/methods/methods.h"
#include "core/noise.h"
#include "core/eval/sure.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

using namespace bmd;

namespace {

// Mean squared distance along the input's normals between `m` and the clean
// mesh: what SURE estimates.
double true_mse(const Mesh& m, const Mesh& clean, const std::vector<Vec3>& n0) {
  double s = 0;
  for (std::size_t i = 0; i < clean.n_vertices(); ++i) {
    const Vec3 d = Vec3(m.point(Mesh::VertexHandle(int(i)))) - Vec3(clean.point(Mesh::VertexHandle(int(i))));
    const double h = OpenMesh::dot(d, n0[i]);
    s += h * h;
  }
  return s / double(clean.n_vertices());
}

struct Curves {
  std::vector<double> truth, sure;
};

// `steps` steps of a registry method on a noisy copy of `clean`, with SURE
// and the true error after each.
Curves run(const Mesh& clean, const std::string& method, const std::string& options, double sigma_edges,
           std::uint64_t seed, int steps) {
  Mesh in = clean;
  NoiseParams np;
  np.sigma = sigma_edges;
  np.seed = seed;
  const NoiseStats ns = add_noise(in, np);
  const auto n0 = filter_normals(in, 1, NormalWeighting::Area, 1);
  const SureEstimator sure(in, ns.sigma_model, 2, seed + 100);
  MethodSettings s(bmd::method(method));
  apply_options(s, options);
  std::vector<Mesh> runs(3, in);
  sure.perturb(runs[1], 0);
  sure.perturb(runs[2], 1);
  std::vector<std::unique_ptr<MethodStepper>> st;
  for (Mesh& r : runs) st.push_back(s.method()->make(r, s, {}));
  const Mesh* pert[2] = {&runs[1], &runs[2]};
  Curves c;
  for (int it = 0; it <= steps; ++it) {
    if (it > 0)
      for (std::size_t k = 0; k < 3; ++k) st[k]->step(runs[k], {}, true, 1);
    c.truth.push_back(true_mse(runs[0], clean, n0));
    c.sure.push_back(sure.evaluate(runs[0], pert).mse);
  }
  return c;
}

}  // namespace

TEST(Sure, MatchesTheTrueErrorOfALinearFilterOnASphere) {
  // The Laplacian is linear: SURE is unbiased for it; over seeds the mean
  // of SURE falls within 5 % of the mean true error at every step.
  const Mesh clean = test::icosphere(4);
  std::vector<double> t(7, 0.0), s(7, 0.0);
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Curves c = run(clean, "laplacian", "", 0.2, seed, 6);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] += c.truth[i], s[i] += c.sure[i];
  }
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(s[i] / t[i], 1.0, 0.05) << "iteration " << i;
}

TEST(Sure, FollowsTheBilateralFilterOnACube) {
  // Nonlinear: within 10 % of the truth after each step, one seed.
  const Mesh clean = test::cube(24);
  const Curves c = run(clean, "bilateral", "sigma-c-edges=1.5,sigma-s-edges=0.3", 0.2, 3, 5);
  for (std::size_t i = 0; i < c.truth.size(); ++i)
    EXPECT_NEAR(c.sure[i] / c.truth[i], 1.0, 0.10) << "iteration " << i;
}

TEST(Sure, RanksTwoMethodsAsTheTrueErrorDoes) {
  // Three light Laplacian steps against Taubin's: SURE orders them as the truth.
  const Mesh clean = test::icosphere(4);
  const Curves a = run(clean, "laplacian", "", 0.2, 5, 3);
  const Curves b = run(clean, "taubin", "", 0.2, 5, 3);
  EXPECT_EQ(a.sure.back() < b.sure.back(), a.truth.back() < b.truth.back());
}

TEST(Sure, BadArgumentsAreRefused) {
  const Mesh m = test::icosphere(2);
  EXPECT_THROW(SureEstimator(m, 0.0), InvalidArgument);
  EXPECT_THROW(SureEstimator(m, std::nan("")), InvalidArgument);
  EXPECT_THROW(SureEstimator(m, 0.1, 0), InvalidArgument);
  const SureEstimator s(m, 0.1);
  Mesh other = test::icosphere(1);
  EXPECT_THROW(s.perturb(other, 0), InvalidArgument);
  Mesh copy = m;
  EXPECT_THROW(s.perturb(copy, 2), InvalidArgument);
  const Mesh* one[1] = {&m};
  EXPECT_THROW(s.evaluate(m, one), InvalidArgument);  // two probes, one result
}
