// Vertex normals of the filter (internal header, not installed). Normals
// are unit vectors; positions in model units.
//
// The area-weighted vertex normal (the paper's) is defined once, here, and
// used by the filter, the renderer's normals, the noise model and the
// parameter estimate: the sum over the faces around the vertex of their
// cross products (|cross| = twice the face's area), normalised.
#pragma once

#include "core/filter/bilateral.h"
#include "core/mesh.h"
#include "core/topology.h"

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace bmd::detail {

// The area-weighted normal at c; zero if undefined (no faces, zero area, not
// finite). ring(k), k < ring_n: the k-th neighbour's position in OpenMesh's
// circulation order; face(k), k < face_n: the corners (pointers) of the k-th
// face around c, in halfedge order from the face's halfedge. For a vertex
// whose faces close around it (as many faces as neighbours, at least 3) face i
// is (c, q_i, q_(i-1)) (OpenMesh circulates outgoing halfedges clockwise), so
// the sum needs only the ring; other vertices go through their faces.
template <class Ring, class Face>
__attribute__((always_inline)) inline Vec3 area_normal(const Vec3& c, int ring_n, int face_n, Ring&& ring,
                                                       Face&& face) {
  Vec3 s(0, 0, 0);
  if (ring_n >= 3 && face_n == ring_n) {
    Vec3 prev = ring(ring_n - 1) - c;
    for (int k = 0; k < ring_n; ++k) {
      const Vec3 cur = ring(k) - c;
      s += OpenMesh::cross(cur, prev);
      prev = cur;
    }
  } else {
    for (int k = 0; k < face_n; ++k) {
      const std::array<const Vec3*, 3> f = face(k);
      s += OpenMesh::cross(*f[1] - *f[0], *f[2] - *f[0]);
    }
  }
  const double l = s.norm();
  return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
}

// The same at slot v of the topology, positions p in slot order (the
// filter's inner loop computes it next to the neighbourhood search).
inline Vec3 area_normal(const Vec3* p, const MeshTopology& t, std::size_t v) {
  const int kb = t.vv_off[v], fb = t.vf_off[v];
  return area_normal(
      p[v], t.vv_off[v + 1] - kb, t.vf_off[v + 1] - fb, [&](int k) -> const Vec3& { return p[t.vv[kb + k]]; },
      [&](int k) {
        const auto& f = t.faces[t.vf[fb + k]];
        return std::array<const Vec3*, 3>{&p[f[0]], &p[f[1]], &p[f[2]]};
      });
}

// The same on the mesh itself (no topology): the same bits as above.
Vec3 area_normal(const Mesh& mesh, Mesh::VertexHandle v);

// The same normal summed over the faces only, each face's cross product taken
// from the tip of its halfedge: how the parameter estimate has always summed
// it. Equal up to rounding; kept so that the estimated sigma_s, and with it
// the output of `bmd denoise --estimate-at`, keep their bits.
Vec3 area_normal_by_faces(const Mesh& mesh, Mesh::VertexHandle v);

// The mesh's positions in slot order (plus `spare` zero entries past the
// end), copied on `threads` threads: every pass over the adjacency reads these,
// so that a vertex and its neighbours sit close together in memory.
void slot_positions(const Mesh& mesh, const MeshTopology& topo, int threads, std::vector<Vec3>& p,
                    std::size_t spare = 0);

// Per-vertex normals in slot order: sum of the incident (k-ring) face normals,
// area-weighted (raw cross products) or unit, normalised; zero if undefined.
// The k-ring's faces are those incident to any vertex within k edges, each
// counted once.
void compute_normals(const std::vector<Vec3>& p, const MeshTopology& t, int rings, NormalWeighting weighting,
                     int threads, std::vector<Vec3>& normals);

}  // namespace bmd::detail
