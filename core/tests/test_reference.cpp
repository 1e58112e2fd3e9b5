// The fast step against the formula written out (core/filter/reference.cpp),
// for every option, on generated and real meshes.
//
// Tolerance: 1e-9 mean edges per vertex per step. The fast step rounds each
// weight w to a grid of 2^-50 and each w h to a grid of at most 2^-49 rho
// before adding them exactly (order-free sums), and its normaliser is at
// least 1/16 when it uses those grids (a finer grid otherwise), so its
// displacement differs from the exact one by at most about
// 16 n (rho + |d|) 2^-49, ~1e-11 mean edges for n = 100 neighbours and
// rho = 4 edges; the reference's plain sums and exp add ~1e-15 relative, the
// volume scale ~1e-12 edges on these meshes. 1e-9 leaves a margin of 100
// while any mistake in the formula moves vertices by 1e-3 edges or more.
#include "core/filter/reference.h"

#include "core/filter/bilateral.h"
#include "core/io/io.h"
#include "core/noise.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <ostream>
#include <string>

using namespace bmd;
using test::noisy;
using test::two_sheets;

namespace {



struct Shape {
  std::string name;
  std::function<Mesh()> make;
  bool small;  // the reference ball is O(n^2): only on small meshes
};

std::vector<Shape> shapes() {
  return {
      {"sphere", [] { return noisy(test::icosphere(3), 0.2); }, true},
      {"open_cylinder", [] { return noisy(test::open_cylinder(48, 12, 1.0, 2.0), 0.2); }, true},
      {"two_sheets", two_sheets, true},
      {"fandisk", [] { return load_mesh(test::data_path("benchmark/Fandisk0.3/Noisy.obj")); }, true},
      {"spot", [] { return noisy(load_mesh(test::data_path("spot.obj")), 0.2); }, true},
      {"bunny", [] { return load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj")); }, false},
  };
}

struct Option {
  std::string name;
  std::function<void(BilateralParams&, double edge)> set;
};

std::vector<Option> options() {
  return {
      {"default", [](BilateralParams&, double) {}},
      {"ball", [](BilateralParams& p, double) { p.neighbourhood = Neighbourhood::Ball; }},
      {"adaptive", [](BilateralParams& p, double) { p.adaptive = true; }},
      {"adaptive_ball",
       [](BilateralParams& p, double) {
         p.adaptive = true;
         p.neighbourhood = Neighbourhood::Ball;
       }},
      {"include_self", [](BilateralParams& p, double) { p.include_self = true; }},
      {"rings2", [](BilateralParams& p, double) { p.normal_rings = 2; }},
      {"unit_sum", [](BilateralParams& p, double) { p.normal_weighting = NormalWeighting::UnitSum; }},
      {"rings3_unit_sum",
       [](BilateralParams& p, double) {
         p.normal_rings = 3;
         p.normal_weighting = NormalWeighting::UnitSum;
       }},
      {"adaptive_gnf",  // the GNF code's sigma_s, which users compare against
       [](BilateralParams& p, double) {
         p.adaptive = true;
         p.include_self = true;
         p.normal_weighting = NormalWeighting::UnitSum;
         p.adaptive_sigma_s = AdaptiveSigmaS::WithCentreGnf;
       }},
      {"preserve_volume", [](BilateralParams& p, double) { p.preserve_volume = true; }},
      {"wide_rho", [](BilateralParams& p, double edge) { p.rho = 3 * edge; }},
      {"large_sigmas",
       [](BilateralParams& p, double edge) {
         p.sigma_c = 2 * edge;
         p.sigma_s = 0.6 * edge;
       }},
  };
}

// For ctest's test names: the case's name, not its bytes.
void PrintTo(const Shape& s, std::ostream* os) { *os << s.name; }
void PrintTo(const Option& o, std::ostream* os) { *os << o.name; }

class FastMatchesReference : public testing::TestWithParam<std::tuple<Shape, Option>> {};

TEST_P(FastMatchesReference, EveryStep) {
  const auto& [shape, option] = GetParam();
  Mesh m = shape.make();
  const double edge = mean_edge_length(m);
  BilateralParams p;
  p.sigma_c = edge;
  p.sigma_s = 0.35 * edge;
  option.set(p, edge);
  if (p.neighbourhood == Neighbourhood::Ball && !shape.small) GTEST_SKIP() << "O(n^2) reference ball on a large mesh";
  const double tolerance = 1e-9 * edge;
  // Step 2 reads the workspace's candidate lists (connected, fixed radius).
  BilateralFilter filter(m);
  for (int step = 0; step < 2; ++step) {
    const std::vector<Vec3> expected = detail::reference_step(m, p);
    const auto stats = filter.step(m, p);
    ASSERT_GT(stats.vertices_moved, m.n_vertices() / 2) << "step " << step;
    double worst = 0;
    for (auto v : m.vertices()) worst = std::max(worst, (m.point(v) - expected[v.idx()]).norm());
    EXPECT_LE(worst, tolerance) << "step " << step << ": " << worst / edge << " mean edges";
  }
}

INSTANTIATE_TEST_SUITE_P(AllOptions, FastMatchesReference, testing::Combine(testing::ValuesIn(shapes()),
                                                                              testing::ValuesIn(options())),
                         [](const auto& info) {
                           return std::get<0>(info.param).name + "_" + std::get<1>(info.param).name;
                         });

TEST(Reference, NormalsAreTheFiltersNormals) {
  // The k-ring and unit-sum normals, summed another way.
  Mesh m = noisy(test::icosphere(3), 0.2);
  for (int k : {1, 2, 3})
    for (auto w : {NormalWeighting::Area, NormalWeighting::UnitSum}) {
      const auto fast = filter_normals(m, k, w, 2), ref = detail::reference_normals(m, k, w);
      for (auto v : m.vertices()) EXPECT_NEAR((fast[v.idx()] - ref[v.idx()]).norm(), 0.0, 1e-12);
    }
}

TEST(Reference, IsTheFormulaOnATinyCase) {
  // A flat fan around vertex 0 with one neighbour raised by h: v moves up by
  // w h / (sum w), with w from the paper's two Gaussians, by hand.
  Mesh m;
  std::vector<Mesh::VertexHandle> v{m.add_vertex(Vec3(0, 0, 0))};
  const double h = 0.1;
  for (int i = 0; i < 6; ++i) {
    const double a = 2 * M_PI * i / 6;
    v.push_back(m.add_vertex(Vec3(std::cos(a), std::sin(a), i == 0 ? h : 0.0)));
  }
  for (int i = 0; i < 6; ++i) m.add_face(v[0], v[1 + i], v[1 + (i + 1) % 6]);
  BilateralParams p;
  p.sigma_c = 1;
  p.sigma_s = 0.5;
  p.rho = 1.5;
  const Vec3 n = detail::reference_normals(m, 1, NormalWeighting::Area)[0];
  double sum = 0, norm = 0;
  for (int i = 1; i <= 6; ++i) {
    const Vec3 d = m.point(v[i]);
    const double hi = OpenMesh::dot(n, d), t = d.norm();
    const double w = std::exp(-t * t / 2) * std::exp(-hi * hi / (2 * 0.25));
    sum += w * hi, norm += w;
  }
  const auto out = detail::reference_step(m, p);
  EXPECT_NEAR((out[0] - n * (sum / norm)).norm(), 0.0, 1e-15);
  EXPECT_GT(out[0][2], 0.0);
}

// One iteration of the adaptive filter as the GNF code
// (Zhang et al. 2015, BilateralMeshDenoising.cpp) runs it, written out here
// from its description, independently of core: OpenMesh's vertex normals (the
// normalised sum of unit face normals); sigma_c = the shortest incident edge;
// the neighbours grown over edges within 2 sigma_c (inclusive), the centre
// among them; sigma_s = the population standard deviation of |h| over that
// list (two passes), raised by 1e-12 when below it; plain sums of the weights.
std::vector<Vec3> gnf_iteration(const Mesh& mesh) {
  Mesh m = mesh;
  m.request_face_normals();
  m.request_vertex_normals();
  m.update_normals();
  std::vector<Vec3> out(m.n_vertices());
  for (auto v : m.vertices()) {
    const Vec3 pi = m.point(v), ni = m.normal(v);
    double sigma_c = 1e10;
    for (auto w : m.vv_range(v)) sigma_c = std::min(sigma_c, (pi - m.point(w)).norm());
    std::vector<Mesh::VertexHandle> list;
    std::vector<bool> seen(m.n_vertices(), false);
    std::vector<Mesh::VertexHandle> queue{v};
    seen[v.idx()] = true;
    for (std::size_t k = 0; k < queue.size(); ++k) {
      list.push_back(queue[k]);
      for (auto w : m.vv_range(queue[k]))
        if (!seen[w.idx()]) {
          seen[w.idx()] = true;
          if ((m.point(w) - pi).norm() <= 2 * sigma_c) queue.push_back(w);
        }
    }
    double mean = 0;
    for (auto q : list) mean += std::abs(OpenMesh::dot(m.point(q) - pi, ni));
    mean /= static_cast<double>(list.size());
    double var = 0;
    for (auto q : list) {
      const double d = std::abs(OpenMesh::dot(m.point(q) - pi, ni)) - mean;
      var += d * d;
    }
    var /= static_cast<double>(list.size());
    const double sigma_s = std::sqrt(var) < 1e-12 ? std::sqrt(var) + 1e-12 : std::sqrt(var);
    double sum = 0, norm = 0;
    for (auto q : list) {
      const double t = (pi - m.point(q)).norm(), h = OpenMesh::dot(m.point(q) - pi, ni);
      const double w = std::exp(-0.5 * t * t / (sigma_c * sigma_c)) * std::exp(-0.5 * h * h / (sigma_s * sigma_s));
      sum += w * h;
      norm += w;
    }
    out[v.idx()] = pi + ni * (sum / norm);
  }
  return out;
}

double diagonal(const Mesh& m) {
  Vec3 lo = m.point(m.vertex_handle(0)), hi = lo;
  for (auto v : m.vertices()) lo.minimize(m.point(v)), hi.maximize(m.point(v));
  return (hi - lo).norm();
}

}  // namespace

namespace {

// A unit grid with every other row raised by 0.25: along x, neighbours lie at
// exactly 1 and 2 = 2 sigma_c, where the GNF code's inclusive test decides.
Mesh ridge_grid() {
  Mesh m = test::plane(20, 20.0);
  for (auto v : m.vertices()) {
    Vec3 p = m.point(v);
    p[2] = std::fmod(p[1], 2.0) == 1.0 ? 0.25 : 0.0;
    m.set_point(v, p);
  }
  return m;
}

}  // namespace

// bmd with the GNF options follows that code to 1e-12 of the bounding-box
// diagonal over 5 iterations; with bmd's own sigma_s it does not (so the test
// can tell). Float32-exact input, as OpenMesh's OBJ reader would give that code.
// The ridge grid holds neighbours at exactly 2 sigma_c, which the GNF options
// count in as that code does.
TEST(Reference, GnfOptionsReproduceTheGnfCode) {
  for (const std::string name : {"sphere", "fandisk", "ridge"}) {
    Mesh m = name == "sphere"  ? noisy(test::icosphere(3), 0.2)
             : name == "ridge" ? ridge_grid()
                               : load_mesh(test::data_path("benchmark/Fandisk0.3/Noisy.obj"));
    std::vector<Vec3> p = positions(m);
    for (Vec3& x : p)
      for (int k = 0; k < 3; ++k) x[k] = static_cast<float>(x[k]);
    set_positions(m, p);
    Mesh gnf = m;
    for (int i = 0; i < 5; ++i) set_positions(gnf, gnf_iteration(gnf));
    BilateralParams params;
    params.adaptive = true;
    params.include_self = true;
    params.normal_weighting = NormalWeighting::UnitSum;
    Mesh own = m;
    bilateral_denoise(own, params, 5);
    params.adaptive_sigma_s = AdaptiveSigmaS::WithCentreGnf;
    bilateral_denoise(m, params, 5);
    const double diag = diagonal(gnf);
    double worst = 0, worst_own = 0;
    for (auto v : m.vertices()) {
      worst = std::max(worst, (m.point(v) - gnf.point(v)).norm());
      worst_own = std::max(worst_own, (own.point(v) - gnf.point(v)).norm());
    }
    EXPECT_LE(worst / diag, 1e-12) << name;
    EXPECT_GT(worst_own / diag, 1e-6) << name;
    std::cout << name << ": GNF option " << worst / diag << ", bmd's sigma_s " << worst_own / diag
              << " of the diagonal\n";
  }
}
