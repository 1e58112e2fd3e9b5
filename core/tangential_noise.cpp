// The tangential jitter of the vertices (tangential_noise.h).
#include "core/tangential_noise.h"

#include "core/filter/bilateral.h"
#include "core/random.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace bmd {

namespace {

// Per vertex: (mean of the neighbours' values - its own), projected onto its
// tangent plane; zero for a vertex without neighbours.
std::vector<Vec3> tangential_umbrella(const Mesh& m, const std::vector<Vec3>& n, const std::vector<Vec3>& field) {
  std::vector<Vec3> out(m.n_vertices(), Vec3(0, 0, 0));
  for (auto v : m.vertices()) {
    Vec3 sum(0, 0, 0);
    int k = 0;
    for (auto q : m.vv_range(v)) sum += field[std::size_t(q.idx())], ++k;
    if (k == 0) continue;
    const std::size_t i = std::size_t(v.idx());
    const Vec3 u = sum / double(k) - field[i];
    out[i] = u - n[i] * (u | n[i]);
  }
  return out;
}

double median(std::vector<double>& x) {
  const auto mid = x.begin() + std::ptrdiff_t(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

}  // namespace

double tangential_noise_level(const Mesh& mesh) {
  const std::vector<Vec3> n = filter_normals(mesh, 1, NormalWeighting::Area, 1);
  std::vector<Vec3> x(mesh.n_vertices()), white(mesh.n_vertices());
  detail::Rng rng{12345};
  for (auto v : mesh.vertices()) {
    const std::size_t i = std::size_t(v.idx());
    x[i] = mesh.point(v);
    const Vec3 r(rng.gaussian(), rng.gaussian(), rng.gaussian());
    white[i] = r - n[i] * (r | n[i]);  // unit variance on each tangential axis
  }
  const std::vector<Vec3> data = tangential_umbrella(mesh, n, tangential_umbrella(mesh, n, x));
  const std::vector<Vec3> calib = tangential_umbrella(mesh, n, tangential_umbrella(mesh, n, white));
  std::vector<double> a, b;
  for (auto v : mesh.vertices()) {
    const std::size_t i = std::size_t(v.idx());
    if (mesh.is_isolated(v) || mesh.is_boundary(v) || n[i].sqrnorm() == 0) continue;
    if (!std::isfinite(data[i].sqrnorm())) continue;  // a point or normal that is not finite
    a.push_back(data[i].sqrnorm());
    b.push_back(calib[i].sqrnorm());
  }
  if (a.empty()) return 0;
  const double c = median(b);
  return c > 0 ? std::sqrt(median(a) / c) : 0;
}

}  // namespace bmd
