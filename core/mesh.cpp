#include "mesh.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace bmd {
namespace {

// Removes the one property of `Data` from a container's range, found by its
// type: AttribKernelT keeps its handle private.
template <class Handle, class Data, class Range>
void drop_data_property(Mesh& mesh, const Range& props) {
  int index = 0;
  for (auto it = props.first; it != props.second; ++it, ++index) {
    if (*it && dynamic_cast<const OpenMesh::PropertyT<Data>*>(*it)) {
      Handle h(index);
      mesh.remove_property(h);
      return;
    }
  }
}

}  // namespace

Mesh::Mesh() {
  drop_data_property<OpenMesh::VPropHandleT<VertexData>, VertexData>(*this, std::pair{vprops_begin(), vprops_end()});
  drop_data_property<OpenMesh::HPropHandleT<HalfedgeData>, HalfedgeData>(*this,
                                                                          std::pair{hprops_begin(), hprops_end()});
  drop_data_property<OpenMesh::EPropHandleT<EdgeData>, EdgeData>(*this, std::pair{eprops_begin(), eprops_end()});
  drop_data_property<OpenMesh::FPropHandleT<FaceData>, FaceData>(*this, std::pair{fprops_begin(), fprops_end()});
}

double mean_edge_length(const Mesh& mesh) {
  if (mesh.n_edges() == 0) return 0;
  double sum = 0;
  for (auto e : mesh.edges()) sum += mesh.calc_edge_length(e);
  return sum / static_cast<double>(mesh.n_edges());
}

double bbox_diagonal(const Mesh& mesh) {
  // The surface's box: an isolated point far away must not scale the noise.
  double inf = std::numeric_limits<double>::infinity();
  Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  bool any = false;
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    lo.minimize(mesh.point(v));
    hi.maximize(mesh.point(v));
    any = true;
  }
  return any ? (hi - lo).norm() : 0.0;
}

std::vector<Vec3> positions(const Mesh& mesh) {
  std::vector<Vec3> p(mesh.n_vertices());
  for (auto v : mesh.vertices()) p[v.idx()] = mesh.point(v);
  return p;
}

void set_positions(Mesh& mesh, const std::vector<Vec3>& p) {
  for (auto v : mesh.vertices()) mesh.set_point(v, p[v.idx()]);
}

std::vector<std::vector<int>> boundary_loops(const Mesh& mesh) {
  // The boundary halfedges in index order (found chunk by chunk on all
  // threads), then each loop walked from its first unseen one.
  const std::size_t n = mesh.n_halfedges();
  std::vector<std::vector<int>> found((n + detail::kParallelChunk - 1) / detail::kParallelChunk);
  detail::parallel_chunks(n, detail::resolve_threads(0), {}, [&](std::size_t b, std::size_t e, int) {
    auto& f = found[b / detail::kParallelChunk];
    for (std::size_t i = b; i < e; ++i)
      if (mesh.is_boundary(Mesh::HalfedgeHandle(static_cast<int>(i)))) f.push_back(static_cast<int>(i));
  });
  std::vector<int> boundary;
  for (const auto& f : found) boundary.insert(boundary.end(), f.begin(), f.end());
  std::vector<char> seen(boundary.size(), 0);
  auto index = [&](Mesh::HalfedgeHandle h) {
    return static_cast<std::size_t>(std::lower_bound(boundary.begin(), boundary.end(), h.idx()) - boundary.begin());
  };
  std::vector<std::vector<int>> loops;
  for (std::size_t i = 0; i < boundary.size(); ++i) {
    if (seen[i]) continue;
    std::vector<int> loop;
    auto cur = Mesh::HalfedgeHandle(boundary[i]);
    // A loop can visit a non-manifold vertex twice; the halfedge marks stop it.
    for (std::size_t k = i; k < boundary.size() && boundary[k] == cur.idx() && !seen[k]; k = index(cur)) {
      seen[k] = 1;
      loop.push_back(mesh.to_vertex_handle(cur).idx());
      cur = mesh.next_halfedge_handle(cur);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

namespace {

// Per fixed chunk of elements (detail::kParallelChunk), so that sums are
// combined in one order whatever the thread count.
struct ChunkSums {
  double edge_length = 0;
  std::size_t unreferenced = 0, boundary_edges = 0, degenerate = 0;
  Vec3 lo, hi;
};

}  // namespace

MeshSummary summarize(const Mesh& mesh) {
  MeshSummary s;
  s.vertices = mesh.n_vertices();
  s.faces = mesh.n_faces();
  s.edges = mesh.n_edges();
  const int threads = detail::resolve_threads(0);
  constexpr std::size_t C = detail::kParallelChunk;
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t most = std::max({s.vertices, s.edges, s.faces});
  std::vector<ChunkSums> part((most + C - 1) / C, ChunkSums{0, 0, 0, 0, Vec3(inf, inf, inf), Vec3(-inf, -inf, -inf)});
  // Edges: lengths (the mean, summed chunk by chunk) and the boundary.
  detail::parallel_chunks(s.edges, threads, {}, [&](std::size_t b, std::size_t e, int) {
    ChunkSums c = part[b / C];  // a local copy: neighbouring chunks share cache lines
    for (std::size_t i = b; i < e; ++i) {
      const Mesh::EdgeHandle eh(static_cast<int>(i));
      c.edge_length += mesh.calc_edge_length(eh);
      c.boundary_edges += mesh.is_boundary(eh);
    }
    part[b / C] = c;
  });
  double length = 0;
  for (const auto& c : part) length += c.edge_length, s.boundary_edges += c.boundary_edges;
  s.mean_edge = s.edges ? length / static_cast<double>(s.edges) : 0;
  // Every vertex, referenced or not: the box of what the file holds (a file
  // of points only has one too).
  detail::parallel_chunks(s.vertices, threads, {}, [&](std::size_t b, std::size_t e, int) {
    ChunkSums c = part[b / C];
    for (std::size_t i = b; i < e; ++i) {
      const Mesh::VertexHandle v(static_cast<int>(i));
      c.unreferenced += mesh.is_isolated(v);
      c.lo.minimize(mesh.point(v));
      c.hi.maximize(mesh.point(v));
    }
    part[b / C] = c;
  });
  Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (const auto& c : part) s.unreferenced_vertices += c.unreferenced, lo.minimize(c.lo), hi.maximize(c.hi);
  if (s.vertices == 0) lo = hi = Vec3(0, 0, 0);
  s.bbox_min = lo;
  s.bbox_max = hi;
  const double tiny = 1e-12 * s.mean_edge * s.mean_edge;
  detail::parallel_chunks(s.faces, threads, {}, [&](std::size_t b, std::size_t e, int) {
    ChunkSums c = part[b / C];
    for (std::size_t i = b; i < e; ++i) c.degenerate += mesh.calc_face_area(Mesh::FaceHandle(static_cast<int>(i))) <= tiny;
    part[b / C] = c;
  });
  for (const auto& c : part) s.degenerate_faces += c.degenerate;
  s.boundary_loops = s.boundary_edges ? boundary_loops(mesh).size() : 0;
  return s;
}

namespace {

// FNV-1a over 64-bit words (each coordinate's bits) rather than bytes: 8x
// fewer multiplies, and each step is still a bijection of the running hash.
inline void hash_point(std::uint64_t& h, const Vec3& p) {
  for (int k = 0; k < 3; ++k) {
    std::uint64_t w;
    std::memcpy(&w, &p[k], sizeof w);
    h ^= w;
    h *= 1099511628211ull;
  }
}

constexpr std::uint64_t kHashSeed = 1469598103934665603ull;

}  // namespace

std::uint64_t positions_hash(const Mesh& mesh) {
  std::uint64_t h = kHashSeed;
  for (auto v : mesh.vertices()) hash_point(h, mesh.point(v));
  return h;
}

std::uint64_t positions_hash(const std::vector<Vec3>& points) {
  std::uint64_t h = kHashSeed;
  for (const Vec3& p : points) hash_point(h, p);
  return h;
}

}  // namespace bmd
