// The bilateral filter of Fleishman, Drori and Cohen-Or (2003), literally.
// Model units. For every vertex v with unit normal n, over its neighbours q:
//
//   t = |q - v|,  h = <n, q - v>
//   w = exp(-t^2 / 2 sigma_c^2) * exp(-h^2 / 2 sigma_s^2)
//   v' = v + n * sum(w h) / sum(w)
//
// all from the positions before the step (the paper's DenoisePoint), with
// the options of BilateralParams (bilateral.h) each written where it acts. The fast step computes the same
// with other sums (filter/kernels.h); tests compare the two.
#include "core/filter/reference.h"

#include "core/errors.h"
#include "core/filter/neighbourhood.h"
#include "core/filter/normals.h"
#include "core/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace bmd::detail {
namespace {

Vec3 at(const Mesh& m, int i) { return m.point(Mesh::VertexHandle(i)); }

// The face normal: |cross| = twice the area, so the sum of these is the area
// weighting; UnitSum counts every face alike.
Vec3 face_normal(const Mesh& m, Mesh::FaceHandle f, NormalWeighting weighting) {
  std::vector<Vec3> c;
  for (auto v : m.fv_range(f)) c.push_back(m.point(v));
  Vec3 fn = OpenMesh::cross(c[1] - c[0], c[2] - c[0]);
  if (weighting == NormalWeighting::UnitSum) fn = fn.norm() > 0 ? fn / fn.norm() : Vec3(0, 0, 0);
  return fn;
}

Vec3 unit_or_zero(const Vec3& s) {
  const double l = s.norm();
  return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
}

// The vertices within k edges of v.
std::vector<int> k_ring(const Mesh& m, Mesh::VertexHandle v, int k) {
  std::set<int> ring{v.idx()}, frontier{v.idx()};
  for (int r = 0; r < k; ++r) {
    std::set<int> next;
    for (int u : frontier)
      for (auto w : m.vv_range(Mesh::VertexHandle(u)))
        if (ring.insert(w.idx()).second) next.insert(w.idx());
    frontier = next;
  }
  return {ring.begin(), ring.end()};
}

// The neighbours of v within rho: connected (grown over edges without
// leaving the ball) or every other surface vertex in the ball. t^2 is
// computed as the fast step does, so that a vertex at the very edge of the
// ball is in or out in both.
std::vector<int> neighbours(const Mesh& m, Mesh::VertexHandle v, double rho, Neighbourhood kind, bool inclusive) {
  const double rho2 = ball_radius2(rho, inclusive);  // <= rho under the GNF options (neighbourhood.h)
  auto within = [&](int q) { return (at(m, q) - m.point(v)).sqrnorm() < rho2; };
  std::vector<int> out;
  if (kind == Neighbourhood::Connected) {
    const int seed[] = {v.idx()};
    out = grow_connected(m, seed, within);
    out.erase(out.begin());  // v itself
  } else {
    for (auto q : m.vertices())
      if (q != v && !m.is_isolated(q) && within(q.idx())) out.push_back(q.idx());
  }
  return out;
}

// Adaptive sigma_c: the shortest edge at v (0 if none).
double shortest_edge(const Mesh& m, Mesh::VertexHandle v) {
  double s = std::numeric_limits<double>::infinity();
  for (auto q : m.vv_range(v)) s = std::min(s, (m.point(q) - m.point(v)).norm());
  return std::isfinite(s) ? s : 0;
}

}  // namespace

std::vector<Vec3> reference_normals(const Mesh& m, int rings, NormalWeighting weighting) {
  std::vector<Vec3> n(m.n_vertices(), Vec3(0, 0, 0));
  for (auto v : m.vertices()) {
    if (rings <= 1 && weighting == NormalWeighting::Area) {
      n[v.idx()] = area_normal(m, v);  // the one definition (filter/normals.h)
      continue;
    }
    // The faces incident to the k-ring, each once.
    std::set<int> faces;
    for (int u : k_ring(m, v, rings - 1))
      for (auto f : m.vf_range(Mesh::VertexHandle(u))) faces.insert(f.idx());
    Vec3 s(0, 0, 0);
    for (int f : faces) s += face_normal(m, Mesh::FaceHandle(f), weighting);
    n[v.idx()] = unit_or_zero(s);
  }
  return n;
}

std::vector<Vec3> reference_step(const Mesh& m, const BilateralParams& p) {
  if (p.normal_rings < 1) throw InvalidArgument("normal rings must be >= 1");
  if (!p.adaptive && !(p.sigma_c > 0 && p.sigma_s > 0)) throw InvalidArgument("sigma_c and sigma_s must be > 0");
  const std::vector<Vec3> normal = reference_normals(m, p.normal_rings, p.normal_weighting);
  std::vector<Vec3> out = positions(m);
  for (auto v : m.vertices()) {
    const Vec3 x = m.point(v), n = normal[v.idx()];
    // Vertices without a surface, a normal or a finite position stay.
    if (m.is_isolated(v) || n.sqrnorm() == 0) continue;
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) continue;
    double sigma_c = p.sigma_c, sigma_s = p.sigma_s, rho = p.rho > 0 ? p.rho : 2 * p.sigma_c;
    if (p.adaptive) {  // sigma_c = the shortest edge at v, rho = 2 sigma_c
      sigma_c = shortest_edge(m, v);
      rho = 2 * sigma_c;
      if (!(sigma_c > 0)) continue;
    }
    const std::vector<int> q = neighbours(m, v, rho, p.neighbourhood, gnf_inclusive(p));
    std::vector<double> t(q.size()), h(q.size());
    for (std::size_t i = 0; i < q.size(); ++i) {
      t[i] = (at(m, q[i]) - x).norm();
      h[i] = OpenMesh::dot(n, at(m, q[i]) - x);
    }
    if (q.empty()) continue;
    if (p.adaptive) {  // sigma_s = the standard deviation of |h| over the neighbourhood
      // GNF: over the neighbours and the centre, whose |h| is 0 (bilateral.h).
      const bool gnf = p.adaptive_sigma_s == AdaptiveSigmaS::WithCentreGnf;
      const double count = static_cast<double>(q.size()) + (gnf ? 1 : 0);
      double m1 = 0, m2 = 0;
      for (double hi : h) m1 += std::abs(hi), m2 += hi * hi;
      m1 /= count;
      m2 /= count;
      sigma_s = std::sqrt(std::max(0.0, m2 - m1 * m1));
      if (gnf && sigma_s < 1e-12) sigma_s += 1e-12;  // that code's floor
      if (!(sigma_s > 0)) continue;
    }
    double sum = 0, norm = 0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      // w = exp(-t^2 / 2 sigma_c^2) * exp(-h^2 / 2 sigma_s^2), as one exp. A weight
      // below e^-700 (1e-304) counts as 0, as in the fast step: a vertex whose
      // neighbours all weigh that little has none, rather than a displacement
      // normalised from subnormal numbers.
      const double x = -t[i] * t[i] / (2 * sigma_c * sigma_c) - h[i] * h[i] / (2 * sigma_s * sigma_s);
      const double w = x < -700 ? 0.0 : std::exp(x);
      sum += w * h[i];
      norm += w;
    }
    if (p.include_self) norm += 1;  // v itself: t = 0, h = 0, weight 1
    if (!(norm > 0) || !std::isfinite(sum / norm)) continue;
    out[v.idx()] = x + n * (sum / norm);
  }
  if (p.preserve_volume) {  // scale about the centroid by (V0 / V)^(1/3)
    Mesh moved = m;
    set_positions(moved, out);
    restore_volume(moved, signed_volume(m).volume);
    out = positions(moved);
  }
  return out;
}

}  // namespace bmd::detail
