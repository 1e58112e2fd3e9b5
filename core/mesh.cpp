#include "mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace bmd {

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
  std::vector<std::vector<int>> loops;
  std::vector<char> seen(mesh.n_halfedges(), 0);
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || seen[h.idx()]) continue;
    std::vector<int> loop;
    auto cur = h;
    // A loop can visit a non-manifold vertex twice; the halfedge marks stop it.
    while (!seen[cur.idx()]) {
      seen[cur.idx()] = 1;
      loop.push_back(mesh.to_vertex_handle(cur).idx());
      cur = mesh.next_halfedge_handle(cur);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

MeshSummary summarize(const Mesh& mesh) {
  MeshSummary s;
  s.vertices = mesh.n_vertices();
  s.faces = mesh.n_faces();
  s.edges = mesh.n_edges();
  s.mean_edge = mean_edge_length(mesh);
  double inf = std::numeric_limits<double>::infinity();
  Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  // Every vertex, referenced or not: the box of what the file holds (a file
  // of points only has one too).
  bool any = false;
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) ++s.unreferenced_vertices;
    lo.minimize(mesh.point(v));
    hi.maximize(mesh.point(v));
    any = true;
  }
  if (!any) lo = hi = Vec3(0, 0, 0);
  s.bbox_min = lo;
  s.bbox_max = hi;
  for (auto e : mesh.edges())
    if (mesh.is_boundary(e)) ++s.boundary_edges;
  s.boundary_loops = boundary_loops(mesh).size();
  const double tiny = 1e-12 * s.mean_edge * s.mean_edge;
  for (auto f : mesh.faces())
    if (mesh.calc_face_area(f) <= tiny) ++s.degenerate_faces;
  return s;
}

std::uint64_t positions_hash(const Mesh& mesh) {
  // FNV-1a over 64-bit words (each coordinate's bits) rather than bytes: 8x
  // fewer multiplies, and each step is still a bijection of the running hash.
  std::uint64_t h = 1469598103934665603ull;
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) {
      std::uint64_t w;
      std::memcpy(&w, &p[k], sizeof w);
      h ^= w;
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace bmd
