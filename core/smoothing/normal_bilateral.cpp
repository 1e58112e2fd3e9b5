// Bilateral normal filtering, Zheng et al. 2011, local scheme (smoothing.h):
// face normals filtered with spatial and normal-difference Gaussians, then
// the vertices fitted to the filtered normals.
#include "core/errors.h"
#include "core/parallel.h"
#include "core/smoothing/smoothing.h"
#include "core/smoothing/common.h"
#include "core/smoothing/normal_scheme.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bmd {

namespace {

void check(const NormalBilateralParams& p) {
  detail::require(p.sigma_c_edges >= 0, "sigma_c_edges", ">= 0 (0 = the mean distance of adjacent face centroids)",
                  p.sigma_c_edges);
  detail::require(p.sigma_s > 0, "sigma_s", "> 0", p.sigma_s);
  detail::require(p.normal_iterations >= 1, "normal_iterations", ">= 1", p.normal_iterations);
  detail::require(p.vertex_iterations >= 1, "vertex_iterations", ">= 1", p.vertex_iterations);
}

// The spatial part of the weights, area[j] * exp(kc * |c_i - c_j|^2), for
// every entry k of every ring (j = faces[k]): constant over a step's normal
// iterations. Each is the product the loop below forms inline, so the weights
// keep their bits. Empty when it would take more than `max_bytes`
// (NormalBilateralParams::cache_bytes). (Guided filtering's weight has the
// same spatial part; cached while its patch measures still took most of its
// time, its step at 557K vertices took as long, for 115 MB more.)
std::vector<double> spatial_weights(const detail::FaceRings& rings, const std::vector<Vec3>& centroid,
                                    const std::vector<double>& area, double kc, int threads, std::size_t max_bytes) {
  std::vector<double> w;
  if (rings.faces.size() > max_bytes / sizeof(double)) return w;
  w.resize(rings.faces.size());
  detail::parallel_chunks(rings.off.size() - 1, threads, nullptr, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i)
      for (int k = rings.off[i]; k < rings.off[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(rings.faces[static_cast<std::size_t>(k)]);
        w[static_cast<std::size_t>(k)] = area[j] * std::exp(kc * (centroid[i] - centroid[j]).sqrnorm());
      }
  });
  return w;
}

}  // namespace

struct NormalBilateralFilter::Impl {
  detail::Adjacency adj;
  detail::FaceRings rings;
  detail::SigmaCCache sigma_c_cache;  // measured at the first step that needs them
  std::vector<char> fixed;
  std::vector<Vec3> normal, filtered, centroid;
  std::vector<double> area;

  NormalBilateralStats step(Mesh& mesh, const NormalBilateralParams& params, const ProgressFn& progress) {
    check(params);
    check_connectivity(mesh, adj, "NormalBilateralFilter");
    const int threads = detail::resolve_threads(params.threads);
    const std::vector<Vec3> p = positions(mesh);
    detail::face_geometry(p, adj, threads, &normal, &centroid, &area);

    const double sigma_c = detail::normal_filter_sigma_c(mesh, params.sigma_c_edges, centroid, sigma_c_cache,
                                                         "bilateral normal filtering");
    const double kc = -0.5 / (sigma_c * sigma_c), ks = -0.5 / (params.sigma_s * params.sigma_s);
    const std::vector<Vec3> input_normals = normal;
    // Once a step, where more than one normal iteration uses it.
    const std::vector<double> spatial =
        params.normal_iterations > 1 ? spatial_weights(rings, centroid, area, kc, threads, params.cache_bytes)
                                     : std::vector<double>();

    // Normal iterations (all faces from the previous iteration's normals).
    filtered.resize(adj.n_faces);
    for (int it = 0; it < params.normal_iterations; ++it) {
      const float b = 0.6f * static_cast<float>(it) / static_cast<float>(params.normal_iterations);
      const float e = 0.6f * static_cast<float>(it + 1) / static_cast<float>(params.normal_iterations);
      if (!detail::parallel_chunks(adj.n_faces, threads, detail::progress_slice(progress, b, e),
                                   [&](std::size_t begin, std::size_t end, int) {
                                     for (std::size_t i = begin; i < end; ++i) {
                                       const Vec3& ni = normal[i];
                                       Vec3 sum(0, 0, 0);
                                       // rings.off[i] holds face i itself: not a neighbour
                                       for (int k = rings.off[i] + 1; k < rings.off[i + 1]; ++k) {
                                         const int j = rings.faces[k];
                                         const double sw =
                                             spatial.empty() ? area[j] * std::exp(kc * (centroid[i] - centroid[j]).sqrnorm())
                                                             : spatial[k];
                                         const double w = sw * std::exp(ks * (ni - normal[j]).sqrnorm());
                                         sum += w * normal[j];
                                       }
                                       const double l = sum.norm();
                                       filtered[i] = (l > 0 && std::isfinite(l)) ? sum / l : ni;
                                     }
                                   }))
        throw Cancelled();
      normal.swap(filtered);
    }

    NormalBilateralStats st;
    st.sigma_c = sigma_c;
    st.mean_normal_change_deg = detail::mean_normal_change_deg(input_normals, normal);

    // Vertex iterations (normal_scheme.h).
    std::vector<Vec3> x = p;
    detail::fit_vertices_to_normals(x, normal, adj, fixed, params.vertex_iterations, threads, progress, 0.6f, 1.0f);
    const double sc = st.sigma_c, nc = st.mean_normal_change_deg;
    static_cast<SmoothingStats&>(st) = detail::write_positions(mesh, p, x, fixed);
    st.sigma_c = sc, st.mean_normal_change_deg = nc;
    return st;
  }
};

NormalBilateralFilter::NormalBilateralFilter(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->adj = detail::build_adjacency(mesh);
  impl_->rings = detail::vertex_face_rings(impl_->adj);
  impl_->fixed.resize(impl_->adj.n_vertices);
  for (std::size_t v = 0; v < impl_->adj.n_vertices; ++v)
    impl_->fixed[v] = impl_->adj.boundary[v] || impl_->adj.isolated[v];
}
NormalBilateralFilter::~NormalBilateralFilter() = default;
NormalBilateralFilter::NormalBilateralFilter(NormalBilateralFilter&&) noexcept = default;
NormalBilateralFilter& NormalBilateralFilter::operator=(NormalBilateralFilter&&) noexcept = default;

NormalBilateralStats NormalBilateralFilter::step(Mesh& mesh, const NormalBilateralParams& params,
                                                 const ProgressFn& progress) {
  return impl_->step(mesh, params, progress);
}

NormalBilateralStats normal_bilateral_denoise(Mesh& mesh, const NormalBilateralParams& params, int iterations,
                                              const ProgressFn& progress) {
  check(params);
  return detail::run_steps<NormalBilateralFilter>(mesh, params, iterations, progress);
}

}  // namespace bmd
