#include "topology.h"

#include "errors.h"
#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>
#include <utility>

namespace bmd {
namespace {

// Spreads the low 21 bits of x so two zero bits separate each (for 3D Morton codes).
std::uint64_t spread3(std::uint64_t x) {
  x &= 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

using Key = std::pair<std::uint64_t, int>;

// Sorts `key` with both halves sorted on their own threads, then merged:
// the keys are distinct (index as tie-break), so the order is the one
// std::sort gives, for any thread count.
void sort_keys(std::vector<Key>& key, int threads) {
  if (threads < 2 || key.size() < 2 * detail::kParallelChunk) {
    std::sort(key.begin(), key.end());
    return;
  }
  const auto mid = key.begin() + static_cast<std::ptrdiff_t>(key.size() / 2);
  detail::parallel_chunks(2, 2, nullptr, [&](std::size_t half, std::size_t, int) {
    if (half == 0) std::sort(key.begin(), mid);
    else std::sort(mid, key.end());
  }, 1);
  std::inplace_merge(key.begin(), mid, key.end());
}

}  // namespace

std::vector<int> morton_order(const Mesh& mesh) {
  const int threads = detail::resolve_threads(0);
  const std::size_t n = mesh.n_vertices();
  const double inf = std::numeric_limits<double>::infinity();
  // The box: min and max are exact, so per-chunk boxes combine to the same box.
  const std::size_t chunks = (n + detail::kParallelChunk - 1) / detail::kParallelChunk;
  std::vector<Vec3> clo(chunks, Vec3(inf, inf, inf)), chi(chunks, Vec3(-inf, -inf, -inf));
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    Vec3 lo = clo[b / detail::kParallelChunk], hi = chi[b / detail::kParallelChunk];  // locals: no shared lines
    for (std::size_t v = b; v < e; ++v) {
      const Vec3& p = mesh.point(Mesh::VertexHandle(static_cast<int>(v)));
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) lo.minimize(p), hi.maximize(p);
    }
    clo[b / detail::kParallelChunk] = lo, chi[b / detail::kParallelChunk] = hi;
  });
  Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (std::size_t c = 0; c < chunks; ++c) lo.minimize(clo[c]), hi.maximize(chi[c]);
  double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.0});
  double scale = ext > 0 ? (double((1 << 21) - 1)) / ext : 0;
  std::vector<Key> key(n);
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t v = b; v < e; ++v) {
      const Vec3& p = mesh.point(Mesh::VertexHandle(static_cast<int>(v)));
      std::uint64_t c[3];
      for (int k = 0; k < 3; ++k) {
        double q = (p[k] - lo[k]) * scale;
        c[k] = (q >= 0 && q < double(1 << 21)) ? static_cast<std::uint64_t>(q) : 0;  // non-finite: cell 0
      }
      key[v] = {spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2, static_cast<int>(v)};
    }
  });
  sort_keys(key, threads);  // ties broken by index: a fixed order
  std::vector<int> order(n);
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) order[i] = key[i].second;
  });
  return order;
}

std::vector<int> counting_order(std::span<const int> key, std::size_t n_keys) {
  std::vector<int> start(n_keys + 1, 0);
  for (const int k : key) ++start[std::size_t(k) + 1];
  for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  std::vector<int> out(key.size());
  for (std::size_t i = 0; i < key.size(); ++i) out[std::size_t(start[std::size_t(key[i])]++)] = static_cast<int>(i);
  return out;
}

MeshTopology build_topology(const Mesh& mesh, VertexOrder order) {
  static std::atomic<std::uint64_t> next_id{1};
  MeshTopology t;
  t.id = next_id.fetch_add(1);
  const std::size_t n = mesh.n_vertices();
  t.n_vertices = n;
  t.n_faces = mesh.n_faces();
  const int threads = detail::resolve_threads(0);
  if (order == VertexOrder::Morton) {
    t.order = morton_order(mesh);
  } else {
    t.order.resize(n);
    for (std::size_t i = 0; i < n; ++i) t.order[i] = static_cast<int>(i);
  }
  std::vector<int> slot(n);
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) slot[t.order[i]] = static_cast<int>(i);
  });
  // Counts per vertex from a pass over the faces (a face has one outgoing
  // halfedge at each corner) and one over the halfedges for the boundary's
  // (no face): the neighbours are the outgoing halfedges, so nv = nf + nb at
  // any vertex, two boundary fans included. Sequential passes over the
  // arrays instead of a circulation around every vertex. Then offsets, then
  // the lists: every slot is written by the one thread that has its chunk.
  std::vector<int> nf(n, 0), nb(n, 0);
  detail::parallel_chunks(mesh.n_faces(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      auto h = mesh.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));
      for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h))
        std::atomic_ref<int>(nf[std::size_t(mesh.from_vertex_handle(h).idx())]).fetch_add(1, std::memory_order_relaxed);
    }
  });
  detail::parallel_chunks(mesh.n_halfedges(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const Mesh::HalfedgeHandle h(static_cast<int>(i));
      if (mesh.is_boundary(h))
        std::atomic_ref<int>(nb[std::size_t(mesh.from_vertex_handle(h).idx())]).fetch_add(1, std::memory_order_relaxed);
    }
  });
  t.vv_off.assign(n + 1, 0);
  t.vf_off.assign(n + 1, 0);
  t.isolated.assign(n, 0);
  t.boundary.assign(n, 0);
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) {
      const auto v = std::size_t(t.order[s]);
      t.vv_off[s + 1] = nf[v] + nb[v];
      t.vf_off[s + 1] = nf[v];
      t.isolated[s] = nf[v] == 0;
      t.boundary[s] = mesh.is_boundary(mesh.vertex_handle(int(v)));
    }
  });
  std::vector<int>().swap(nf);
  std::vector<int>().swap(nb);
  for (std::size_t s = 0; s < n; ++s) {
    t.vv_off[s + 1] += t.vv_off[s];
    t.vf_off[s + 1] += t.vf_off[s];
  }
  t.vv.resize(t.vv_off[n]);
  t.vf.resize(t.vf_off[n]);
  detail::parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) {
      int a = t.vv_off[s], c = t.vf_off[s];
      for (auto h : mesh.voh_range(mesh.vertex_handle(t.order[s]))) {
        t.vv[a++] = slot[mesh.to_vertex_handle(h).idx()];
        if (!mesh.is_boundary(h)) t.vf[c++] = mesh.face_handle(h).idx();
      }
    }
  });
  t.faces.resize(mesh.n_faces());
  detail::parallel_chunks(mesh.n_faces(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      auto h = mesh.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));
      for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h))
        t.faces[f][k] = slot[mesh.from_vertex_handle(h).idx()];
    }
  });
  return t;
}

std::size_t topology_bytes(const MeshTopology& t) {
  return (t.order.capacity() + t.vv_off.capacity() + t.vv.capacity() + t.vf_off.capacity() + t.vf.capacity()) *
             sizeof(int) +
         t.faces.capacity() * sizeof(t.faces[0]) + t.isolated.capacity() + t.boundary.capacity();
}

void check_connectivity(const Mesh& mesh, const MeshTopology& t, const char* who) {
  bool same = mesh.n_vertices() == t.n_vertices && mesh.n_faces() == t.n_faces;
  for (std::size_t f = 0; same && f < t.n_faces; ++f) {
    auto h = mesh.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));
    for (int k = 0; same && k < 3; ++k, h = mesh.next_halfedge_handle(h))
      same = mesh.from_vertex_handle(h).idx() == t.order[std::size_t(t.faces[f][k])];
    same = same && h == mesh.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));  // a triangle
  }
  if (!same)
    throw InvalidArgument(std::string(who) + " was built for another mesh (" + std::to_string(t.n_vertices) +
                          " vertices, " + std::to_string(t.n_faces) + " faces)");
}

}  // namespace bmd
