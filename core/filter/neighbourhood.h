// Neighbourhoods of the filter (internal header, not installed). Model units:
// positions, squared distances t^2 and offsets h as the mesh stores them.
//
// The paper's neighbourhood of a vertex v is connected: the vertices reached
// from v over mesh edges without leaving the ball |q - v| < rho. It is found
// by grow_connected below, the one breadth-first search of the core (the
// filter, its candidate lists, the reference, the parameter estimate). The
// `ball` alternative takes every surface vertex within rho from a hash grid.
// Candidate lists (see record_list) let repeated steps skip the search.
#pragma once

#include "core/filter/bilateral.h"
#include "core/mesh.h"
#include "core/parallel.h"
#include "core/topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bmd::detail {

// What grow_connected does with a vertex it tests.
enum class Visit { Skip, Enter, Stop };

// Breadth-first over mesh edges from the seeds queue[0, qn): every neighbour
// q of a queued vertex is tested once (`seen(q)` marks it and says whether it
// was marked before) and enter(q, from, qn) decides: Enter queues it (and
// grows from it later; `from` is the queue index it was reached from), Skip
// leaves it, Stop abandons the search (returns -1). ring(u) gives u's
// neighbours as a [begin, end) pair of int pointers; room(qn, degree) returns
// the queue with space for qn + degree entries. Returns the queue's length.
// Inlined into each caller: it is the filter's inner loop.
template <class Ring, class Seen, class Room, class Enter>
__attribute__((always_inline)) inline std::ptrdiff_t grow_connected(int* queue, std::size_t qn, Ring&& ring,
                                                                    Seen&& seen, Room&& room, Enter&& enter) {
  for (std::size_t qi = 0; qi < qn; ++qi) {
    const int u = queue[qi];
    const auto [begin, end] = ring(u);
    queue = room(qn, static_cast<std::size_t>(end - begin));
    for (const int* k = begin; k != end; ++k) {
      const int q = *k;
      if (seen(q)) continue;
      const Visit v = enter(q, qi, qn);
      if (v == Visit::Enter) queue[qn++] = q;
      else if (v == Visit::Stop) return -1;
    }
  }
  return static_cast<std::ptrdiff_t>(qn);
}

// grow_connected on an OpenMesh mesh (no topology: the parameter estimate and
// the reference filter): the seeds, then every vertex reached through
// vertices for which inside(index) holds, in visit order. Seeds are grown
// from whether or not they are inside.
template <class Inside>
std::vector<int> grow_connected(const Mesh& mesh, std::span<const int> seeds, Inside&& inside) {
  std::vector<char> marked(mesh.n_vertices(), 0);
  std::vector<int> queue, ring;
  for (int s : seeds)
    if (!marked[s]) marked[s] = 1, queue.push_back(s);
  const std::size_t n = grow_connected(
      queue.data(), queue.size(),
      [&](int u) {
        ring.clear();
        for (auto w : mesh.vv_range(Mesh::VertexHandle(u))) ring.push_back(w.idx());
        return std::pair<const int*, const int*>(ring.data(), ring.data() + ring.size());
      },
      [&](int q) { return std::exchange(marked[q], 1) != 0; },
      [&](std::size_t qn, std::size_t degree) {
        if (queue.size() < qn + degree) queue.resize(2 * (qn + degree));
        return queue.data();
      },
      [&](int q, std::size_t, std::size_t) { return inside(q) ? Visit::Enter : Visit::Skip; });
  queue.resize(n);
  return queue;
}

// A centre of the filter: position, unit normal, squared radius.
struct Centre {
  double x, y, z, nx, ny, nz, rho2;
};

// The squared radius every neighbour test compares t^2 < rho2 against.
// Strict (a neighbour at exactly rho is out), except under the GNF options
// (adaptive, AdaptiveSigmaS::WithCentreGnf): the GNF code includes
// |q - v| <= 2 sigma_c, so the bound is the next double above rho^2, which
// makes t^2 < rho2 the same test as t^2 <= rho^2 in every loop and kernel.
inline double ball_radius2(double rho, bool inclusive) {
  const double r2 = rho * rho;
  return inclusive ? std::nextafter(r2, std::numeric_limits<double>::infinity()) : r2;
}
inline bool gnf_inclusive(const BilateralParams& p) {
  return p.adaptive && p.adaptive_sigma_s == AdaptiveSigmaS::WithCentreGnf;
}

// Per-thread scratch, on its own cache lines so threads do not share them.
struct alignas(64) Scratch {
  std::vector<std::uint32_t> stamp;  // per slot: id of the last search that reached it
  std::uint32_t epoch = 0;
  std::vector<int> queue;
  std::vector<double> t2, h, w, wh;  // per neighbour: squared distance, offset, weight, weight * offset
  std::vector<double> pt2, ph;       // per list entry (vector gather)
  std::vector<double> bt2, bh;       // a batch of neighbourhoods, each padded to whole vectors
  std::vector<std::uint8_t> from;    // list recording: per inner vertex, its parent's queue index

  // A fresh id for a search; `span` consecutive ids are reserved (a list search
  // marks each vertex with id + its queue index).
  std::uint32_t next_stamp(std::uint32_t span = 1) {
    if (epoch > std::numeric_limits<std::uint32_t>::max() - 2 * span) {  // about to wrap: clear the marks
      std::fill(stamp.begin(), stamp.end(), 0);
      epoch = 0;
    }
    const std::uint32_t id = epoch + 1;
    epoch += span;
    return id;
  }
  void room(std::size_t count) {
    if (t2.size() < count) t2.resize(2 * count), h.resize(2 * count);
  }
  std::size_t bytes() const {
    return stamp.capacity() * 4 + queue.capacity() * 4 + from.capacity() +
           (t2.capacity() + h.capacity() + w.capacity() + wh.capacity() + pt2.capacity() + ph.capacity() +
            bt2.capacity() + bh.capacity()) *
               8;
  }
};

// The connected neighbourhood of slot `vi` (positions P, x y z per slot):
// (t^2, h) of the vertices reached go to s.t2, s.h; returns their count.
inline int search_vertex(Scratch& s, const MeshTopology& topo, const double* P, int vi, const Centre& c) {
  const std::uint32_t stamp = s.next_stamp();
  const int* off = topo.vv_off.data();
  const int* adj = topo.vv.data();
  std::uint32_t* mark = s.stamp.data();
  if (s.queue.size() < 64) s.queue.resize(64);
  s.queue[0] = vi;
  mark[vi] = stamp;
  double* T2 = nullptr;
  double* H = nullptr;
  const std::ptrdiff_t qn = grow_connected(
      s.queue.data(), 1, [&](int u) { return std::pair(adj + off[u], adj + off[u + 1]); },
      [&](int q) {
        if (mark[q] == stamp) return true;
        mark[q] = stamp;
        return false;
      },
      [&](std::size_t qn, std::size_t degree) {
        // Room for every neighbour of u, so the inner loop needs no checks.
        if (qn + degree > s.queue.size()) s.queue.resize(2 * (qn + degree));
        s.room(qn - 1 + degree);
        T2 = s.t2.data();
        H = s.h.data();
        return s.queue.data();
      },
      [&](int q, std::size_t, std::size_t qn) {
        const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
        const double t2 = dx * dx + dy * dy + dz * dz;
        if (!(t2 < c.rho2)) return Visit::Skip;
        T2[qn - 1] = t2;
        H[qn - 1] = c.nx * dx + c.ny * dy + c.nz * dz;
        return Visit::Enter;
      });
  return static_cast<int>(qn - 1);  // v itself is not its own neighbour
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

// Cells of side `cell` over the non-isolated slots of p.
Grid build_grid(const std::vector<Vec3>& p, const MeshTopology& t, double cell);

// The ball neighbourhood of slot `vi`: every other grid member within rho.
inline int ball_search(Scratch& s, const Grid& grid, const double* P, int vi, const Centre& c) {
  const double rho = std::sqrt(c.rho2);
  const auto gc = grid.coord(Vec3(P[3 * vi], P[3 * vi + 1], P[3 * vi + 2]));
  const std::int64_t r = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(rho / grid.cell)));
  int count = 0;
  for (std::int64_t x = gc[0] - r; x <= gc[0] + r; ++x)
    for (std::int64_t y = gc[1] - r; y <= gc[1] + r; ++y)
      for (std::int64_t z = gc[2] - r; z <= gc[2] + r; ++z) {
        auto it = grid.cells.find(Grid::key(x, y, z));
        if (it == grid.cells.end()) continue;
        s.room(static_cast<std::size_t>(count + it->second.second - it->second.first));
        for (int k = it->second.first; k < it->second.second; ++k) {
          const int q = grid.members[k];
          if (q == vi) continue;
          const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
          const double t2 = dx * dx + dy * dy + dz * dz;
          if (!(t2 < c.rho2)) continue;
          s.t2[count] = t2;
          s.h[count] = c.nx * dx + c.ny * dy + c.nz * dz;
          ++count;
        }
      }
  return count;
}

}  // namespace bmd::detail
