// Soup <-> Mesh. Loading keeps every face: what OpenMesh would refuse goes on
// copied corners (see mesh_build.h). Saving validates before any byte is written.
#include "core/io/mesh_build.h"

#include "core/errors.h"
#include "core/parallel.h"

#include <atomic>
#include <climits>
#include <cmath>
#include <string>

namespace bmd::io {

namespace {

// Mirrors the checks OpenMesh's add_face makes before changing anything, so
// non-manifold faces go straight to the split path without OpenMesh printing
// "complex vertex/edge" or "patch re-linking failed" for each of them.
bool can_add(const Mesh& m, const std::array<Mesh::VertexHandle, 3>& v) {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return false;
  Mesh::HalfedgeHandle h[3];
  for (int i = 0; i < 3; ++i) {
    if (!m.is_boundary(v[i])) return false;
    h[i] = m.find_halfedge(v[i], v[(i + 1) % 3]);
    if (h[i].is_valid() && !m.is_boundary(h[i])) return false;
  }
  // Two existing edges meeting at a corner whose boundary does not already
  // run from one to the other: OpenMesh moves the fan in between to another
  // boundary gap at that corner, and fails if there is none. The walk only
  // follows halfedges into that corner, which relinking at the other corners
  // does not touch, so checking each corner on its own is exact.
  for (int i = 0; i < 3; ++i) {
    auto inner_prev = h[i], inner_next = h[(i + 1) % 3];
    if (!inner_prev.is_valid() || !inner_next.is_valid() || m.next_halfedge_handle(inner_prev) == inner_next)
      continue;
    auto b = m.opposite_halfedge_handle(inner_next);
    const std::size_t limit = m.n_halfedges() + 1;  // only a corrupt mesh loops
    std::size_t steps = 0;
    do {
      b = m.opposite_halfedge_handle(m.next_halfedge_handle(b));
    } while (!m.is_boundary(b) && ++steps < limit);
    if (b == inner_prev || !m.is_boundary(b)) return false;
  }
  return true;
}

// The report's counts of what the built mesh holds.
void finish(const Mesh& m, LoadReport& rep) {
  std::atomic<std::size_t> unreferenced{0};
  detail::parallel_chunks(m.n_vertices(), 0, {}, [&](std::size_t b, std::size_t e, int) {
    std::size_t n = 0;
    for (std::size_t v = b; v < e; ++v) n += !m.halfedge_handle(Mesh::VertexHandle(static_cast<int>(v))).is_valid();
    unreferenced += n;
  });
  rep.unreferenced_vertices = unreferenced;
  if (rep.faces_on_split_vertices)
    rep.notes.push_back(std::to_string(rep.faces_on_split_vertices) +
                        " faces added on copied vertices (non-manifold edges or vertices, or repeated corners)");
}

}  // namespace

void check_buildable(const std::filesystem::path& path, const Soup& s) {
  if (s.vertices.empty()) throw IoError(path, "file contains no vertices");
  if (s.vertices.size() + 3 * s.triangles.size() > static_cast<std::size_t>(INT_MAX))
    throw IoError(path, "mesh too large (more than " + std::to_string(INT_MAX) + " vertices)");
}

Mesh build_mesh(const std::filesystem::path& path, Soup&& s, LoadReport& rep, Progress& progress,
                FileAttributes* attrs) {
  check_buildable(path, s);
  progress.report(0.8);
  s.attrs.file_vertices = s.vertices.size();
  Mesh m;
  std::vector<int> copy_of;
  if (build_connectivity_direct(s, m, progress))
    finish(m, rep);
  else
    build_face_by_face(s, m, rep, progress, &copy_of);
  if (attrs) {
    *attrs = std::move(s.attrs);
    attrs->copy_of = std::move(copy_of);
  }
  return m;
}

void build_face_by_face(const Soup& s, Mesh& m, LoadReport& rep, Progress& progress, std::vector<int>* copy_of) {
  m.clear();
  m.reserve(s.vertices.size(), s.triangles.size() * 3 / 2 + 3, s.triangles.size());
  for (const auto& p : s.vertices) m.add_vertex(p);
  std::size_t k = 0;
  for (const auto& t : s.triangles) {
    if ((++k & 0xffff) == 0)
      progress.report(0.8 + 0.2 * static_cast<double>(k) / static_cast<double>(s.triangles.size()));
    std::array<Mesh::VertexHandle, 3> v{Mesh::VertexHandle(t[0]), Mesh::VertexHandle(t[1]),
                                        Mesh::VertexHandle(t[2])};
    if (can_add(m, v) && m.add_face(v[0], v[1], v[2]).is_valid()) continue;
    // Keep the face anyway, on its own copies of the corners.
    std::array<Mesh::VertexHandle, 3> c;
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = m.point(v[i]);  // a copy: add_vertex may reallocate the points
      c[i] = m.add_vertex(p);
      if (copy_of) copy_of->push_back(v[i].idx());
    }
    m.add_face(c[0], c[1], c[2]);
    ++rep.faces_on_split_vertices;
    rep.vertices_added_by_split += 3;
  }
  finish(m, rep);
}

Soup soup_of(const Mesh& m, const std::filesystem::path& path) {
  Soup r;
  std::vector<int> map(m.n_vertices(), -1);
  for (auto vh : m.all_vertices()) {
    if (m.has_vertex_status() && m.status(vh).deleted()) continue;
    const Vec3& p = m.point(vh);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw IoError(path, "vertex " + std::to_string(vh.idx()) + ": coordinate is not finite");
    map[vh.idx()] = static_cast<int>(r.vertices.size());
    r.vertices.push_back(p);
  }
  for (auto fh : m.all_faces()) {
    if (m.has_face_status() && m.status(fh).deleted()) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto vh : m.fv_range(fh)) {
      if (k < 3) t[k] = map[vh.idx()];
      ++k;
    }
    if (k != 3) throw IoError(path, "face " + std::to_string(fh.idx()) + " is not a triangle");
    r.triangles.push_back(t);
  }
  return r;
}

}  // namespace bmd::io
