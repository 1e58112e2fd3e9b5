// The direct mesh build (see mesh_build.h): the connectivity that adding the
// soup's faces one by one with OpenMesh's add_face leaves, computed in
// parallel and written through the ArrayKernel setters.
//
// What add_face does to a halfedge's next/prev pointers and to a vertex's
// outgoing halfedge only ever involves the halfedges into and out of one
// corner, so the whole sequence can be replayed corner by corner: each vertex
// replays, in face order, what add_face does at that corner (its checks, the
// patch relinking, the outer links, adjust_outgoing_halfedge), independently
// of every other vertex. That is exact while every face is accepted; the
// first refusal anywhere makes the caller fall back to the face-by-face build.
#include "core/io/mesh_build.h"

#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

namespace bmd::io {

namespace {

using HH = Mesh::HalfedgeHandle;

// One neighbour u of the corner vertex v, as add_face sees it at v.
struct Nb {
  int id = -1;        // vertex index of u
  bool exists = false;  // edge v-u created
  int in_face = -1;   // face of halfedge u->v (-1: boundary)
  int out_face = -1;  // face of halfedge v->u
  int in_next = -1;   // next(u->v) = v->nb[in_next]
  int out_prev = -1;  // prev(v->u) = nb[out_prev]->v
  int h_in = -1, h_out = -1;  // global halfedge indices
};

struct Replay {
  std::vector<int> ids;
  std::vector<Nb> nb;
  struct Link {
    int from, to;  // set_next(nb[from]->v, v->nb[to])
  };
  std::vector<Link> pending;

  int local(int vertex) const {
    return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), vertex) - ids.begin());
  }
  void set_next(int u, int w) {
    nb[u].in_next = w;
    nb[w].out_prev = u;
  }
};

// Replays add_face at vertex v over its corners (slot ids 3f+j, ascending).
// Writes v's part of the mesh; false if some face would be refused at v.
bool replay_vertex(int v, const int* corners, std::size_t n, const std::vector<std::array<int, 3>>& tri,
                   const std::vector<int>& H, Mesh& m, Replay& r) {
  r.ids.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const int f = corners[k] / 3, j = corners[k] % 3;
    r.ids.push_back(tri[f][(j + 1) % 3]);
    r.ids.push_back(tri[f][(j + 2) % 3]);
  }
  std::sort(r.ids.begin(), r.ids.end());
  r.ids.erase(std::unique(r.ids.begin(), r.ids.end()), r.ids.end());
  r.nb.assign(r.ids.size(), Nb{});
  for (std::size_t i = 0; i < r.ids.size(); ++i) r.nb[i].id = r.ids[i];
  auto& nb = r.nb;
  const int limit = static_cast<int>(nb.size()) + 1;  // a walk longer than this is a cycle without boundary
  int hv = -1;                                          // outgoing halfedge of v (as a neighbour)
  for (std::size_t k = 0; k < n; ++k) {
    const int f = corners[k] / 3, j = corners[k] % 3;
    const int a = r.local(tri[f][(j + 2) % 3]);  // face's halfedge a->v (inner_prev)
    const int b = r.local(tri[f][(j + 1) % 3]);  // and v->b (inner_next)
    // add_face's checks at this corner (can_add in mesh_build.cpp).
    if (hv >= 0 && nb[hv].out_face >= 0) return false;  // complex vertex
    if (nb[a].exists && nb[a].in_face >= 0) return false;  // complex edge
    if (nb[b].exists && nb[b].out_face >= 0) return false;
    const bool prev_new = !nb[a].exists, next_new = !nb[b].exists;
    r.pending.clear();
    if (!prev_new && !next_new && nb[a].in_next != b) {
      // Patch relinking: the next boundary halfedge into v after b->v.
      int x = b, steps = 0;
      do {
        x = nb[x].in_next;
        if (x < 0) return false;
      } while (nb[x].in_face >= 0 && ++steps < limit);
      if (x == a || nb[x].in_face >= 0) return false;
      const int boundary_next = nb[x].in_next, patch_start = nb[a].in_next, patch_end = nb[b].out_prev;
      if (boundary_next < 0 || patch_start < 0 || patch_end < 0) return false;
      r.pending.push_back({x, patch_start});
      r.pending.push_back({patch_end, boundary_next});
      r.pending.push_back({a, b});
    }
    // New edges: halfedge H[slot] is the face's, its opposite the outer one.
    const int in_slot = 3 * f + (j + 2) % 3, out_slot = 3 * f + j;
    if (prev_new) {
      nb[a].exists = true;
      nb[a].h_in = H[in_slot];
      nb[a].h_out = H[in_slot] ^ 1;
    }
    if (next_new) {
      nb[b].exists = true;
      nb[b].h_out = H[out_slot];
      nb[b].h_in = H[out_slot] ^ 1;
    }
    bool needs_adjust = false;
    if (prev_new || next_new) {
      if (prev_new && !next_new) {
        const int boundary_prev = nb[b].out_prev;
        if (boundary_prev < 0) return false;
        r.pending.push_back({boundary_prev, a});
        hv = a;
      } else if (!prev_new && next_new) {
        const int boundary_next = nb[a].in_next;
        if (boundary_next < 0) return false;
        r.pending.push_back({b, boundary_next});
        hv = boundary_next;
      } else if (hv < 0) {
        hv = a;
        r.pending.push_back({b, a});
      } else {
        const int boundary_next = hv, boundary_prev = nb[hv].out_prev;
        if (boundary_prev < 0) return false;
        r.pending.push_back({boundary_prev, a});
        r.pending.push_back({b, boundary_next});
      }
      r.pending.push_back({a, b});
    } else {
      needs_adjust = hv == b;
    }
    nb[a].in_face = f;
    nb[b].out_face = f;
    for (const auto& l : r.pending) r.set_next(l.from, l.to);
    if (needs_adjust) {
      // adjust_outgoing_halfedge: the first boundary halfedge out of v,
      // circulating clockwise (next of the opposite) from the current one.
      int x = hv, steps = 0;
      do {
        if (nb[x].out_face < 0) {
          hv = x;
          break;
        }
        x = nb[x].in_next;
        if (x < 0 || ++steps > limit) return false;
      } while (x != hv);
    }
  }
  // Every halfedge is into exactly one vertex: v writes those into it, and
  // the prev links of those out of it (which only v's corners set).
  const Mesh::VertexHandle vh(v);
  m.set_halfedge_handle(vh, hv >= 0 ? HH(nb[hv].h_out) : HH());
  for (const auto& u : nb) {
    if (!u.exists || u.in_next < 0 || u.out_prev < 0) return false;
    const HH in(u.h_in), out(u.h_out);
    m.set_vertex_handle(in, vh);
    m.set_face_handle(in, Mesh::FaceHandle(u.in_face));
    m.set_next_halfedge_handle(in, HH(nb[u.in_next].h_out));
  }
  for (const auto& u : nb) m.set_prev_halfedge_handle(HH(u.h_out), HH(nb[u.out_prev].h_in));
  return true;
}

}  // namespace

bool build_connectivity_direct(const Soup& s, Mesh& m) {
  const auto& tri = s.triangles;
  const std::size_t nv = s.vertices.size(), nf = tri.size(), ns = 3 * nf;
  for (const auto& t : tri)
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;  // refused by add_face: the slow path
  const int threads = 0;

  // Corners around each vertex, in face order (counting sort; each list is
  // sorted afterwards, so the parallel fill leaves no trace).
  std::vector<int> off(nv + 1, 0);
  detail::parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f)
      for (int v : tri[f]) std::atomic_ref<int>(off[v + 1]).fetch_add(1, std::memory_order_relaxed);
  });
  for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  std::vector<int> corner(ns);
  {
    std::vector<int> cursor(off.begin(), off.end() - 1);
    detail::parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t f = b; f < e; ++f)
        for (int j = 0; j < 3; ++j) {
          const int at = std::atomic_ref<int>(cursor[tri[f][j]]).fetch_add(1, std::memory_order_relaxed);
          corner[at] = static_cast<int>(3 * f) + j;
        }
    });
  }
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t v = b; v < e; ++v) std::sort(corner.begin() + off[v], corner.begin() + off[v + 1]);
  });

  // The opposite of each slot (halfedge tri[f][i] -> tri[f][i+1] is slot
  // 3f+i), found at its start vertex; -1 on the boundary. An edge used twice
  // in one direction or more than twice: the slow path.
  std::vector<int> H(ns);
  std::atomic<bool> ok{true};
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t v = b; v < e && ok.load(std::memory_order_relaxed); ++v) {
      for (int c = off[v]; c < off[v + 1]; ++c) {
        const int sc = corner[c], to = tri[sc / 3][(sc % 3 + 1) % 3];
        int opp = -1, found = 0;
        for (int d = off[v]; d < off[v + 1]; ++d) {
          const int sd = corner[d], g = sd / 3, k = sd % 3;
          if (d != c && tri[g][(k + 1) % 3] == to) found = 2;  // same direction twice
          if (tri[g][(k + 2) % 3] == to) {
            opp = 3 * g + (k + 2) % 3;
            ++found;
          }
        }
        if (found > 1) ok = false;
        H[sc] = opp;
      }
    }
  });
  if (!ok) return false;

  // Edges are numbered as add_face creates them: by the first slot that uses
  // them. Fixed chunks, so the numbering is the same for any thread count.
  constexpr std::size_t kSlots = std::size_t{1} << 16;
  const std::size_t chunks = (ns + kSlots - 1) / kSlots;
  std::vector<std::size_t> first_edge(chunks + 1, 0);
  detail::parallel_chunks(chunks, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t c = b; c < e; ++c) {
      std::size_t n = 0;
      for (std::size_t sl = c * kSlots; sl < std::min(ns, (c + 1) * kSlots); ++sl)
        n += H[sl] < 0 || static_cast<std::size_t>(H[sl]) > sl;
      first_edge[c + 1] = n;
    }
  });
  for (std::size_t c = 0; c < chunks; ++c) first_edge[c + 1] += first_edge[c];
  const std::size_t ne = first_edge[chunks];
  if (2 * ne > static_cast<std::size_t>(INT32_MAX)) return false;
  // First slots get ~(2e) (negative: marked done), then the others 2e+1 from
  // their first slot, then the marks are undone.
  detail::parallel_chunks(chunks, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t c = b; c < e; ++c) {
      int edge = static_cast<int>(first_edge[c]);
      for (std::size_t sl = c * kSlots; sl < std::min(ns, (c + 1) * kSlots); ++sl)
        if (H[sl] < 0 || static_cast<std::size_t>(H[sl]) > sl) H[sl] = ~(2 * edge++);
    }
  });
  detail::parallel_chunks(ns, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t sl = b; sl < e; ++sl)
      if (H[sl] >= 0) H[sl] = ~H[H[sl]] + 1;
  });
  detail::parallel_chunks(ns, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t sl = b; sl < e; ++sl)
      if (H[sl] < 0) H[sl] = ~H[sl];
  });

  m.resize(nv, ne, nf);
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t v = b; v < e; ++v) m.point(Mesh::VertexHandle(static_cast<int>(v))) = s.vertices[v];
  });
  detail::parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) m.set_halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)), HH(H[3 * f + 2]));
  });
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    Replay r;
    for (std::size_t v = b; v < e && ok.load(std::memory_order_relaxed); ++v)
      if (!replay_vertex(static_cast<int>(v), corner.data() + off[v], static_cast<std::size_t>(off[v + 1] - off[v]),
                         tri, H, m, r))
        ok = false;
  });
  return ok;
}

}  // namespace bmd::io
