// Shared machinery of the smoothing methods (common.h).
#include "core/smoothing/common.h"

#include "core/errors.h"
#include "core/parallel.h"

#include <cmath>
#include <sstream>

namespace bmd::detail {

Adjacency build_adjacency(const Mesh& mesh) {
  Adjacency a;
  a.n_vertices = mesh.n_vertices();
  a.n_faces = mesh.n_faces();
  a.faces.reserve(a.n_faces);
  for (auto f : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k < 3) c[k] = v.idx();
      ++k;
    }
    if (k != 3) throw InvalidMesh("face " + std::to_string(f.idx()) + " is not a triangle");
    a.faces.push_back(c);
  }
  a.vv_off.assign(a.n_vertices + 1, 0);
  a.vf_off.assign(a.n_vertices + 1, 0);
  a.boundary.assign(a.n_vertices, 0);
  a.isolated.assign(a.n_vertices, 0);
  for (auto v : mesh.vertices()) {
    const auto i = static_cast<std::size_t>(v.idx());
    for (auto w : mesh.vv_range(v)) a.vv.push_back(w.idx());
    for (auto f : mesh.vf_range(v)) a.vf.push_back(f.idx());
    a.vv_off[i + 1] = static_cast<int>(a.vv.size());
    a.vf_off[i + 1] = static_cast<int>(a.vf.size());
    a.boundary[i] = mesh.is_boundary(v) ? 1 : 0;
    a.isolated[i] = a.vf_off[i + 1] == a.vf_off[i] ? 1 : 0;
  }
  return a;
}

void check_connectivity(const Mesh& mesh, const Adjacency& a, const char* who) {
  bool same = mesh.n_vertices() == a.n_vertices && mesh.n_faces() == a.n_faces;
  for (auto f : mesh.faces()) {
    if (!same) break;
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k < 3 && v.idx() != a.faces[static_cast<std::size_t>(f.idx())][k]) same = false;
      ++k;
    }
  }
  if (!same)
    throw InvalidArgument(std::string(who) + " was built for another mesh (" + std::to_string(a.n_vertices) +
                          " vertices, " + std::to_string(a.n_faces) + " faces)");
}

FaceRings vertex_face_rings(const Adjacency& a) {
  FaceRings r;
  r.off.assign(a.n_faces + 1, 0);
  std::vector<int> mark(a.n_faces, -1);
  for (std::size_t f = 0; f < a.n_faces; ++f) {
    const int fi = static_cast<int>(f);
    r.faces.push_back(fi);
    mark[f] = fi;
    for (int c : a.faces[f])
      for (int k = a.vf_off[c]; k < a.vf_off[c + 1]; ++k) {
        const int g = a.vf[k];
        if (mark[g] != fi) mark[g] = fi, r.faces.push_back(g);
      }
    r.off[f + 1] = static_cast<int>(r.faces.size());
  }
  return r;
}

ProgressFn progress_slice(const ProgressFn& fn, float begin, float end) {
  if (!fn) return {};
  return [fn, begin, end](float f) { return fn(begin + (end - begin) * f); };
}

void report(const ProgressFn& fn, float f) {
  if (fn && !fn(f)) throw Cancelled();
}

void require(bool ok, const std::string& name, const std::string& rule, double value) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream s;
  s << name << " must be " << rule << " (got " << value << ")";
  throw InvalidArgument(s.str());
}

void require_iterations(int iterations) { require(iterations >= 0, "iterations", ">= 0", iterations); }

double measured_mean_edge(const Mesh& mesh, const char* who) {
  const double e = mean_edge_length(mesh);
  if (!(e > 0) || !std::isfinite(e))
    throw InvalidMesh(std::string(who) + ": the mesh has no edge of non-zero length, so lengths in mean edges "
                      "are undefined");
  return e;
}

void face_geometry(const std::vector<Vec3>& p, const Adjacency& a, int threads, std::vector<Vec3>* normals,
                   std::vector<Vec3>* centroids, std::vector<double>* areas) {
  if (normals) normals->resize(a.n_faces);
  if (centroids) centroids->resize(a.n_faces);
  if (areas) areas->resize(a.n_faces);
  parallel_chunks(a.n_faces, resolve_threads(threads), {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      const Vec3 &x = p[a.faces[f][0]], &y = p[a.faces[f][1]], &z = p[a.faces[f][2]];
      const Vec3 n = OpenMesh::cross(y - x, z - x);
      const double l = n.norm();
      if (normals) (*normals)[f] = (l > 0 && std::isfinite(l)) ? n / l : Vec3(0, 0, 0);
      if (centroids) (*centroids)[f] = (x + y + z) / 3.0;
      if (areas) (*areas)[f] = std::isfinite(l) ? 0.5 * l : 0.0;
    }
  });
}

SmoothingStats write_positions(Mesh& mesh, const std::vector<Vec3>& before, const std::vector<Vec3>& next,
                               const std::vector<char>& fixed) {
  SmoothingStats s;
  double sum = 0;
  for (auto v : mesh.vertices()) {
    const auto i = static_cast<std::size_t>(v.idx());
    const Vec3& q = next[i];
    const bool ok = (fixed.empty() || !fixed[i]) && std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
    if (!ok) {
      mesh.set_point(v, before[i]);
      ++s.vertices_fixed;
      continue;
    }
    mesh.set_point(v, q);
    ++s.vertices_moved;
    const double d = (q - before[i]).norm();
    sum += d;
    s.max_displacement = std::max(s.max_displacement, d);
  }
  s.mean_displacement = mesh.n_vertices() ? sum / static_cast<double>(mesh.n_vertices()) : 0.0;
  return s;
}

}  // namespace bmd::detail
