// Vertex normals: the k-ring and unit-sum variants, and the public
// filter_normals, area_normals_float and area_weighted_vertex_normals.
// Normals are unit vectors; positions in model units.
#include "core/filter/normals.h"

#include "core/errors.h"
#include "core/filter/step.h"
#include "core/parallel.h"

#include <algorithm>
#include <cstdint>
#include <string>

namespace bmd {
namespace detail {

Vec3 area_normal(const Mesh& mesh, Mesh::VertexHandle v) {
  // The ring and face lists as the topology builds them (build_topology).
  thread_local std::vector<Vec3> ring;
  thread_local std::vector<std::array<const Vec3*, 3>> faces;
  ring.clear();
  faces.clear();
  for (auto h : mesh.voh_range(v)) {
    ring.push_back(mesh.point(mesh.to_vertex_handle(h)));
    if (mesh.is_boundary(h)) continue;
    auto fh = mesh.halfedge_handle(mesh.face_handle(h));
    std::array<const Vec3*, 3> f;
    for (int k = 0; k < 3; ++k, fh = mesh.next_halfedge_handle(fh)) f[k] = &mesh.point(mesh.from_vertex_handle(fh));
    faces.push_back(f);
  }
  return area_normal(
      mesh.point(v), static_cast<int>(ring.size()), static_cast<int>(faces.size()),
      [&](int k) -> const Vec3& { return ring[k]; }, [&](int k) { return faces[k]; });
}

Vec3 area_normal_by_faces(const Mesh& mesh, Mesh::VertexHandle v) {
  thread_local std::vector<std::array<const Vec3*, 3>> faces;
  faces.clear();
  for (auto f : mesh.vf_range(v)) {
    auto h = mesh.halfedge_handle(f);
    faces.push_back({&mesh.point(mesh.to_vertex_handle(h)), &mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))),
                     &mesh.point(mesh.from_vertex_handle(h))});
  }
  // No ring: the face branch.
  return area_normal(
      mesh.point(v), 0, static_cast<int>(faces.size()), [&](int) -> const Vec3& { return mesh.point(v); },
      [&](int k) { return faces[k]; });
}

// The mesh's positions in slot order (plus `spare` zero entries past the
// end), copied on `threads` threads: every pass over the adjacency reads these,
// so that a vertex and its neighbours sit close together in memory.
void slot_positions(const Mesh& mesh, const MeshTopology& topo, int threads, std::vector<Vec3>& p,
                    std::size_t spare) {
  const std::size_t n = topo.n_vertices;
  p.resize(n + spare);
  std::fill(p.begin() + static_cast<std::ptrdiff_t>(n), p.end(), Vec3(0, 0, 0));
  const Vec3* points = n ? mesh.points() : nullptr;
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) p[s] = points[topo.order[s]];
  });
}

void compute_normals(const std::vector<Vec3>& p, const MeshTopology& t, int rings, NormalWeighting weighting,
                     int threads, std::vector<Vec3>& normals) {
  const std::size_t n = t.n_vertices;  // p may hold padding past the last vertex
  normals.assign(n, Vec3(0, 0, 0));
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
        if (weighting == NormalWeighting::Area) {
          normals[v] = area_normal(p.data(), t, v);
          continue;
        }
        Vec3 s(0, 0, 0);
        for (int k = t.vf_off[v]; k < t.vf_off[v + 1]; ++k) s += face_normal(t.vf[k]);
        normals[v] = finish(s);
      }
    });
    return;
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
}

}  // namespace detail

using detail::parallel_chunks;
using detail::resolve_threads;

using detail::check_topology;

std::vector<Vec3> area_weighted_vertex_normals(const Mesh& mesh) {
  std::vector<Vec3> n(mesh.n_vertices());
  for (auto v : mesh.vertices()) n[v.idx()] = detail::area_normal(mesh, v);
  return n;
}

std::vector<Vec3> filter_normals(const Mesh& mesh, int rings, NormalWeighting weighting, int threads) {
  if (rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(rings) + ")");
  return filter_normals(mesh, build_topology(mesh), rings, weighting, threads);
}

std::vector<Vec3> filter_normals(const Mesh& mesh, const MeshTopology& topo, int rings, NormalWeighting weighting,
                                 int threads) {
  if (rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(rings) + ")");
  check_topology(mesh, topo);
  threads = resolve_threads(threads);
  std::vector<Vec3> p;
  detail::slot_positions(mesh, topo, threads, p);
  std::vector<Vec3> in_slots;
  detail::compute_normals(p, topo, rings, weighting, threads, in_slots);
  std::vector<Vec3> out(p.size());
  parallel_chunks(p.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) out[topo.order[s]] = in_slots[s];
  });
  return out;
}

void area_normals_float(const Mesh& mesh, const MeshTopology& topo, std::span<float> xyz, int threads) {
  check_topology(mesh, topo);
  if (xyz.size() != 3 * topo.n_vertices)
    throw InvalidArgument("normals need " + std::to_string(3 * topo.n_vertices) + " floats (got " +
                          std::to_string(xyz.size()) + ")");
  // The slot-ordered copy first (reading the mesh through `order` in the
  // rings is several times slower).
  threads = resolve_threads(threads);
  const std::size_t n = topo.n_vertices;
  std::vector<Vec3> p;
  detail::slot_positions(mesh, topo, threads, p);
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) {
      const Vec3 nv = detail::area_normal(p.data(), topo, s);
      float* out = &xyz[3 * static_cast<std::size_t>(topo.order[s])];
      for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(nv[k]);
    }
  });
}

}  // namespace bmd
