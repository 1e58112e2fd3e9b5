// The bilateral filter's fast step (core/bilateral.h). Model units throughout.
//
// The formula, for each vertex v with unit normal n and its neighbours q:
//   t = |q - v|, h = <n, q - v>, w = exp(-t^2 / 2 sigma_c^2) exp(-h^2 / 2 sigma_s^2)
//   v' = v + n sum(w h) / sum(w)
// is written out plainly in reference.cpp; this file computes the same thing
// fast: positions in a cache-friendly slot order (topology.h), neighbourhoods
// from candidate lists (lists.h) or a search (neighbourhood.h), weights and
// order-free sums by vector kernels (kernels.h), all slots in parallel.
//
// Compiled with the filter's flags (core/CMakeLists.txt).
#include "core/filter/step.h"

#include "core/errors.h"
#include "core/filter/kernels.h"
#include "core/filter/normals.h"
#include "core/parallel.h"
#include "core/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace bmd::detail {

void validate(const BilateralParams& p) {
  if (p.normal_rings < 1)
    throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(p.normal_rings) + ")");
  if (p.threads < 0) throw InvalidArgument("threads must be >= 0 (got " + std::to_string(p.threads) + ")");
  if (p.adaptive) return;
  if (!(p.sigma_c > 0) || !std::isfinite(p.sigma_c))
    throw InvalidArgument("sigma_c must be a positive number (got " + std::to_string(p.sigma_c) + ")");
  if (!(p.sigma_s > 0) || !std::isfinite(p.sigma_s))
    throw InvalidArgument("sigma_s must be a positive number (got " + std::to_string(p.sigma_s) + ")");
  if (p.rho < 0 || !std::isfinite(p.rho))
    throw InvalidArgument("rho must be >= 0 (0 means 2 sigma_c; got " + std::to_string(p.rho) + ")");
}

void check_topology(const Mesh& mesh, const MeshTopology& topology) {
  if (topology.n_vertices != mesh.n_vertices() || topology.n_faces != mesh.n_faces())
    throw InvalidArgument("topology was built for another mesh (" + std::to_string(topology.n_vertices) +
                          " vertices, " + std::to_string(topology.n_faces) + " faces)");
}

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions are read as a flat double array");

double fixed_rho(const BilateralParams& p) { return p.rho > 0 ? p.rho : 2 * p.sigma_c; }

// Candidate lists are kept for the fixed-radius connected neighbourhood only.
bool keeps_lists(const BilateralParams& p) { return p.neighbourhood == Neighbourhood::Connected && !p.adaptive; }

// Lists built for this topology and radius, and not missed by over 10% of
// the listed centres in the last step (a miss costs one search; a rebuild
// about three).
bool lists_current(const Workspace& ws, const MeshTopology& topo, double rho) {
  return ws.lists_valid && ws.topology_id == topo.id && ws.rho == rho && ws.misses * 10 <= ws.centres;
}

// Decides whether this pass records lists (returns true) and resets the
// workspace's lists where they are stale or not wanted.
bool plan_lists(Workspace& ws, const MeshTopology& topo, double rho, bool use_lists) {
  if (!use_lists) {
    if (ws.lists_valid || !ws.chunks.empty()) {
      ws.chunks.clear();
      ws.chunks.shrink_to_fit();
      ws.lists_valid = false;
    }
    return false;
  }
  if (lists_current(ws, topo, rho)) return false;
  ws.chunks.resize((topo.n_vertices + kChunk - 1) / kChunk);  // each chunk is cleared (keeping its memory) when rebuilt
  ws.topology_id = topo.id;
  ws.rho = rho;
  ws.lists_valid = false;
  return true;
}

// Clears one chunk's lists before it is recorded afresh.
void start_chunk(ListChunk& ch, std::size_t slots) {
  ch.head.assign(slots, ListHead{});
  ch.delta16.clear(), ch.delta32.clear(), ch.parent.clear();
  ch.delta16.reserve(slots * 48), ch.parent.reserve(slots * 26);
}
void end_chunk(ListChunk& ch) {  // exact sizes: the lists stay for many steps
  ch.delta16.shrink_to_fit(), ch.delta32.shrink_to_fit(), ch.parent.shrink_to_fit();
}

void ready_scratch(Workspace& ws, int threads, std::size_t n, bool connected, bool use_lists) {
  ws.scratch.resize(threads);
  for (auto& s : ws.scratch) {
    if (connected && s.stamp.size() != n) s.stamp.assign(n, 0), s.epoch = 0;
    s.room(256);
    if (use_lists && s.pt2.size() < detail::kVectorMaxEntries + 8) {
      s.pt2.resize(detail::kVectorMaxEntries + 8);
      s.ph.resize(detail::kVectorMaxEntries + 8);
    }
  }
}

// What every pass over the slots reads: positions and normals in slot order,
// and (adaptive) each slot's own sigma_c.
struct Frame {
  const BilateralParams& params;
  const MeshTopology& topo;
  std::vector<Vec3>& p;
  std::vector<Vec3>& normals;  // Workspace::normal_then_position in its first role
  // 1-ring area-weighted normals (the default) are computed in the main loop,
  // next to the neighbourhood that reads the same positions.
  bool fused_normals = false;
  double rho_fixed = 0;
  std::vector<double> sigma_c_v;  // adaptive: per slot, the shortest incident edge (model units)
  double max_rho = 0;

  // A vertex takes part as a centre if it has faces, a normal, a finite
  // position and (adaptive) a radius.
  bool centre(std::size_t vi, Centre& c) {
    if (fused_normals) normals[vi] = detail::area_normal(p.data(), topo, vi);
    const Vec3& nv = normals[vi];
    if (topo.isolated[vi] || nv.sqrnorm() == 0) return false;
    const Vec3& v = p[vi];
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return false;
    double rho = rho_fixed;
    if (params.adaptive) {
      if (!(sigma_c_v[vi] > 0)) return false;
      rho = 2 * sigma_c_v[vi];
    }
    c = {v[0], v[1], v[2], nv[0], nv[1], nv[2], ball_radius2(rho, gnf_inclusive(params))};
    return true;
  }
};

Frame set_up(const Mesh& mesh, const BilateralParams& params, const MeshTopology& topo, Workspace& ws, int threads) {
  Frame f{params, topo, ws.p, ws.normal_then_position, false, 0, {}, 0};
  const std::size_t n = topo.n_vertices;
  detail::slot_positions(mesh, topo, threads, ws.p, 1);  // one spare: the vector gather reads 4 doubles from a vertex's x
  f.fused_normals = params.normal_rings <= 1 && params.normal_weighting == NormalWeighting::Area;
  if (f.fused_normals) f.normals.resize(n);
  else detail::compute_normals(f.p, topo, params.normal_rings, params.normal_weighting, threads, f.normals);
  // Adaptive: sigma_c per vertex = shortest incident edge, rho = 2 sigma_c.
  f.rho_fixed = fixed_rho(params);
  f.max_rho = f.rho_fixed;
  if (params.adaptive) {
    f.sigma_c_v.assign(n, 0);
    f.max_rho = 0;
    for (std::size_t v = 0; v < n; ++v) {
      double m = std::numeric_limits<double>::infinity();
      for (int k = topo.vv_off[v]; k < topo.vv_off[v + 1]; ++k) m = std::min(m, (f.p[topo.vv[k]] - f.p[v]).norm());
      f.sigma_c_v[v] = std::isfinite(m) ? m : 0;
      f.max_rho = std::max(f.max_rho, 2 * f.sigma_c_v[v]);
    }
  }
  return f;
}

Grid ball_grid(const Frame& f) {
  double cell = f.max_rho;
  if (f.params.adaptive) {
    // Radii vary: cells of the mean radius stay small, and each query scans as
    // many cells as its own radius needs.
    double sum = 0;
    std::size_t cnt = 0;
    for (double s : f.sigma_c_v)
      if (s > 0) sum += 2 * s, ++cnt;
    cell = cnt ? sum / cnt : 1;
  }
  if (!(cell > 0) || !std::isfinite(cell)) cell = 1;
  return detail::build_grid(f.p, f.topo, cell);
}

}  // namespace

// Builds the candidate lists at the current positions and moves nothing.
void prepare_lists(const Mesh& mesh, const BilateralParams& params, const MeshTopology& topo, Workspace& ws,
                   const ProgressFn& progress) {
  validate(params);
  if (!keeps_lists(params) || lists_current(ws, topo, fixed_rho(params))) return;
  const int threads = resolve_threads(params.threads);
  const std::size_t n = topo.n_vertices;
  Frame f = set_up(mesh, params, topo, ws, threads);
  plan_lists(ws, topo, f.rho_fixed, true);
  ready_scratch(ws, threads, n, true, true);
  const double R2 = f.rho_fixed * f.rho_fixed * detail::kListMargin * detail::kListMargin;
  const double* P = f.p[0].data();
  const bool finished = parallel_chunks(n, threads, progress, [&](std::size_t b, std::size_t e, int w) {
    Scratch& s = ws.scratch[w];
    ListChunk& ch = ws.chunks[b / kChunk];
    start_chunk(ch, e - b);
    for (std::size_t vi = b; vi < e; ++vi) {
      Centre c;
      if (f.centre(vi, c)) ch.head[vi - b] = detail::record_list(s, topo, P, static_cast<int>(vi), c, R2, ch);
    }
    end_chunk(ch);
  });
  if (!finished) {
    ws.chunks.clear();  // half-built
    throw Cancelled();
  }
  ws.lists_valid = true;
  ws.misses = ws.centres = 0;
  // The step's output buffer too: first-touch page faults belong here, not
  // in the first step.
  if (f.fused_normals) f.normals.assign(n, Vec3(0, 0, 0));
}

// One step: every slot's new position from the current ones, then all applied.
BilateralStats step(Mesh& mesh, const BilateralParams& params, const MeshTopology& topo, Workspace& ws,
                    bool use_lists, const ProgressFn& progress) {
  validate(params);
  BilateralStats stats;
  const int threads = resolve_threads(params.threads);
  const std::size_t n = topo.n_vertices;
  if (params.preserve_volume) {
    auto vi = signed_volume(mesh);
    stats.volume_before = vi.volume;
    stats.volume_closed_virtually = vi.loops_closed > 0;
  }
  Frame f = set_up(mesh, params, topo, ws, threads);
  const std::vector<Vec3>& p = f.p;
  std::vector<Vec3>& normals = f.normals;
  std::vector<Vec3>& new_positions = ws.normal_then_position;  // the same buffer in its second role
  const bool connected = params.neighbourhood == Neighbourhood::Connected;
  const Grid grid = connected ? Grid{} : ball_grid(f);
  use_lists = use_lists && keeps_lists(params);
  const bool rebuild = plan_lists(ws, topo, f.rho_fixed, use_lists);
  const double R2 = f.rho_fixed * f.rho_fixed * detail::kListMargin * detail::kListMargin;

  // Stats per chunk of slots, added in chunk order at the end (so they do not
  // depend on the thread count).
  struct ChunkStats {
    std::size_t moved = 0, nbrs = 0;
    double total = 0, max = 0;
  };
  std::vector<ChunkStats> chunk_stats((n + kChunk - 1) / kChunk);
  ready_scratch(ws, threads, n, connected, use_lists);
  const double inv2sc2_fixed = 1.0 / (2 * params.sigma_c * params.sigma_c);
  const int rho_exp_fixed = f.rho_fixed > 0 ? std::ilogb(f.rho_fixed) + 2 : 0;
  const double inv2ss2_fixed = 1.0 / (2 * params.sigma_s * params.sigma_s);
  const double* P = p[0].data();
  const detail::Kernels kern = detail::kernels();
  const bool avx512 = kern.avx512_gather;

  // Weights and displacement of centre vi from its `count` neighbours in t2, h
  // (padded with zeros to a multiple of 8): the formula at the top.
  auto finish = [&](Scratch& s, std::size_t vi, int count, const double* t2, const double* h, ChunkStats& cs) {
    if (count <= 0) return false;
    double inv2sc2 = inv2sc2_fixed, inv2ss2 = inv2ss2_fixed;
    const std::size_t cnt = static_cast<std::size_t>(count);
    const std::size_t padded = (cnt + 7) & ~std::size_t{7};
    if (s.w.size() < padded) s.w.resize(2 * padded), s.wh.resize(2 * padded);
    if (params.adaptive) {  // sigma_s = standard deviation of |h| over the neighbourhood
      const double sc = f.sigma_c_v[vi];
      inv2sc2 = 1.0 / (2 * sc * sc);
      for (std::size_t k = 0; k < cnt; ++k) s.w[k] = std::abs(h[k]), s.wh[k] = h[k] * h[k];
      // The GNF convention also counts the centre's |h| = 0 (bilateral.h).
      const bool gnf = params.adaptive_sigma_s == AdaptiveSigmaS::WithCentreGnf;
      const double over = gnf ? count + 1.0 : count;
      const double m1 = kern.order_free_sum(s.w.data(), count) / over;
      const double m2 = kern.order_free_sum(s.wh.data(), count) / over;
      double ss = std::sqrt(std::max(0.0, m2 - m1 * m1));
      if (gnf && ss < 1e-12) ss += 1e-12;
      if (!(ss > 0)) return false;  // all offsets alike: nothing to tell noise from shape
      inv2ss2 = 1.0 / (2 * ss * ss);
    }
    double sum = 0, norm = 0;
    // rho < 2^(rho_exp - 1) for the fixed grid of w h.
    const int rho_exp = params.adaptive ? std::ilogb(2 * f.sigma_c_v[vi]) + 2 : rho_exp_fixed;
    kern.weighted_sums(t2, h, count, static_cast<int>(padded), inv2sc2, inv2ss2, rho_exp, s.w.data(), s.wh.data(),
                       &sum, &norm);
    if (params.include_self) norm += 1.0;  // t = 0, h = 0: weight 1, no offset
    if (!(norm > 0)) return false;
    const double d = sum / norm;
    if (!std::isfinite(d)) return false;
    new_positions[vi] = p[vi] + normals[vi] * d;  // applied after the loop
    ++cs.moved;
    cs.nbrs += cnt;
    cs.total += std::abs(d);
    cs.max = std::max(cs.max, std::abs(d));
    return true;
  };

  std::vector<std::size_t> chunk_misses(use_lists ? ws.chunks.size() : 0, 0);
  std::vector<std::size_t> chunk_centres(chunk_misses.size(), 0);
  // parallel_chunks hands out [b, e) with b a multiple of kChunk.
  static_assert(kChunk == detail::kParallelChunk, "list chunks must match parallel_chunks' chunk");
  bool finished = parallel_chunks(n, threads, progress, [&](std::size_t b, std::size_t e, int w) {
    Scratch& s = ws.scratch[w];
    ListChunk* ch = use_lists ? &ws.chunks[b / kChunk] : nullptr;
    if (ch && rebuild) start_chunk(*ch, e - b);
    std::size_t misses = 0, centres = 0;
    ChunkStats local_stats;  // written once at the end: no cache line shared with another thread's chunk
    // Batches of kBatch vertices: gather all, then weigh all. Each weighting is
    // a chain of dependent operations; side by side the CPU overlaps them.
    constexpr std::size_t kBatch = 16;
    for (std::size_t bb = b; bb < e; bb += kBatch) {
      const std::size_t be = std::min(e, bb + kBatch);
      std::size_t at[kBatch];
      int counts[kBatch];
      std::size_t used = 0;
      // A search's (t^2, h) from s.t2, s.h into the batch buffer.
      auto to_batch = [&](int count) {
        const std::size_t need = used + static_cast<std::size_t>(count) + 8;
        if (s.bt2.size() < need) s.bt2.resize(2 * need), s.bh.resize(2 * need);
        std::copy(s.t2.begin(), s.t2.begin() + count, s.bt2.begin() + static_cast<std::ptrdiff_t>(used));
        std::copy(s.h.begin(), s.h.begin() + count, s.bh.begin() + static_cast<std::ptrdiff_t>(used));
      };
      // Normals and centres of the batch first: short independent chains side by side.
      Centre cs[kBatch];
      bool is_centres[kBatch];
      for (std::size_t vi = bb; vi < be; ++vi) is_centres[vi - bb] = f.centre(vi, cs[vi - bb]);
      for (std::size_t vi = bb; vi < be; ++vi) {
        const std::size_t k = vi - bb;
        counts[k] = -1;
        at[k] = used;
        const Centre& c = cs[k];
        if (!is_centres[k]) continue;
        if (ch && rebuild) ch->head[vi - b] = detail::record_list(s, topo, P, static_cast<int>(vi), c, R2, *ch);
        int count = -1;
        if (connected) {
          if (ch && ch->head[vi - b].kind) {
            ++centres;
            const ListHead& hd = ch->head[vi - b];
            // Straight into the batch buffer (room for every entry plus padding).
            const std::size_t need = used + hd.count + 8;
            if (s.bt2.size() < need) s.bt2.resize(2 * need), s.bh.resize(2 * need);
            double* T2 = s.bt2.data() + used;
            double* H = s.bh.data() + used;
            const int v = static_cast<int>(vi);
            const std::uint8_t* parent = ch->parent.data() + hd.pbegin;
            if (avx512 && hd.count <= detail::kVectorMaxEntries) {
              count = hd.kind == 1 ? detail::listed_gather_avx512(ch->delta16.data() + hd.begin, parent, hd, v, P, c,
                                                                  s.pt2.data(), s.ph.data(), T2, H)
                                   : detail::listed_gather_avx512(ch->delta32.data() + hd.begin, parent, hd, v, P, c,
                                                                  s.pt2.data(), s.ph.data(), T2, H);
            } else {
              count = hd.kind == 1 ? detail::listed_gather(ch->delta16.data() + hd.begin, parent, hd, v, P, c, T2, H)
                                   : detail::listed_gather(ch->delta32.data() + hd.begin, parent, hd, v, P, c, T2, H);
            }
            misses += count < 0;
          }
          if (count < 0) {
            count = detail::search_vertex(s, topo, P, static_cast<int>(vi), c);
            to_batch(count);
          }
        } else {
          count = detail::ball_search(s, grid, P, static_cast<int>(vi), c);
          to_batch(count);
        }
        if (count <= 0) continue;
        // Padded with zeros to whole vectors.
        const std::size_t padded = (static_cast<std::size_t>(count) + 7) & ~std::size_t{7};
        for (std::size_t j = used + static_cast<std::size_t>(count); j < used + padded; ++j) s.bt2[j] = 0, s.bh[j] = 0;
        counts[k] = count;
        used += padded;
      }
      for (std::size_t vi = bb; vi < be; ++vi) {
        const std::size_t k = vi - bb;
        const bool moved =
            counts[k] > 0 && finish(s, vi, counts[k], s.bt2.data() + at[k], s.bh.data() + at[k], local_stats);
        if (!moved) new_positions[vi] = p[vi];  // stays
      }
    }
    if (ch && rebuild) end_chunk(*ch);
    if (ch) chunk_misses[b / kChunk] = misses, chunk_centres[b / kChunk] = centres;
    chunk_stats[b / kChunk] = local_stats;
  });
  if (!finished) {
    if (rebuild) ws.chunks.clear();  // half-built
    throw Cancelled();
  }
  if (use_lists) {
    ws.lists_valid = true;
    ws.misses = ws.centres = 0;
    for (std::size_t k = 0; k < chunk_misses.size(); ++k) ws.misses += chunk_misses[k], ws.centres += chunk_centres[k];
    stats.vertices_listed = ws.centres - ws.misses;
    stats.list_misses = ws.misses;
    stats.lists_rebuilt = rebuild;
  }

  // Apply all new positions at once (each slot writes its own vertex).
  Vec3* out = n ? &mesh.point(Mesh::VertexHandle(0)) : nullptr;  // OpenMesh keeps points contiguous
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t vi = b; vi < e; ++vi) out[topo.order[vi]] = new_positions[vi];
  });
  double total = 0;
  std::size_t nbr_sum = 0;
  for (const ChunkStats& c : chunk_stats) {
    stats.vertices_moved += c.moved;
    nbr_sum += c.nbrs;
    total += c.total;
    stats.max_displacement = std::max(stats.max_displacement, c.max);
  }
  stats.vertices_fixed = n - stats.vertices_moved;
  stats.mean_neighbours = stats.vertices_moved ? static_cast<double>(nbr_sum) / stats.vertices_moved : 0;
  stats.mean_displacement = stats.vertices_moved ? total / stats.vertices_moved : 0;
  if (params.preserve_volume) {
    stats.volume_scale = restore_volume(mesh, stats.volume_before);
    stats.volume_after = signed_volume(mesh).volume;
  }
  return stats;
}

}  // namespace bmd::detail
