#include "topology.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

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

}  // namespace

std::vector<int> morton_order(const Mesh& mesh) {
  const std::size_t n = mesh.n_vertices();
  double inf = std::numeric_limits<double>::infinity();
  Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) lo.minimize(p), hi.maximize(p);
  }
  double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.0});
  double scale = ext > 0 ? (double((1 << 21) - 1)) / ext : 0;
  std::vector<std::pair<std::uint64_t, int>> key(n);
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    std::uint64_t c[3];
    for (int k = 0; k < 3; ++k) {
      double q = (p[k] - lo[k]) * scale;
      c[k] = (q >= 0 && q < double(1 << 21)) ? static_cast<std::uint64_t>(q) : 0;  // non-finite: cell 0
    }
    key[v.idx()] = {spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2, v.idx()};
  }
  std::sort(key.begin(), key.end());  // ties broken by index: a fixed order
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = key[i].second;
  return order;
}

MeshTopology build_topology(const Mesh& mesh) {
  static std::atomic<std::uint64_t> next_id{1};
  MeshTopology t;
  t.id = next_id.fetch_add(1);
  const std::size_t n = mesh.n_vertices();
  t.n_vertices = n;
  t.n_faces = mesh.n_faces();
  t.order = morton_order(mesh);
  std::vector<int> slot(n);
  for (std::size_t i = 0; i < n; ++i) slot[t.order[i]] = static_cast<int>(i);
  t.vv_off.assign(n + 1, 0);
  t.vf_off.assign(n + 1, 0);
  t.isolated.assign(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    auto v = mesh.vertex_handle(t.order[s]);
    int nv = 0, nf = 0;
    for (auto h : mesh.voh_range(v)) {
      ++nv;
      nf += !mesh.is_boundary(h);
    }
    t.vv_off[s + 1] = t.vv_off[s] + nv;
    t.vf_off[s + 1] = t.vf_off[s] + nf;
    t.isolated[s] = nf == 0;
  }
  t.vv.resize(t.vv_off[n]);
  t.vf.resize(t.vf_off[n]);
  for (std::size_t s = 0; s < n; ++s) {
    int a = t.vv_off[s], b = t.vf_off[s];
    for (auto h : mesh.voh_range(mesh.vertex_handle(t.order[s]))) {
      t.vv[a++] = slot[mesh.to_vertex_handle(h).idx()];
      if (!mesh.is_boundary(h)) t.vf[b++] = mesh.face_handle(h).idx();
    }
  }
  t.faces.resize(mesh.n_faces());
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h))
      t.faces[f.idx()][k] = slot[mesh.from_vertex_handle(h).idx()];
  }
  return t;
}

std::size_t topology_bytes(const MeshTopology& t) {
  return (t.order.capacity() + t.vv_off.capacity() + t.vv.capacity() + t.vf_off.capacity() + t.vf.capacity()) *
             sizeof(int) +
         t.faces.capacity() * sizeof(t.faces[0]) + t.isolated.capacity();
}

}  // namespace bmd
