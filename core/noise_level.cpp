#include "noise_level.h"

#include "errors.h"
#include "height_field.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace bmd {
namespace {

using detail::fit_height_field;
using detail::pca_normal;
using detail::Residual;

// The whole-mesh estimate's fits (header): a quadric tells the patches across
// features, a cubic jet over the same vertices measures the noise.
constexpr int kSelectTerms = 6, kMeasureTerms = 10;
static_assert(kNoisePatchMinVertices >= kMeasureTerms + 4);
// Patches whose RSS lies beyond this many standard normal deviates of the
// chi-square (99.87 %) are taken as across a feature.
constexpr double kRejectZ = 3.0;
// A pick's residuals further than this many robust sigmas from their median
// are outliers: beyond 4 sigma a Gaussian leaves 6e-5 of its mass, and the
// MAD's own scatter (about 20 % on a pick) seldom brings the bar below 3.
constexpr double kClip = 4.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Wilson & Hilferty (1931): the p-quantile of chi-square with nu degrees of
// freedom, z = the standard normal's p-quantile. z = 0 gives the median.
double chi2_quantile(double nu, double z) {
  const double a = 2.0 / (9.0 * nu);
  const double c = 1.0 - a + z * std::sqrt(a);
  return nu * c * c * c;
}

// Median of v (reordered); v not empty.
double median(std::vector<double>& v) {
  const std::size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double hi = v[h];
  if (n % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h));
  return 0.5 * (lo + hi);
}

// One patch of the whole-mesh estimate.
struct Patch {
  double rss = 0;  // the quadric's, which selects
  int dof = 0;     // 0: no fit
  double jet_rss = 0;  // the cubic's, which measures
  int jet_dof = 0;
  std::vector<Vec3> pts;  // relative to the centre (for the RMS pass)
};

// Per-thread scratch: marks by search id, so no clearing between patches.
struct alignas(64) Scratch {
  std::vector<std::uint32_t> mark;
  std::uint32_t id = 0;
  std::vector<int> queue;
  std::vector<Vec3> pts;
  std::vector<double> res;
};

// The patch around vertex `centre`: the vertices within `radius` of it in
// the tangent plane (a cylinder, not a ball: a ball would cut off the
// vertices that the noise moved furthest along the normal and so read the
// noise low, by 1.5 % at 0.3 mean edges), found among those reached over edges
// inside a ball of kBallFactor * radius.
constexpr double kBallFactor = 1.5;

// Grown over OpenMesh's own halfedges (outgoing, in circulation order): a few
// thousand patches do not pay for a whole-mesh adjacency (1.5 s at 8.9M
// vertices).
Patch fit_patch(const Mesh& mesh, int centre, double radius, Scratch& s) {
  const Vec3 c = mesh.point(Mesh::VertexHandle(centre));
  const double b2 = kBallFactor * kBallFactor * radius * radius;
  const std::uint32_t id = ++s.id;  // 2^32 patches per thread: no wrap in practice
  s.queue.assign(1, centre);
  s.mark[static_cast<std::size_t>(centre)] = id;
  s.pts.clear();
  for (std::size_t qi = 0; qi < s.queue.size(); ++qi) {
    const int v = s.queue[qi];
    s.pts.push_back(mesh.point(Mesh::VertexHandle(v)) - c);
    for (auto h : mesh.voh_range(Mesh::VertexHandle(v))) {
      const int q = mesh.to_vertex_handle(h).idx();
      if (s.mark[static_cast<std::size_t>(q)] == id) continue;
      s.mark[static_cast<std::size_t>(q)] = id;
      if ((mesh.point(Mesh::VertexHandle(q)) - c).sqrnorm() < b2) s.queue.push_back(q);
    }
  }
  Patch p;
  Vec3 n;
  if (!pca_normal(s.pts, n)) return p;
  const double r2 = radius * radius;
  std::erase_if(s.pts, [&](const Vec3& d) {
    const double h = OpenMesh::dot(n, d);
    return d.sqrnorm() - h * h >= r2;
  });
  if (s.pts.size() < kNoisePatchMinVertices ||
      !fit_height_field(s.pts, kMeasureTerms, s.res, {}, nullptr, nullptr, Residual::Normal))
    return p;
  for (double r : s.res) p.jet_rss += r * r;
  if (!fit_height_field(s.pts, kSelectTerms, s.res)) return p;
  for (double r : s.res) p.rss += r * r;
  p.dof = static_cast<int>(s.pts.size()) - kSelectTerms;
  p.jet_dof = static_cast<int>(s.pts.size()) - kMeasureTerms;
  p.pts = s.pts;
  return p;
}

// The patch's noise energy, impulses included, against the robust level s2
// (header: rms): residuals beyond kClip sigmas (or kClip times the
// residuals' own robust spread, when larger) are set aside and the
// cubic jet refitted on the rest (residuals along the normal, as sigma's),
// until none is set aside; all residuals are then taken against that fit.
// NaN when the rest still fits worse than the chi-square's 3-sigma point at
// s2, or when more than kMaxImpulses of the vertices were set aside (a
// feature, not impulses).
constexpr double kMaxImpulses = 0.3;
double patch_energy(const Patch& p, double s2) {
  const std::size_t k = p.pts.size();
  std::vector<char> kept(k, 1);
  std::vector<Vec3> sub;
  std::vector<double> res, all(k);
  for (int pass = 0; pass < 10; ++pass) {
    sub.clear();
    for (std::size_t i = 0; i < k; ++i)
      if (kept[i]) sub.push_back(p.pts[i]);
    if (sub.size() < kNoisePatchMinVertices ||
        !fit_height_field(sub, kMeasureTerms, res, p.pts, &all, nullptr, Residual::Normal))
      return kNaN;
    // The bar: kClip sigmas, or kClip robust spreads of this fit's residuals
    // where the fit is still pulled by impulses (they would hide under s2).
    std::vector<double> dev;
    for (std::size_t i = 0; i < k; ++i)
      if (kept[i]) dev.push_back(std::abs(all[i]));
    const double spread = 1.4826 * median(dev);
    const double bar2 = kClip * kClip * std::max(s2, spread * spread);
    bool changed = false;
    for (std::size_t i = 0; i < k; ++i) {
      const bool in = all[i] * all[i] <= bar2;
      if (in != bool(kept[i])) kept[i] = in, changed = true;
    }
    if (!changed) break;
  }
  std::size_t n_kept = 0;
  double rss_kept = 0, rss_all = 0;
  for (std::size_t i = 0; i < k; ++i) {
    rss_all += all[i] * all[i];
    if (kept[i]) rss_kept += all[i] * all[i], ++n_kept;
  }
  if (double(k - n_kept) > kMaxImpulses * double(k) || n_kept < kNoisePatchMinVertices) return kNaN;
  if (rss_kept > s2 * chi2_quantile(double(n_kept) - kMeasureTerms, kRejectZ)) return kNaN;
  return rss_all / double(k - kMeasureTerms);
}

// The median combination with rejection of patches across features (header):
// the quadric's RSS decides which patches are kept, the median of the cubic's
// over them is sigma^2. Returns sigma^2 and the number of patches kept; NaN,
// 0 for none.
std::pair<double, std::size_t> combine(const std::vector<Patch>& patches) {
  std::vector<double> t;
  std::vector<char> kept(patches.size(), 0);
  for (std::size_t i = 0; i < patches.size(); ++i)
    if (patches[i].dof > 0) kept[i] = 1;
  double s2 = std::numeric_limits<double>::quiet_NaN();
  for (;;) {
    t.clear();
    for (std::size_t i = 0; i < patches.size(); ++i)
      if (kept[i]) t.push_back(patches[i].rss / chi2_quantile(patches[i].dof, 0.0));
    if (t.empty()) return {std::numeric_limits<double>::quiet_NaN(), 0};
    const std::size_t used = t.size();
    s2 = median(t);
    // Each drop lowers the median and so the bar: the kept set only shrinks,
    // and the loop ends when a pass drops nothing.
    std::size_t dropped = 0;
    for (std::size_t i = 0; i < patches.size(); ++i)
      if (kept[i] && patches[i].rss > s2 * chi2_quantile(patches[i].dof, kRejectZ)) kept[i] = 0, ++dropped;
    if (dropped == 0) {
      t.clear();
      for (std::size_t i = 0; i < patches.size(); ++i)
        if (kept[i]) t.push_back(patches[i].jet_rss / chi2_quantile(patches[i].jet_dof, 0.0));
      return {median(t), used};
    }
  }
}

}  // namespace

NoiseLevel estimate_noise_level(const Mesh& mesh, const NoiseLevelParams& params) {
  if (!(params.patch_radius_edges > 0) || !std::isfinite(params.patch_radius_edges))
    throw InvalidArgument("noise level: patch radius must be a positive number of mean edges (got " +
                          std::to_string(params.patch_radius_edges) + ")");
  if (params.max_patches < 1)
    throw InvalidArgument("noise level: max patches must be at least 1 (got " + std::to_string(params.max_patches) + ")");
  if (params.threads < 0)
    throw InvalidArgument("noise level: threads must be >= 0 (got " + std::to_string(params.threads) + ")");
  if (mesh.n_faces() == 0) throw InvalidMesh("noise level: the mesh has no face");
  NoiseLevel out;
  out.mean_edge = mean_edge_length(mesh);
  if (!(out.mean_edge > 0) || !std::isfinite(out.mean_edge))
    throw InvalidMesh("noise level: the mesh has no edge of non-zero length");

  std::vector<int> candidates;
  for (auto v : mesh.vertices())
    if (!mesh.is_isolated(v)) candidates.push_back(v.idx());
  // Evenly spaced: the middle of each of `count` equal runs of candidates.
  const std::size_t n = candidates.size(), count = std::min(n, static_cast<std::size_t>(params.max_patches));
  std::vector<int> centres(count);
  for (std::size_t j = 0; j < count; ++j) centres[j] = candidates[(2 * j + 1) * n / (2 * count)];
  out.patches = count;

  const double radius = params.patch_radius_edges * out.mean_edge;
  const int threads = detail::resolve_threads(params.threads);
  std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
  for (auto& s : scratch) s.mark.assign(mesh.n_vertices(), 0);
  // Each patch's result lands in its own slot and is combined serially below:
  // the same for any thread count.
  std::vector<Patch> patches(count);
  detail::parallel_chunks(count, threads, nullptr, [&](std::size_t b, std::size_t e, int worker) {
    Scratch& s = scratch[static_cast<std::size_t>(worker)];
    for (std::size_t j = b; j < e; ++j) patches[j] = fit_patch(mesh, centres[j], radius, s);
  });

  const auto [s2, used] = combine(patches);
  out.patches_used = used;
  out.sigma = std::sqrt(s2);
  out.sigma_edges = out.sigma / out.mean_edge;
  // The RMS: the mean energy over the patches that fit once impulses are set
  // aside (serial, in patch order: the same bits for any thread count).
  out.rms = out.sigma;
  if (s2 >= 0) {
    // A floor for a bulk of exactly zero (a CAD part with impulses only:
    // most patches fit to rounding), so that the impulses are set aside.
    const double floor = 1e-6 * out.mean_edge;
    std::vector<double> es;
    for (const Patch& p : patches) {
      if (p.dof <= 0) continue;
      const double e = patch_energy(p, std::max(s2, floor * floor));
      if (std::isfinite(e)) es.push_back(e);
    }
    if (!es.empty()) out.rms = std::max(out.sigma, std::sqrt(median(es)));
  }
  out.rms_edges = out.rms / out.mean_edge;
  return out;
}

std::optional<NoiseLevel> measured_noise_level(const Mesh& mesh, const NoiseLevelParams& params) {
  try {
    NoiseLevel nl = estimate_noise_level(mesh, params);
    if (nl.sigma >= 0) return nl;  // not NaN: some patch could be fitted
  } catch (const InvalidMesh&) {
  }
  return std::nullopt;
}

PickNoiseLevel pick_noise_level(const Mesh& mesh, const EstimatedParams& pick) {
  PickNoiseLevel out;
  out.vertices = pick.vertices.size();
  out.few_vertices = out.vertices < 8;
  std::vector<Vec3> pts;
  pts.reserve(out.vertices);
  for (int v : pick.vertices) {
    if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
      throw InvalidArgument("noise level: pick vertex " + std::to_string(v) + " out of range (mesh has " +
                            std::to_string(mesh.n_vertices()) + " vertices)");
    pts.push_back(mesh.point(Mesh::VertexHandle(v)));
  }
  const int terms = out.vertices >= 8 ? 6 : 3;
  std::vector<double> res;
  if (out.vertices < 4 || !fit_height_field(pts, terms, res)) return out;
  auto rss_of = [](const std::vector<double>& r) {
    double sum = 0;
    for (double x : r) sum += x * x;
    return sum;
  };
  out.std_dev = std::sqrt(rss_of(res) / static_cast<double>(res.size() - static_cast<std::size_t>(terms)));
  // Clip and refit: the residuals further than kClip robust sigmas (the MAD's,
  // see the header) from their median are outliers; the fit is redone without
  // them, since they pulled it and so every residual, until none is dropped.
  // The last fit's residuals then give the spread as a standard deviation,
  // which on ~40 vertices scatters much less than the MAD (measured: 12 %
  // against 20 %) yet ignores a few wild vertices.
  std::vector<Vec3> kept;
  for (int pass = 0; pass < 10; ++pass) {
    const double k = static_cast<double>(res.size()), dof = k - terms;
    std::vector<double> dev = res;
    const double mid = median(dev);
    for (double& d : dev) d = std::abs(d - mid);
    const double bar = kClip * 1.4826 * median(dev) * std::sqrt(k / dof) * (k / (k - 0.8));
    kept.clear();
    for (std::size_t i = 0; i < res.size(); ++i)
      if (std::abs(res[i] - mid) <= bar) kept.push_back(pts[i]);
    // Nothing dropped, or too much (a MAD of 0: most vertices exactly on the
    // fit): keep the fit as it is.
    if (kept.size() == pts.size() || kept.size() < static_cast<std::size_t>(terms) + 2) break;
    std::vector<double> refit;
    if (!fit_height_field(kept, terms, refit)) break;
    pts.swap(kept);
    res.swap(refit);
  }
  out.sigma = std::sqrt(rss_of(res) / static_cast<double>(res.size() - static_cast<std::size_t>(terms)));
  return out;
}

}  // namespace bmd
