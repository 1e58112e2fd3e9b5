// Impulses set back onto the surface (despike.h).
#include "core/eval/despike.h"

#include "core/errors.h"
#include "core/height_field.h"
#include "core/parallel.h"
#include "core/smoothing/common.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace bmd {

namespace {

// Fewest ring vertices a fit keeps: the quadric's 6 terms and 4 degrees of
// freedom (as the noise level's patches).
constexpr std::size_t kMinRing = 10;
// A ring with more than this share set aside is across a feature (a corner
// of a CAD part), not around impulses: its vertex is not judged (the noise
// level's patches draw the same line).
constexpr double kMaxSetAside = 0.3;
struct Scratch {
  std::vector<int> mark;  // per vertex: the last centre that took it into its ring
  std::vector<int> ring;
  std::vector<Vec3> pts, sub;
  std::vector<char> kept;
  std::vector<double> res, all, dev;
};

// How much v's faces bend against their neighbours across the link (the
// edge of each face opposite v), with v at `at`: the sum of 1 - cos of those
// dihedral angles. An impulse tilts its faces against the ring around them;
// at a cube's corner they lie in the planes of the faces across the link.
double link_bend(const std::vector<Vec3>& x, const detail::Adjacency& a, int v, const Vec3& at) {
  auto pos = [&](int w) { return w == v ? at : x[std::size_t(w)]; };
  auto normal = [&](const std::array<int, 3>& c) {
    const Vec3 n = OpenMesh::cross(pos(c[1]) - pos(c[0]), pos(c[2]) - pos(c[0]));
    const double l = n.norm();
    return l > 0 ? n / l : Vec3(0, 0, 0);
  };
  double bend = 0;
  for (int k = a.vf_off[std::size_t(v)]; k < a.vf_off[std::size_t(v) + 1]; ++k) {
    const int f = a.vf[std::size_t(k)];
    const auto& c = a.faces[std::size_t(f)];
    const int i = c[0] == v ? 0 : c[1] == v ? 1 : 2;
    const int p = c[std::size_t((i + 1) % 3)], q = c[std::size_t((i + 2) % 3)];
    for (int m = a.vf_off[std::size_t(p)]; m < a.vf_off[std::size_t(p) + 1]; ++m) {
      const int g = a.vf[std::size_t(m)];
      const auto& d = a.faces[std::size_t(g)];
      if (g == f || (d[0] != q && d[1] != q && d[2] != q)) continue;
      bend += 1 - OpenMesh::dot(normal(c), normal(d));
      break;
    }
  }
  return bend;
}

// The residual of vertex v against its ring's clipped quadric and the bar it
// is held to; false when the ring cannot be fitted (the vertex then stays).
bool judge(const std::vector<Vec3>& x, const detail::Adjacency& a, int v, double sigma, double clip, double floor,
           Scratch& s, double& residual, double& bar, Vec3& normal) {
  s.ring.clear();
  s.mark[std::size_t(v)] = v;
  auto take = [&](int w) {
    if (s.mark[std::size_t(w)] == v) return;
    s.mark[std::size_t(w)] = v;
    s.ring.push_back(w);
  };
  for (int j = a.vv_off[std::size_t(v)]; j < a.vv_off[std::size_t(v) + 1]; ++j) take(a.vv[std::size_t(j)]);
  const std::size_t first = s.ring.size();
  for (std::size_t k = 0; k < first; ++k) {
    const int w = s.ring[k];
    for (int j = a.vv_off[std::size_t(w)]; j < a.vv_off[std::size_t(w) + 1]; ++j) take(a.vv[std::size_t(j)]);
  }
  const std::size_t n = s.ring.size();
  if (n < kMinRing) return false;
  s.pts.clear();
  for (int w : s.ring) s.pts.push_back(x[std::size_t(w)]);
  s.pts.push_back(x[std::size_t(v)]);  // evaluated, never fitted
  s.kept.assign(n, 1);
  for (int pass = 0; pass < 11; ++pass) {
    s.sub.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (s.kept[k]) s.sub.push_back(s.pts[k]);
    if (s.sub.size() < kMinRing || !detail::fit_height_field(s.sub, 6, s.res, s.pts, &s.all, &normal)) return false;
    if (pass == 0) {
      // A least-squares fit is pulled by every impulse in the ring: the
      // first refit keeps the share that fits best (all but what a ring may
      // set aside), and the bar comes from fits the impulses no longer pull.
      s.dev.assign(n, 0);
      for (std::size_t k = 0; k < n; ++k) s.dev[k] = std::abs(s.all[k]);
      const auto t = std::size_t(std::ceil((1 - kMaxSetAside) * double(n))) - 1;
      std::nth_element(s.dev.begin(), s.dev.begin() + std::ptrdiff_t(t), s.dev.end());
      for (std::size_t k = 0; k < n; ++k) s.kept[k] = std::abs(s.all[k]) <= s.dev[t];
      continue;
    }
    s.dev.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (s.kept[k]) s.dev.push_back(std::abs(s.all[k]));
    const std::size_t h = s.dev.size() / 2;
    std::nth_element(s.dev.begin(), s.dev.begin() + std::ptrdiff_t(h), s.dev.end());
    bar = std::max(floor, clip * std::max(sigma, 1.4826 * s.dev[h]));
    residual = s.all[n];
    bool changed = false;
    for (std::size_t k = 0; k < n; ++k) {
      const bool in = std::abs(s.all[k]) <= bar;
      if (in != bool(s.kept[k])) s.kept[k] = in, changed = true;
    }
    if (!changed) break;
  }
  const auto kept = std::size_t(std::count(s.kept.begin(), s.kept.end(), char(1)));
  return double(n - kept) <= kMaxSetAside * double(n);
}

}  // namespace

DespikeResult despike(const Mesh& mesh, const DespikeParams& params) {
  if (!(params.sigma >= 0) || !std::isfinite(params.sigma))
    throw InvalidArgument("despike: sigma must be a finite number >= 0 (got " + std::to_string(params.sigma) + ")");
  if (!(params.clip > 0) || !std::isfinite(params.clip))
    throw InvalidArgument("despike: clip must be a finite number > 0 (got " + std::to_string(params.clip) + ")");
  DespikeResult out;
  const std::vector<Vec3> x = positions(mesh);
  out.positions = x;
  if (mesh.n_faces() == 0) return out;
  const detail::Adjacency a = detail::build_adjacency(mesh);
  // Neither rounding on a bulk of exactly zero nor a quadric's misfit on a
  // clean curved surface is an impulse (header).
  const double floor = 0.01 * mean_edge_length(mesh);
  const int threads = detail::resolve_threads(params.threads);
  std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
  for (Scratch& s : scratch) s.mark.assign(x.size(), -1);
  std::vector<char> moved(x.size(), 0);
  detail::parallel_chunks(x.size(), threads, nullptr, [&](std::size_t b, std::size_t e, int worker) {
    Scratch& s = scratch[std::size_t(worker)];
    for (std::size_t v = b; v < e; ++v) {
      if (a.isolated[v]) continue;
      double r = 0, bar = 0;
      Vec3 n;
      if (!judge(x, a, int(v), params.sigma, params.clip, floor, s, r, bar, n) || !(std::abs(r) > bar)) continue;
      const Vec3 fitted = x[v] - r * n;
      if (!(link_bend(x, a, int(v), fitted) < link_bend(x, a, int(v), x[v]))) continue;
      out.positions[v] = fitted;
      moved[v] = 1;
    }
  });
  out.moved = std::size_t(std::count(moved.begin(), moved.end(), char(1)));
  return out;
}

}  // namespace bmd
