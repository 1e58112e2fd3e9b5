#include "bilateral.h"

#include "errors.h"
#include "parallel.h"
#include "volume.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <unordered_map>

namespace bmd {
namespace {

using detail::parallel_chunks;
using detail::resolve_threads;


// e^x for x <= 0, to about 1e-15 relative: range reduction x = k ln2 + r with
// |r| <= ln2/2 and a degree-12 Taylor polynomial. Branch-free so the weight
// loop vectorises; arguments below -700 (e^-700 < 1e-304) give exactly 0.
// w[k] = exp(x_k), x_k = -t2[k] a - h[k]^2 b <= 0, to about 1e-15 relative:
// range reduction x = k ln2 + r with |r| <= ln2/2 and a degree-12 Taylor
// polynomial; arguments below -700 (e^-700 < 1e-304) give exactly 0. Written
// branch-free and lane-wise so it vectorises, and the vector (AVX2) and scalar
// clones compute the same bits; the sums stay scalar and in order in the caller.
__attribute__((target_clones("avx2", "default"))) void gaussian_weights(const double* t2, const double* h, int n,
                                                                         double a, double b, double* w) {
  constexpr double log2e = 1.4426950408889634074;
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  constexpr double shifter = 0x1.8p52;  // adding it rounds to an integer held in the low mantissa bits
  for (int i = 0; i < n; ++i) {
    const double x0 = -t2[i] * a - h[i] * h[i] * b;
    const double x = x0 < -700.0 ? -700.0 : x0;
    const double t = x * log2e + shifter;
    const double k = t - shifter;
    const double r = (x - k * ln2_hi) - k * ln2_lo;
    double p = 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    const std::uint64_t bits = (std::bit_cast<std::uint64_t>(t) + 1023) << 52;
    const double v = p * std::bit_cast<double>(bits);
    w[i] = x0 < -700.0 ? 0.0 : v;
  }
}

// Per-vertex normals in slot order: sum of the incident (k-ring) face normals,
// area-weighted (raw cross products) or unit, normalised; zero if undefined.
std::vector<Vec3> compute_normals(const std::vector<Vec3>& p, const MeshTopology& t, int rings,
                                  NormalWeighting weighting, int threads) {
  const std::size_t n = p.size();
  std::vector<Vec3> normals(n, Vec3(0, 0, 0));
  auto face_normal = [&](int f) {
    const auto& c = t.faces[f];
    Vec3 fn = OpenMesh::cross(p[c[1]] - p[c[0]], p[c[2]] - p[c[0]]);  // |fn| = 2 area
    if (weighting == NormalWeighting::UnitSum) {
      double l = fn.norm();
      fn = l > 0 ? fn / l : Vec3(0, 0, 0);
    }
    return fn;
  };
  auto finish = [](const Vec3& s) {
    double l = s.norm();
    return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
  };
  if (rings <= 1) {
    parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t v = b; v < e; ++v) {
        Vec3 s(0, 0, 0);
        for (int k = t.vf_off[v]; k < t.vf_off[v + 1]; ++k) s += face_normal(t.vf[k]);
        normals[v] = finish(s);
      }
    });
    return normals;
  }
  // k-ring: faces incident to any vertex within k edges, each counted once, in
  // breadth-first order (fixed for a mesh).
  struct alignas(64) Marks {
    std::vector<std::uint32_t> v, f;
    std::uint32_t epoch = 0;
    std::vector<int> frontier, next;
  };
  std::vector<Marks> marks(threads);
  for (auto& m : marks) m.v.assign(n, 0), m.f.assign(t.faces.size(), 0);
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int w) {
    Marks& m = marks[w];
    for (std::size_t v = b; v < e; ++v) {
      const std::uint32_t stamp = ++m.epoch;
      Vec3 s(0, 0, 0);
      m.frontier.assign(1, static_cast<int>(v));
      m.v[v] = stamp;
      for (int r = 0; r < rings && !m.frontier.empty(); ++r) {
        m.next.clear();
        for (int u : m.frontier) {
          for (int k = t.vf_off[u]; k < t.vf_off[u + 1]; ++k) {
            int f = t.vf[k];
            if (m.f[f] != stamp) m.f[f] = stamp, s += face_normal(f);
          }
          for (int k = t.vv_off[u]; k < t.vv_off[u + 1]; ++k) {
            int q = t.vv[k];
            if (m.v[q] != stamp) m.v[q] = stamp, m.next.push_back(q);
          }
        }
        std::swap(m.frontier, m.next);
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
  std::unordered_map<std::uint64_t, std::pair<int, int>> cells;  // key -> [begin, end) of `members`
  std::vector<int> members;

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
  g.members.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    g.members[i] = keyed[i].second;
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

static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions are read as a flat double array");

// Per-thread scratch, on its own cache lines so threads do not share them.
struct alignas(64) Scratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<int> queue;
  std::vector<double> t2, h, w;  // per neighbour: squared distance, offset, weight
};

BilateralStats step_impl(Mesh& mesh, const BilateralParams& params, const MeshTopology& topo,
                         const ProgressFn& progress) {
  validate(params);
  const int threads = resolve_threads(params.threads);
  const std::size_t n = topo.n_vertices;
  BilateralStats stats;
  if (params.preserve_volume) {
    auto vi = signed_volume(mesh);
    stats.volume_before = vi.volume;
    stats.volume_closed_virtually = vi.loops_closed > 0;
  }
  std::vector<Vec3> p(n);
  for (std::size_t s = 0; s < n; ++s) p[s] = mesh.point(mesh.vertex_handle(topo.order[s]));
  const std::vector<Vec3> normals = compute_normals(p, topo, params.normal_rings, params.normal_weighting, threads);

  // Adaptive: sigma_c per vertex = shortest incident edge, rho = 2 sigma_c.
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
      // Radii vary: cells of the mean radius stay small, and each query scans as
      // many cells as its own radius needs.
      double sum = 0;
      std::size_t cnt = 0;
      for (double s : sigma_c_v)
        if (s > 0) sum += 2 * s, ++cnt;
      cell = cnt ? sum / cnt : 1;
    }
    if (!(cell > 0) || !std::isfinite(cell)) cell = 1;
    grid = build_grid(p, topo, cell);
  }

  std::vector<double> offset(n, 0.0);  // signed displacement along the normal
  std::vector<int> nbr_count(n, -1);   // -1: stays (no normal, no neighbours or zero normaliser)
  std::vector<Scratch> scratch(threads);
  for (auto& s : scratch) {
    if (params.neighborhood == Neighborhood::Connected) s.stamp.assign(n, 0);
    s.queue.resize(256);
    s.t2.resize(256);
    s.h.resize(256);
  }
  const double inv2sc2_fixed = 1.0 / (2 * params.sigma_c * params.sigma_c);
  const double inv2ss2_fixed = 1.0 / (2 * params.sigma_s * params.sigma_s);
  const bool connected = params.neighborhood == Neighborhood::Connected;

  bool finished = parallel_chunks(n, threads, progress, [&](std::size_t b, std::size_t e, int w) {
    Scratch& s = scratch[w];
    for (std::size_t vi = b; vi < e; ++vi) {
      const Vec3 nv = normals[vi];
      if (topo.isolated[vi] || nv.sqrnorm() == 0) continue;
      const Vec3 v = p[vi];
      double rho = rho_fixed, inv2sc2 = inv2sc2_fixed, inv2ss2 = inv2ss2_fixed;
      if (params.adaptive) {
        const double sc = sigma_c_v[vi];
        if (!(sc > 0)) continue;
        rho = 2 * sc;
        inv2sc2 = 1.0 / (2 * sc * sc);
      }
      const double rho2 = rho * rho;
      // Gather (t^2, h) of every neighbour within rho, in a fixed order.
      int count = 0;
      if (connected) {
        // Breadth-first over mesh edges, expanding only through vertices within
        // rho. Raw arrays: this loop is most of the filter's time.
        std::uint32_t stamp = ++s.epoch;
        if (stamp == 0) {  // wrapped: clear the marks
          std::fill(s.stamp.begin(), s.stamp.end(), 0);
          stamp = s.epoch = 1;
        }
        const int* off = topo.vv_off.data();
        const int* adj = topo.vv.data();
        const double* P = p[0].data();
        std::uint32_t* mark = s.stamp.data();
        const double vx = v[0], vy = v[1], vz = v[2], nx = nv[0], ny = nv[1], nz = nv[2];
        std::size_t qn = 1, cnt = 0;
        if (s.queue.size() < 64) s.queue.resize(64);
        s.queue[0] = static_cast<int>(vi);
        mark[vi] = stamp;
        for (std::size_t qi = 0; qi < qn; ++qi) {
          const int u = s.queue[qi];
          const int kb = off[u], ke = off[u + 1];
          // Room for every neighbour of u, so the inner loop needs no checks.
          if (qn + (ke - kb) > s.queue.size()) s.queue.resize(2 * (qn + (ke - kb)));
          if (cnt + (ke - kb) > s.t2.size()) s.t2.resize(2 * (cnt + (ke - kb))), s.h.resize(s.t2.size());
          int* queue = s.queue.data();
          double* T2 = s.t2.data();
          double* H = s.h.data();
          for (int k = kb; k < ke; ++k) {
            const int q = adj[k];
            if (mark[q] == stamp) continue;
            mark[q] = stamp;
            const double dx = P[3 * q] - vx, dy = P[3 * q + 1] - vy, dz = P[3 * q + 2] - vz;
            const double t2 = dx * dx + dy * dy + dz * dz;
            if (!(t2 < rho2)) continue;
            T2[cnt] = t2;
            H[cnt] = nx * dx + ny * dy + nz * dz;
            ++cnt;
            queue[qn++] = q;
          }
        }
        count = static_cast<int>(cnt);
      } else {
        const auto c = grid.coord(v);
        const std::int64_t r = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(rho / grid.cell)));
        for (std::int64_t x = c[0] - r; x <= c[0] + r; ++x)
          for (std::int64_t y = c[1] - r; y <= c[1] + r; ++y)
            for (std::int64_t z = c[2] - r; z <= c[2] + r; ++z) {
              auto it = grid.cells.find(Grid::key(x, y, z));
              if (it == grid.cells.end()) continue;
              const std::size_t room = static_cast<std::size_t>(count + it->second.second - it->second.first);
              if (room > s.t2.size()) s.t2.resize(2 * room), s.h.resize(2 * room);
              for (int k = it->second.first; k < it->second.second; ++k) {
                const int q = grid.members[k];
                if (q == static_cast<int>(vi)) continue;
                const Vec3 d = p[q] - v;
                const double t2 = d.sqrnorm();
                if (!(t2 < rho2)) continue;
                s.t2[count] = t2;
                s.h[count] = OpenMesh::dot(nv, d);
                ++count;
              }
            }
      }
      if (count == 0) continue;
      if (params.adaptive) {
        double m1 = 0, m2 = 0;
        for (int k = 0; k < count; ++k) m1 += std::abs(s.h[k]), m2 += s.h[k] * s.h[k];
        m1 /= count;
        m2 /= count;
        const double ss = std::sqrt(std::max(0.0, m2 - m1 * m1));
        if (!(ss > 0)) continue;  // all offsets alike: nothing to tell noise from shape
        inv2ss2 = 1.0 / (2 * ss * ss);
      }
      if (s.w.size() < static_cast<std::size_t>(count)) s.w.resize(2 * static_cast<std::size_t>(count));
      gaussian_weights(s.t2.data(), s.h.data(), count, inv2sc2, inv2ss2, s.w.data());
      const double* h = s.h.data();
      const double* wgt = s.w.data();
      double sum = 0, norm = 0;
      for (int k = 0; k < count; ++k) {
        sum += wgt[k] * h[k];
        norm += wgt[k];
      }
      if (params.include_self) norm += 1.0;  // t = 0, h = 0: weight 1, no offset
      if (!(norm > 0)) continue;
      const double d = sum / norm;
      if (!std::isfinite(d)) continue;
      offset[vi] = d;
      nbr_count[vi] = count;
    }
  });
  if (!finished) throw Error("cancelled");

  // Apply all displacements at once; stats in slot order (fixed for a mesh).
  double total = 0;
  std::size_t nbr_sum = 0;
  for (std::size_t vi = 0; vi < n; ++vi) {
    if (nbr_count[vi] < 0) {
      ++stats.vertices_fixed;
      continue;
    }
    ++stats.vertices_moved;
    nbr_sum += static_cast<std::size_t>(nbr_count[vi]);
    const double l = std::abs(offset[vi]);
    auto vh = mesh.vertex_handle(topo.order[vi]);
    mesh.set_point(vh, p[vi] + normals[vi] * offset[vi]);
    total += l;
    stats.max_displacement = std::max(stats.max_displacement, l);
  }
  stats.mean_neighbours = stats.vertices_moved ? static_cast<double>(nbr_sum) / stats.vertices_moved : 0;
  stats.mean_displacement = stats.vertices_moved ? total / stats.vertices_moved : 0;
  if (params.preserve_volume) {
    stats.volume_scale = restore_volume(mesh, stats.volume_before);
    stats.volume_after = signed_volume(mesh).volume;
  }
  return stats;
}

void check_topology(const Mesh& mesh, const MeshTopology& topology) {
  if (topology.n_vertices != mesh.n_vertices() || topology.n_faces != mesh.n_faces())
    throw InvalidArgument("topology was built for another mesh (" + std::to_string(topology.n_vertices) +
                          " vertices, " + std::to_string(topology.n_faces) + " faces)");
}

}  // namespace

BilateralStats bilateral_step(Mesh& mesh, const BilateralParams& params, const ProgressFn& progress) {
  validate(params);
  return step_impl(mesh, params, build_topology(mesh), progress);
}

BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              const ProgressFn& progress) {
  check_topology(mesh, topology);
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
  const MeshTopology topo = build_topology(mesh);
  std::vector<Vec3> p(topo.n_vertices);
  for (std::size_t s = 0; s < p.size(); ++s) p[s] = mesh.point(mesh.vertex_handle(topo.order[s]));
  auto in_slots = compute_normals(p, topo, rings, weighting, resolve_threads(threads));
  std::vector<Vec3> out(p.size());
  for (std::size_t s = 0; s < p.size(); ++s) out[topo.order[s]] = in_slots[s];
  return out;
}

void laplacian_smooth(Mesh& mesh, double lambda, int iterations) {
  std::vector<Vec3> p = positions(mesh);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> next = p;
    for (auto v : mesh.vertices()) {
      Vec3 c(0, 0, 0);
      int k = 0;
      for (auto w : mesh.vv_range(v)) c += p[w.idx()], ++k;
      if (k) next[v.idx()] = p[v.idx()] + lambda * (c / k - p[v.idx()]);
    }
    p.swap(next);
  }
  set_positions(mesh, p);
}

}  // namespace bmd
