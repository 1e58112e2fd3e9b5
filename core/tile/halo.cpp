// The halo a tiled run needs, and the proof that it was enough: both read
// off the filter's definition (core/bilateral.h, core/filter/neighbourhood.h,
// core/filter/normals.h). A step at v reads
//   - v's position and normal: the faces around every vertex within
//     normal_rings - 1 edges of v, so positions within normal_rings edges;
//   - its connected neighbourhood: a search from v over edges that enters a
//     vertex only within rho of v and tests every neighbour of an entered
//     vertex, so positions within rho + one edge, and the 1-rings of the
//     vertices within rho.
// Nothing else: the sums are order-free (filter/kernels.h), so the order in
// which a tile's search meets them does not change a bit.
#include "core/tile/tile_files.h"

#include "core/errors.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace bmd {

void check_tileable(const BilateralParams& p) {
  if (p.preserve_volume)
    throw InvalidArgument(
        "--preserve-volume cannot run tiled: every step rescales by the volume of the whole mesh, which no tile "
        "holds; run `bmd denoise` on the whole mesh");
  if (p.adaptive)
    throw InvalidArgument(
        "--adaptive cannot run tiled: its radius changes per vertex and step, so no halo can be sized before the "
        "run; give --sigma-c or --sigma-c-edges");
  if (p.neighbourhood == Neighbourhood::Ball)
    throw InvalidArgument(
        "--neighbourhood ball cannot run tiled: it reads every vertex within rho, also on surfaces not connected "
        "to the tile's, which the tile's exactness proof does not follow; use the connected neighbourhood (the "
        "default)");
  if (!(p.rho > 0) || !(p.sigma_c > 0) || !(p.sigma_s > 0) || !std::isfinite(p.rho))
    throw InvalidArgument("a tiled run needs resolved parameters (positive sigma_c, sigma_s, rho in model units)");
  if (p.normal_rings < 1) throw InvalidArgument("normal rings must be >= 1");
}

double longest_edge_length(const Mesh& mesh) {
  double l2 = 0;
  for (auto e : mesh.edges()) {
    auto h = mesh.halfedge_handle(e, 0);
    l2 = std::max(l2, (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).sqrnorm());
  }
  return std::sqrt(l2);
}

double tile_reach(const BilateralParams& p, int iterations, double longest_edge) {
  return iterations * (p.rho + p.normal_rings * longest_edge);
}

double default_tile_halo(const BilateralParams& p, int iterations, double longest_edge) {
  return tile_reach(p, iterations, longest_edge) + 2.0 * iterations * p.sigma_s;
}

namespace tile {

ExactnessProof::ExactnessProof(const MeshTopology& topology, std::vector<char> complete,
                               const BilateralParams& resolved, int threads)
    : t_(topology),
      complete_(std::move(complete)),
      exact_(topology.n_vertices, 1),  // every tile vertex starts at the source's position
      // A hair wider than the filter's test t^2 < rho^2, so that rounding can
      // only add vertices to the searched set (a proof never trusts a vertex
      // the filter may have entered).
      rho2_(resolved.rho * (1 + 1e-9) * resolved.rho * (1 + 1e-9)),
      rings_(resolved.normal_rings),
      threads_(detail::resolve_threads(threads)) {
  if (complete_.size() != t_.n_vertices) throw InvalidArgument("exactness proof: one completeness flag per vertex");
}

void ExactnessProof::advance(const std::vector<Vec3>& p) {
  const std::size_t n = t_.n_vertices;
  std::vector<char> next(n, 0);
  struct Work {
    std::vector<std::uint32_t> mark;
    std::uint32_t stamp = 0;
    std::vector<int> queue, hops;
  };
  std::vector<Work> work(static_cast<std::size_t>(threads_));
  for (auto& w : work) w.mark.assign(n, 0);
  detail::parallel_chunks(n, threads_, {}, [&](std::size_t b, std::size_t e, int worker) {
    Work& w = work[static_cast<std::size_t>(worker)];
    for (std::size_t s = b; s < e; ++s) {
      if (!exact_[s] || !complete_[s]) continue;
      bool ok = true;
      // The connected search, as the filter runs it.
      std::uint32_t stamp = ++w.stamp;
      w.queue.assign(1, static_cast<int>(s));
      w.mark[s] = stamp;
      for (std::size_t qi = 0; ok && qi < w.queue.size(); ++qi) {
        const int u = w.queue[qi];
        if (!complete_[u]) {
          ok = false;
          break;
        }
        for (int k = t_.vv_off[u]; k < t_.vv_off[u + 1]; ++k) {
          const int q = t_.vv[k];
          if (w.mark[q] == stamp) continue;
          w.mark[q] = stamp;
          if (!exact_[q]) {
            ok = false;
            break;
          }
          if ((p[q] - p[s]).sqrnorm() < rho2_) w.queue.push_back(q);
        }
      }
      // The k-ring normal: faces of the vertices within rings - 1 edges.
      if (ok && rings_ > 1) {
        stamp = ++w.stamp;
        w.queue.assign(1, static_cast<int>(s));
        w.hops.assign(1, 0);
        w.mark[s] = stamp;
        for (std::size_t qi = 0; ok && qi < w.queue.size(); ++qi) {
          const int u = w.queue[qi], hop = w.hops[qi];
          if (!exact_[u] || (hop < rings_ && !complete_[u])) ok = false;
          if (hop == rings_) continue;
          for (int k = t_.vv_off[u]; k < t_.vv_off[u + 1]; ++k) {
            const int q = t_.vv[k];
            if (w.mark[q] == stamp) continue;
            w.mark[q] = stamp;
            w.queue.push_back(q);
            w.hops.push_back(hop + 1);
          }
        }
      }
      next[s] = ok;
    }
  });
  exact_ = std::move(next);
}

}  // namespace tile
}  // namespace bmd
