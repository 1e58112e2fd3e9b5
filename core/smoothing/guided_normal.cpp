// Guided mesh normal filtering (smoothing.h): Zhang, Deng, Zhang, Bouaziz &
// Liu, Pacific Graphics 2015, the local (iterative) scheme.
//
// Per normal iteration, with n the current unit face normals, A the areas and
// c the centroids:
//   - a patch P_j is face j and the faces sharing a vertex with it; its
//     consistency (smaller: more consistent) is H(P) = D(P) R(P), with
//       D(P) = max_{a, b in P} |n_a - n_b|               (the normals' range)
//       R(P) = max_{e in E_P} phi(e) / (eps + sum_{e in E_P} phi(e)),
//     E_P the edges between two faces of P and phi(e) = |n_a - n_b| across e
//     (the edge saliency). D is small on a flat patch; R, the largest
//     saliency against their sum, is small where the variation spreads over
//     many edges (noise) and large where it sits on a few (a crease). Their
//     product is least for patches on one side of a feature, which is where
//     a face's guidance should come from. eps = 1e-3 keeps R finite on a
//     perfectly flat patch.
//   - the guidance of face i is the area-weighted mean normal of the patch
//     of least H among the patches P_j that contain i (j in the ring of i):
//       g_i = normalize(sum_{k in P_j*} A_k n_k)
//   - the joint bilateral filter, over the ring N_i of i (i included):
//       n_i' = normalize(sum_{j in N_i} A_j K_c(|c_i - c_j|) K_r(|g_i - g_j|) n_j)
//     with Gaussians K_c (sigma_c) and K_r (sigma_r).
// Then the vertex update of normal_scheme.h. The paper states the guidance
// and the filter in these terms (its section 3); equation numbers are not
// repeated here, the formulas are.
#include "core/errors.h"
#include "core/parallel.h"
#include "core/smoothing/smoothing.h"
#include "core/smoothing/common.h"
#include "core/smoothing/normal_scheme.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace bmd {

namespace {

constexpr double kSaliencyEps = 1e-3;

void check(const GuidedNormalParams& p) {
  detail::require(p.sigma_c_edges >= 0, "sigma_c_edges", ">= 0 (0 = the mean distance of adjacent face centroids)",
                  p.sigma_c_edges);
  detail::require(p.sigma_r > 0, "sigma_r", "> 0", p.sigma_r);
  detail::require(p.normal_iterations >= 1, "normal_iterations", ">= 1", p.normal_iterations);
  detail::require(p.vertex_iterations >= 1, "vertex_iterations", ">= 1", p.vertex_iterations);
}

}  // namespace

struct GuidedNormalFilter::Impl {
  detail::Adjacency adj;
  detail::FaceRings rings;
  std::vector<std::array<int, 3>> across;  // per face, the face across each edge (-1 on a boundary)
  detail::SigmaCCache sigma_c_cache;
  std::vector<char> fixed;
  std::vector<Vec3> normal, filtered, centroid, patch_mean, guidance;
  std::vector<double> area, consistency;

  // Whether face o shares a vertex with face j: o is in P_j (the ring of j
  // is exactly the faces that do).
  bool shares_vertex(std::size_t o, std::size_t j) const {
    const auto& fo = adj.faces[o];
    const auto& fj = adj.faces[j];
    for (int u : fo)
      if (u == fj[0] || u == fj[1] || u == fj[2]) return true;
    return false;
  }

  // H(P_j) and the patch's area-weighted mean normal.
  void patch_of(std::size_t j) {
    const int b = rings.off[j], e = rings.off[j + 1];
    // The range's largest squared difference, its root taken once: the root
    // is monotonic and correctly rounded, so this is the largest root.
    double range2 = 0;
    Vec3 mean(0, 0, 0);
    for (int x = b; x < e; ++x) {
      const int a = rings.faces[std::size_t(x)];
      mean += area[std::size_t(a)] * normal[std::size_t(a)];
      for (int y = x + 1; y < e; ++y)
        range2 = std::max(range2, (normal[std::size_t(a)] - normal[std::size_t(rings.faces[std::size_t(y)])]).sqrnorm());
    }
    const double range = std::sqrt(range2);
    // Edges between two faces of the patch, each once (from its smaller face).
    double top = 0, sum = 0;
    for (int x = b; x < e; ++x) {
      const int a = rings.faces[std::size_t(x)];
      for (int o : across[std::size_t(a)]) {
        if (o <= a) continue;
        if (!shares_vertex(std::size_t(o), j)) continue;
        const double phi = (normal[std::size_t(a)] - normal[std::size_t(o)]).norm();
        top = std::max(top, phi);
        sum += phi;
      }
    }
    consistency[j] = range * top / (kSaliencyEps + sum);
    const double l = mean.norm();
    patch_mean[j] = l > 0 ? mean / l : normal[j];
  }

  GuidedNormalStats step(Mesh& mesh, const GuidedNormalParams& params, const ProgressFn& progress) {
    check(params);
    check_connectivity(mesh, adj, "GuidedNormalFilter");
    const int threads = detail::resolve_threads(params.threads);
    const std::vector<Vec3> p = positions(mesh);
    detail::face_geometry(p, adj, threads, &normal, &centroid, &area);
    const double sigma_c =
        detail::normal_filter_sigma_c(mesh, params.sigma_c_edges, centroid, sigma_c_cache, "guided normal filtering");
    const double kc = -0.5 / (sigma_c * sigma_c), kr = -0.5 / (params.sigma_r * params.sigma_r);
    const std::vector<Vec3> input_normals = normal;
    const std::size_t nf = adj.n_faces;
    filtered.resize(nf), patch_mean.resize(nf), guidance.resize(nf), consistency.resize(nf);
    for (int it = 0; it < params.normal_iterations; ++it) {
      const float b = 0.6f * static_cast<float>(it) / static_cast<float>(params.normal_iterations);
      const float e = 0.6f * static_cast<float>(it + 1) / static_cast<float>(params.normal_iterations);
      const float m1 = b + (e - b) / 3, m2 = b + 2 * (e - b) / 3;
      // Three passes, each over all faces from the previous pass's arrays.
      const bool ok =
          detail::parallel_chunks(nf, threads, detail::progress_slice(progress, b, m1),
                                  [&](std::size_t fb, std::size_t fe, int) {
                                    for (std::size_t j = fb; j < fe; ++j) patch_of(j);
                                  }) &&
          detail::parallel_chunks(nf, threads, detail::progress_slice(progress, m1, m2),
                                  [&](std::size_t fb, std::size_t fe, int) {
                                    for (std::size_t i = fb; i < fe; ++i) {
                                      // The least H among the patches that contain i; ties: ring order.
                                      int best = int(i);
                                      for (int k = rings.off[i]; k < rings.off[i + 1]; ++k) {
                                        const int j = rings.faces[std::size_t(k)];
                                        if (consistency[std::size_t(j)] < consistency[std::size_t(best)]) best = j;
                                      }
                                      guidance[i] = patch_mean[std::size_t(best)];
                                    }
                                  }) &&
          detail::parallel_chunks(nf, threads, detail::progress_slice(progress, m2, e),
                                  [&](std::size_t fb, std::size_t fe, int) {
                                    for (std::size_t i = fb; i < fe; ++i) {
                                      Vec3 sum(0, 0, 0);
                                      for (int k = rings.off[i]; k < rings.off[i + 1]; ++k) {
                                        const std::size_t j = std::size_t(rings.faces[std::size_t(k)]);
                                        const double w = area[j] * std::exp(kc * (centroid[i] - centroid[j]).sqrnorm()) *
                                                         std::exp(kr * (guidance[i] - guidance[j]).sqrnorm());
                                        sum += w * normal[j];
                                      }
                                      const double l = sum.norm();
                                      filtered[i] = (l > 0 && std::isfinite(l)) ? sum / l : normal[i];
                                    }
                                  });
      if (!ok) throw Cancelled();
      normal.swap(filtered);
    }

    GuidedNormalStats st;
    st.sigma_c = sigma_c;
    st.mean_normal_change_deg = detail::mean_normal_change_deg(input_normals, normal);
    std::vector<Vec3> x = p;
    detail::fit_vertices_to_normals(x, normal, adj, fixed, params.vertex_iterations, threads, progress, 0.6f, 1.0f);
    const double sc = st.sigma_c, mc = st.mean_normal_change_deg;
    static_cast<SmoothingStats&>(st) = detail::write_positions(mesh, p, x, fixed);
    st.sigma_c = sc, st.mean_normal_change_deg = mc;
    return st;
  }
};

GuidedNormalFilter::GuidedNormalFilter(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.adj = detail::build_adjacency(mesh);
  m.rings = detail::vertex_face_rings(m.adj);
  m.across.assign(m.adj.n_faces, {-1, -1, -1});
  for (auto f : mesh.faces()) {
    int k = 0;
    for (auto h : mesh.fh_range(f)) {
      const auto o = mesh.opposite_face_handle(h);
      if (k < 3) m.across[std::size_t(f.idx())][std::size_t(k++)] = o.is_valid() ? o.idx() : -1;
    }
  }
  m.fixed.resize(m.adj.n_vertices);
  for (std::size_t v = 0; v < m.adj.n_vertices; ++v) m.fixed[v] = m.adj.boundary[v] || m.adj.isolated[v];
}
GuidedNormalFilter::~GuidedNormalFilter() = default;
GuidedNormalFilter::GuidedNormalFilter(GuidedNormalFilter&&) noexcept = default;
GuidedNormalFilter& GuidedNormalFilter::operator=(GuidedNormalFilter&&) noexcept = default;

GuidedNormalStats GuidedNormalFilter::step(Mesh& mesh, const GuidedNormalParams& params, const ProgressFn& progress) {
  return impl_->step(mesh, params, progress);
}

GuidedNormalStats guided_normal_denoise(Mesh& mesh, const GuidedNormalParams& params, int iterations,
                                        const ProgressFn& progress) {
  check(params);
  return detail::run_steps<GuidedNormalFilter>(mesh, params, iterations, progress);
}

}  // namespace bmd
