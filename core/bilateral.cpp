#include "bilateral.h"

#include "errors.h"
#include "topology.h"
#include "volume.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <thread>
#include <unordered_map>

namespace bmd {
namespace {

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  unsigned hw = std::thread::hardware_concurrency();
  return hw ? static_cast<int>(hw) : 1;
}

// Runs body(begin, end, worker) over [0, n) in chunks on `threads` threads. The
// calling thread works too and is the only one that calls `progress`. Which
// thread computes a vertex never changes its value, so results are identical
// for any thread count.
template <class Body>
bool parallel_chunks(std::size_t n, int threads, const ProgressFn& progress, Body body) {
  constexpr std::size_t chunk = 512;
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancel{false};
  auto work = [&](int worker, bool report) {
    for (;;) {
      if (cancel.load(std::memory_order_relaxed)) return;
      std::size_t b = next.fetch_add(chunk);
      if (b >= n) return;
      std::size_t e = std::min(n, b + chunk);
      body(b, e, worker);
      std::size_t d = done.fetch_add(e - b) + (e - b);
      if (report && progress && !progress(static_cast<float>(d) / static_cast<float>(n)))
        cancel = true;
    }
  };
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n / chunk) + 1));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work, i, false);
  work(0, true);
  for (auto& t : pool) t.join();
  return !cancel;
}

Vec3 face_normal_weighted(const std::vector<Vec3>& p, const std::array<int, 3>& f, NormalWeighting w) {
  Vec3 n = OpenMesh::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);  // |n| = 2 area
  if (w == NormalWeighting::UnitSum) {
    double l = n.norm();
    return l > 0 ? n / l : Vec3(0, 0, 0);
  }
  return n;
}

std::vector<Vec3> compute_normals(const std::vector<Vec3>& p, const MeshTopology& t, int rings,
                                  NormalWeighting weighting, int threads) {
  const std::size_t n = p.size();
  std::vector<Vec3> normals(n, Vec3(0, 0, 0));
  std::vector<Vec3> fn(t.faces.size());
  parallel_chunks(t.faces.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) fn[f] = face_normal_weighted(p, t.faces[f], weighting);
  });
  auto finish = [](Vec3 s) {
    double l = s.norm();
    return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
  };
  if (rings <= 1) {
    parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t v = b; v < e; ++v) {
        Vec3 s(0, 0, 0);
        for (int k = t.vf_off[v]; k < t.vf_off[v + 1]; ++k) s += fn[t.vf[k]];
        normals[v] = finish(s);
      }
    });
    return normals;
  }
  // k-ring: faces incident to any vertex within k edges, each counted once.
  std::vector<std::vector<std::uint32_t>> vstamp(threads, std::vector<std::uint32_t>(n, 0));
  std::vector<std::vector<std::uint32_t>> fstamp(threads, std::vector<std::uint32_t>(t.faces.size(), 0));
  std::vector<std::uint32_t> epoch(threads, 0);
  std::vector<std::vector<int>> frontier(threads), next_frontier(threads);
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int w) {
    auto& vs = vstamp[w];
    auto& fs = fstamp[w];
    for (std::size_t v = b; v < e; ++v) {
      std::uint32_t stamp = ++epoch[w];
      Vec3 s(0, 0, 0);
      auto& fr = frontier[w];
      auto& nf = next_frontier[w];
      fr.assign(1, static_cast<int>(v));
      vs[v] = stamp;
      for (int r = 0; r < rings && !fr.empty(); ++r) {
        nf.clear();
        for (int u : fr) {
          for (int k = t.vf_off[u]; k < t.vf_off[u + 1]; ++k) {
            int f = t.vf[k];
            if (fs[f] != stamp) {
              fs[f] = stamp;
              s += fn[f];
            }
          }
          for (int k = t.vv_off[u]; k < t.vv_off[u + 1]; ++k) {
            int q = t.vv[k];
            if (vs[q] != stamp) {
              vs[q] = stamp;
              nf.push_back(q);
            }
          }
        }
        std::swap(fr, nf);
      }
      normals[v] = finish(s);
    }
  });
  return normals;
}

// Uniform hash grid over the surface vertices for the `ball` neighbourhood.
struct Grid {
  double cell = 1;
  Vec3 origin{0, 0, 0};
  std::unordered_map<std::uint64_t, std::pair<int, int>> cells;  // key -> [begin, end) in order
  std::vector<int> order;

  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    auto u = [](std::int64_t a) { return static_cast<std::uint64_t>(a + (1 << 20)) & 0x1FFFFF; };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }
  std::array<std::int64_t, 3> coord(const Vec3& q) const {
    return {static_cast<std::int64_t>(std::floor((q[0] - origin[0]) / cell)),
            static_cast<std::int64_t>(std::floor((q[1] - origin[1]) / cell)),
            static_cast<std::int64_t>(std::floor((q[2] - origin[2]) / cell))};
  }
};

Grid build_grid(const std::vector<Vec3>& p, const MeshTopology& t, double cell) {
  Grid g;
  g.cell = cell;
  double inf = std::numeric_limits<double>::infinity();
  g.origin = Vec3(inf, inf, inf);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!t.isolated[i]) g.origin.minimize(p[i]);
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (t.isolated[i]) continue;  // unreferenced vertices are not part of the surface
    auto c = g.coord(p[i]);
    keyed.emplace_back(Grid::key(c[0], c[1], c[2]), static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  g.order.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    g.order[i] = keyed[i].second;
    auto [it, inserted] = g.cells.try_emplace(keyed[i].first, static_cast<int>(i), static_cast<int>(i) + 1);
    if (!inserted) it->second.second = static_cast<int>(i) + 1;
  }
  return g;
}

void validate(const BilateralParams& p) {
  if (p.normal_rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(p.normal_rings) + ")");
  if (p.threads < 0) throw InvalidArgument("threads must be >= 0 (got " + std::to_string(p.threads) + ")");
  if (p.adaptive) return;
  if (!(p.sigma_c > 0) || !std::isfinite(p.sigma_c))
    throw InvalidArgument("sigma_c must be a positive number (got " + std::to_string(p.sigma_c) + ")");
  if (!(p.sigma_s > 0) || !std::isfinite(p.sigma_s))
    throw InvalidArgument("sigma_s must be a positive number (got " + std::to_string(p.sigma_s) + ")");
  if (p.rho < 0 || !std::isfinite(p.rho))
    throw InvalidArgument("rho must be >= 0 (0 means 2 sigma_c; got " + std::to_string(p.rho) + ")");
}

struct Scratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<int> queue;
  std::vector<double> t2, h;  // per-neighbour squared distance and offset (adaptive mode)
};

BilateralStats step_impl(Mesh& mesh, const BilateralParams& params, const MeshTopology& topo,
                         const ProgressFn& progress) {
  validate(params);
  const int threads = resolve_threads(params.threads);
  const std::size_t n = mesh.n_vertices();
  std::vector<Vec3> p = positions(mesh);
  BilateralStats stats;
  if (params.preserve_volume) {
    auto vi = signed_volume(mesh);
    stats.volume_before = vi.volume;
    stats.volume_closed_virtually = vi.loops_closed > 0;
  }
  const std::vector<Vec3> normals = compute_normals(p, topo, params.normal_rings, params.normal_weighting, threads);

  // Per-vertex radius (adaptive: twice the shortest incident edge).
  const double rho_fixed = params.rho > 0 ? params.rho : 2 * params.sigma_c;
  std::vector<double> sigma_c_v;
  double max_rho = rho_fixed;
  if (params.adaptive) {
    sigma_c_v.assign(n, 0);
    max_rho = 0;
    for (std::size_t v = 0; v < n; ++v) {
      double m = std::numeric_limits<double>::infinity();
      for (int k = topo.vv_off[v]; k < topo.vv_off[v + 1]; ++k) m = std::min(m, (p[topo.vv[k]] - p[v]).norm());
      sigma_c_v[v] = std::isfinite(m) ? m : 0;
      max_rho = std::max(max_rho, 2 * sigma_c_v[v]);
    }
  }

  Grid grid;
  if (params.neighborhood == Neighborhood::Ball) {
    double cell = max_rho;
    if (params.adaptive) {
      // Adaptive radii vary; a cell of the mean radius keeps cells small, and a
      // query scans as many cells as its own radius needs.
      double sum = 0;
      std::size_t cnt = 0;
      for (double s : sigma_c_v)
        if (s > 0) sum += 2 * s, ++cnt;
      cell = cnt ? sum / cnt : 1;
    }
    if (!(cell > 0)) cell = 1;
    grid = build_grid(p, topo, cell);
  }

  std::vector<Vec3> disp(n, Vec3(0, 0, 0));
  std::vector<int> nbr_count(n, -1);  // -1: stays (no normal, no neighbours or zero normaliser)
  std::vector<Scratch> scratch(threads);
  for (auto& s : scratch) s.stamp.assign(params.neighborhood == Neighborhood::Connected ? n : 0, 0);

  const double inv2sc2_fixed = 1.0 / (2 * params.sigma_c * params.sigma_c);
  const double inv2ss2_fixed = 1.0 / (2 * params.sigma_s * params.sigma_s);

  bool finished = parallel_chunks(n, threads, progress, [&](std::size_t b, std::size_t e, int w) {
    Scratch& s = scratch[w];
    for (std::size_t vi = b; vi < e; ++vi) {
      const Vec3 nv = normals[vi];
      if (topo.isolated[vi] || nv.sqrnorm() == 0) continue;
      const Vec3 v = p[vi];
      double rho = rho_fixed, inv2sc2 = inv2sc2_fixed, inv2ss2 = inv2ss2_fixed;
      if (params.adaptive) {
        double sc = sigma_c_v[vi];
        if (!(sc > 0)) continue;
        rho = 2 * sc;
        inv2sc2 = 1.0 / (2 * sc * sc);
      }
      const double rho2 = rho * rho;
      double sum = 0, norm = 0;
      int count = 0;
      s.t2.clear();
      s.h.clear();
      auto visit = [&](int q) {
        Vec3 d = p[q] - v;
        double t2 = d.sqrnorm();
        if (!(t2 < rho2)) return false;
        double h = OpenMesh::dot(nv, d);
        ++count;
        if (params.adaptive) {
          s.t2.push_back(t2);
          s.h.push_back(h);
        } else {
          double wgt = std::exp(-t2 * inv2sc2 - h * h * inv2ss2);
          sum += wgt * h;
          norm += wgt;
        }
        return true;
      };
      if (params.neighborhood == Neighborhood::Connected) {
        // Breadth-first over mesh edges, expanding only through vertices within rho.
        std::uint32_t stamp = ++s.epoch;
        if (stamp == 0) {  // wrapped: reset marks
          std::fill(s.stamp.begin(), s.stamp.end(), 0);
          stamp = s.epoch = 1;
        }
        s.queue.clear();
        s.queue.push_back(static_cast<int>(vi));
        s.stamp[vi] = stamp;
        for (std::size_t qi = 0; qi < s.queue.size(); ++qi) {
          int u = s.queue[qi];
          for (int k = topo.vv_off[u]; k < topo.vv_off[u + 1]; ++k) {
            int q = topo.vv[k];
            if (s.stamp[q] == stamp) continue;
            s.stamp[q] = stamp;
            if (visit(q)) s.queue.push_back(q);
          }
        }
      } else {
        auto c = grid.coord(v);
        std::int64_t r = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(rho / grid.cell)));
        for (std::int64_t x = c[0] - r; x <= c[0] + r; ++x)
          for (std::int64_t y = c[1] - r; y <= c[1] + r; ++y)
            for (std::int64_t z = c[2] - r; z <= c[2] + r; ++z) {
              auto it = grid.cells.find(Grid::key(x, y, z));
              if (it == grid.cells.end()) continue;
              for (int k = it->second.first; k < it->second.second; ++k) {
                int q = grid.order[k];
                if (q != static_cast<int>(vi)) visit(q);
              }
            }
      }
      if (params.adaptive && count > 0) {
        double m1 = 0, m2 = 0;
        for (double h : s.h) m1 += std::abs(h), m2 += h * h;
        m1 /= count;
        m2 /= count;
        double ss = std::sqrt(std::max(0.0, m2 - m1 * m1));
        if (ss > 0) {
          inv2ss2 = 1.0 / (2 * ss * ss);
          for (int k = 0; k < count; ++k) {
            double wgt = std::exp(-s.t2[k] * inv2sc2 - s.h[k] * s.h[k] * inv2ss2);
            sum += wgt * s.h[k];
            norm += wgt;
          }
        }
      }
      if (params.include_self) norm += 1.0;  // t = 0, h = 0: weight 1, no offset
      if (count > 0 && norm > 0) {
        double d = sum / norm;
        if (std::isfinite(d)) {
          disp[vi] = nv * d;
          nbr_count[vi] = count;
        }
      }
    }
  });
  if (!finished) throw Error("cancelled");

  // Apply all displacements at once; gather stats in index order (deterministic).
  double total = 0;
  std::size_t nbr_sum = 0;
  for (std::size_t vi = 0; vi < n; ++vi) {
    if (nbr_count[vi] < 0) {
      ++stats.vertices_fixed;
      continue;
    }
    ++stats.vertices_moved;
    nbr_sum += static_cast<std::size_t>(nbr_count[vi]);
    double l = disp[vi].norm();
    p[vi] += disp[vi];
    total += l;
    stats.max_displacement = std::max(stats.max_displacement, l);
  }
  stats.mean_neighbours = stats.vertices_moved ? static_cast<double>(nbr_sum) / stats.vertices_moved : 0;
  stats.mean_displacement = stats.vertices_moved ? total / stats.vertices_moved : 0;
  set_positions(mesh, p);
  if (params.preserve_volume) {
    stats.volume_scale = restore_volume(mesh, stats.volume_before);
    stats.volume_after = signed_volume(mesh).volume;
  }
  return stats;
}

}  // namespace

BilateralStats bilateral_step(Mesh& mesh, const BilateralParams& params, const ProgressFn& progress) {
  return step_impl(mesh, params, build_topology(mesh), progress);
}

BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              const ProgressFn& progress) {
  if (topology.n_vertices != mesh.n_vertices() || topology.faces.size() != mesh.n_faces())
    throw InvalidArgument("topology was built for another mesh (" + std::to_string(topology.n_vertices) +
                          " vertices, " + std::to_string(topology.faces.size()) + " faces)");
  return step_impl(mesh, params, topology, progress);
}

BilateralStats bilateral_denoise(Mesh& mesh, const BilateralParams& params, int iterations,
                                 const ProgressFn& progress) {
  if (iterations < 0) throw InvalidArgument("iterations must be >= 0 (got " + std::to_string(iterations) + ")");
  validate(params);
  const MeshTopology topo = build_topology(mesh);
  BilateralStats last;
  for (int i = 0; i < iterations; ++i) {
    ProgressFn sub;
    if (progress)
      sub = [&](float f) { return progress((static_cast<float>(i) + f) / static_cast<float>(iterations)); };
    last = step_impl(mesh, params, topo, sub);
  }
  return last;
}

std::vector<Vec3> filter_normals(const Mesh& mesh, int rings, NormalWeighting weighting, int threads) {
  if (rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(rings) + ")");
  return compute_normals(positions(mesh), build_topology(mesh), rings, weighting, resolve_threads(threads));
}

void laplacian_smooth(Mesh& mesh, double lambda, int iterations) {
  const MeshTopology topo = build_topology(mesh);
  std::vector<Vec3> p = positions(mesh);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> next = p;
    for (std::size_t v = 0; v < p.size(); ++v) {
      int a = topo.vv_off[v], b = topo.vv_off[v + 1];
      if (a == b) continue;
      Vec3 c(0, 0, 0);
      for (int k = a; k < b; ++k) c += p[topo.vv[k]];
      c /= static_cast<double>(b - a);
      next[v] = p[v] + lambda * (c - p[v]);
    }
    p.swap(next);
  }
  set_positions(mesh, p);
}

}  // namespace bmd
