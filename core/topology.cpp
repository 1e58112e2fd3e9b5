#include "topology.h"

namespace bmd {

MeshTopology build_topology(const Mesh& mesh) {
  MeshTopology t;
  const std::size_t n = mesh.n_vertices();
  t.n_vertices = n;
  t.vv_off.assign(n + 1, 0);
  t.vf_off.assign(n + 1, 0);
  t.isolated.assign(n, 0);
  for (auto v : mesh.vertices()) {
    int nv = 0, nf = 0;
    for (auto h : mesh.voh_range(v)) {
      ++nv;
      nf += !mesh.is_boundary(h);
    }
    t.vv_off[v.idx() + 1] = nv;
    t.vf_off[v.idx() + 1] = nf;
    t.isolated[v.idx()] = nf == 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    t.vv_off[i + 1] += t.vv_off[i];
    t.vf_off[i + 1] += t.vf_off[i];
  }
  t.vv.resize(t.vv_off[n]);
  t.vf.resize(t.vf_off[n]);
  for (auto v : mesh.vertices()) {
    int a = t.vv_off[v.idx()], b = t.vf_off[v.idx()];
    for (auto h : mesh.voh_range(v)) {
      t.vv[a++] = mesh.to_vertex_handle(h).idx();
      if (!mesh.is_boundary(h)) t.vf[b++] = mesh.face_handle(h).idx();
    }
  }
  t.faces.resize(mesh.n_faces());
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    for (int k = 0; k < 3; ++k, h = mesh.next_halfedge_handle(h)) t.faces[f.idx()][k] = mesh.from_vertex_handle(h).idx();
  }
  return t;
}

std::size_t topology_bytes(const MeshTopology& t) {
  return (t.vv_off.capacity() + t.vv.capacity() + t.vf_off.capacity() + t.vf.capacity()) * sizeof(int) +
         t.faces.capacity() * sizeof(t.faces[0]) + t.isolated.capacity();
}

}  // namespace bmd
