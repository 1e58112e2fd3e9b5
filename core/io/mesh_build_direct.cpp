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
#include <thread>
#include <vector>

namespace bmd::io {

namespace {

using HH = Mesh::HalfedgeHandle;

// Corner j of face f, as a walk around its vertex v reads it: slot 3f+j (the
// halfedge v->next) and the face's other two corners. builds_directly keeps
// these lists; the direct build keeps the slots and makes them per vertex.
struct Corner {
  int slot, next, prev;
};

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
    if (ids.size() <= 16) {
      int i = 0;
      while (ids[i] != vertex) ++i;
      return i;
    }
    return static_cast<int>(std::lower_bound(ids.begin(), ids.end(), vertex) - ids.begin());
  }
  void set_next(int u, int w) {
    nb[u].in_next = w;
    nb[w].out_prev = u;
  }
};

// Replays add_face at vertex v over its corners (slot ids 3f+j, ascending).
// Writes v's part of the mesh (none without `m`: only the verdict, and then
// H is not read); false if some face would be refused at v.
bool replay_vertex(int v, const Corner* corners, std::size_t n, const int* H, Mesh* m, Replay& r) {
  r.ids.clear();
  for (std::size_t k = 0; k < n; ++k) {
    r.ids.push_back(corners[k].next);
    r.ids.push_back(corners[k].prev);
  }
  std::sort(r.ids.begin(), r.ids.end());
  r.ids.erase(std::unique(r.ids.begin(), r.ids.end()), r.ids.end());
  r.nb.assign(r.ids.size(), Nb{});
  for (std::size_t i = 0; i < r.ids.size(); ++i) r.nb[i].id = r.ids[i];
  auto& nb = r.nb;
  const int limit = static_cast<int>(nb.size()) + 1;  // a walk longer than this is a cycle without boundary
  int hv = -1;                                          // outgoing halfedge of v (as a neighbour)
  for (std::size_t k = 0; k < n; ++k) {
    const int f = corners[k].slot / 3, j = corners[k].slot % 3;
    const int a = r.local(corners[k].prev);  // face's halfedge a->v (inner_prev)
    const int b = r.local(corners[k].next);  // and v->b (inner_next)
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
      if (H) {
        nb[a].h_in = H[in_slot];
        nb[a].h_out = H[in_slot] ^ 1;
      }
    }
    if (next_new) {
      nb[b].exists = true;
      if (H) {
        nb[b].h_out = H[out_slot];
        nb[b].h_in = H[out_slot] ^ 1;
      }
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
  // A face's halfedges keep the links add_face gave them when the face came
  // (build_connectivity_direct writes those, face by face); what v decides
  // is its outgoing halfedge and the links of the boundary halfedges at v:
  // next and the vertex of those into v, prev of those out of v.
  for (const auto& u : nb) {
    if (u.in_next < 0 || u.out_prev < 0) return false;
    // A boundary halfedge's next is a boundary halfedge (set_next below
    // also writes the prev of that one, which only v writes).
    if (u.in_face < 0 && nb[u.in_next].out_face >= 0) return false;
  }
  if (!m) return true;
  const Mesh::VertexHandle vh(v);
  m->set_halfedge_handle(vh, hv >= 0 ? HH(nb[hv].h_out) : HH());
  for (const auto& u : nb)
    if (u.in_face < 0) {
      m->set_vertex_handle(HH(u.h_in), vh);
      m->set_next_halfedge_handle(HH(u.h_in), HH(nb[u.in_next].h_out));
    }
  for (const auto& u : nb)
    if (u.out_face < 0) m->set_prev_halfedge_handle(HH(u.h_out), HH(nb[u.out_prev].h_in));
  return true;
}

// The corner records of a vertex's slots, read back from the faces: the
// direct build keeps only the slots of the whole mesh (4 bytes per corner
// instead of 12: 427 MB less at 8.9M vertices, all of it fresh pages).
void corners_of(const int* slots, std::size_t n, const std::vector<std::array<int, 3>>& tri, std::vector<Corner>& out) {
  out.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int sl = slots[k], f = sl / 3, j = sl % 3;
    out[k] = {sl, tri[f][(j + 1) % 3], tri[f][(j + 2) % 3]};
  }
}

// Runs fn(p) for p in [0, parts), one part per work item, on up to `parts` threads.
template <class Fn>
void for_parts(std::size_t parts, Fn fn) {
  detail::parallel_chunks(parts, static_cast<int>(parts), nullptr,
                          [&](std::size_t b, std::size_t e, int) {
                            for (std::size_t p = b; p < e; ++p) fn(p);
                          },
                          1);
}

}  // namespace

bool build_connectivity_direct(Soup& s, Mesh& m, Progress& progress) {
  const auto& tri = s.triangles;
  const std::size_t nv = s.vertices.size(), nf = tri.size(), ns = 3 * nf;
  const int threads = 0;
  // Corners around each vertex, in face order: each part of the vertex range
  // is filled by one thread scanning all faces, so no two threads write one
  // list and every list comes out in face order, for any thread count.
  const std::size_t parts = static_cast<std::size_t>(detail::resolve_threads(threads));
  auto part_lo = [&](std::size_t p) { return static_cast<int>(nv * p / parts); };
  std::vector<int> off(nv + 1, 0);
  std::atomic<bool> ok{true};
  for_parts(parts, [&](std::size_t p) {
    const int lo = part_lo(p), hi = part_lo(p + 1);
    bool degenerate = false;
    for (const auto& t : tri) {
      degenerate |= t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
      for (int v : t)
        if (v >= lo && v < hi) ++off[v + 1];
    }
    if (degenerate) ok = false;  // refused by add_face: the slow path
  });
  if (!ok) return false;
  for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  progress.report(0.82);
  std::vector<int> corner_slot(ns);
  for_parts(parts, [&](std::size_t p) {
    const int lo = part_lo(p), hi = part_lo(p + 1);
    std::vector<int> cursor(off.begin() + lo, off.begin() + hi);
    for (std::size_t f = 0; f < nf; ++f)
      for (int j = 0; j < 3; ++j) {
        const int v = tri[f][j];
        if (v >= lo && v < hi) corner_slot[cursor[v - lo]++] = static_cast<int>(3 * f) + j;
      }
  });

  progress.report(0.85);
  // The opposite of each slot (halfedge tri[f][i] -> tri[f][i+1] is slot
  // 3f+i), found at its start vertex; -1 on the boundary. An edge used twice
  // in one direction or more than twice: the slow path.
  std::vector<int> H(ns);
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    std::vector<Corner> local;
    for (std::size_t v = b; v < e && ok.load(std::memory_order_relaxed); ++v) {
      const int n = off[v + 1] - off[v];
      corners_of(corner_slot.data() + off[v], static_cast<std::size_t>(n), tri, local);
      const Corner* around = local.data();
      for (int c = 0; c < n; ++c) {
        const int to = around[c].next;
        int opp = -1, found = 0;
        for (int d = 0; d < n; ++d) {
          if (d != c && around[d].next == to) found = 2;  // same direction twice
          if (around[d].prev == to) {
            opp = around[d].slot / 3 * 3 + (around[d].slot % 3 + 2) % 3;  // the slot prev->v
            ++found;
          }
        }
        if (found > 1) ok = false;
        H[around[c].slot] = opp;
      }
    }
  });
  if (!ok) return false;
  progress.report(0.88);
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

  progress.report(0.9);
  m.resize(nv, ne, nf);  // its points stay untouched: the soup's take their place below
  progress.report(0.94);
  // Each face's own halfedges: add_face links them in a loop when the face
  // comes, and nothing relinks a halfedge once it has a face.
  detail::parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      const Mesh::FaceHandle fh(static_cast<int>(f));
      const HH h[3] = {HH(H[3 * f]), HH(H[3 * f + 1]), HH(H[3 * f + 2])};
      m.set_halfedge_handle(fh, h[2]);
      for (int i = 0; i < 3; ++i) {
        m.set_vertex_handle(h[i], Mesh::VertexHandle(tri[f][(i + 1) % 3]));
        m.set_face_handle(h[i], fh);
        m.set_next_halfedge_handle(h[i], h[(i + 1) % 3]);  // and the prev of that one
      }
    }
  });
  progress.report(0.96);
  detail::parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
    Replay r;
    std::vector<Corner> local;
    for (std::size_t v = b; v < e && ok.load(std::memory_order_relaxed); ++v) {
      const auto n = static_cast<std::size_t>(off[v + 1] - off[v]);
      corners_of(corner_slot.data() + off[v], n, tri, local);
      if (!replay_vertex(static_cast<int>(v), local.data(), n, H.data(), &m, r)) ok = false;
    }
  });
  if (!ok) return false;
  // The positions move in rather than being copied: 24 bytes per vertex
  // less at the load's peak, and one pass less.
  m.property(m.points_pph()).data_vector().swap(s.vertices);
  std::vector<Vec3>().swap(s.vertices);
  return true;
}

bool builds_directly(const Soup& s, std::vector<char>* first_use, int corners_per_part) {
  const auto& tri = s.triangles;
  const std::size_t nv = s.vertices.size(), nf = tri.size();
  // The direct build's own limits: repeated corners, and more halfedges
  // than int32 (where it returns false too).
  if (6 * nf > static_cast<std::size_t>(INT32_MAX)) return false;
  std::atomic<bool> ok{true};
  detail::parallel_chunks(nf, 0, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f)
      if (tri[f][0] == tri[f][1] || tri[f][1] == tri[f][2] || tri[f][0] == tri[f][2]) ok = false;
  });
  if (!ok) return false;
  std::vector<int> off(nv + 1, 0);
  for (const auto& t : tri)
    for (int v : t) ++off[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < nv; ++v) off[v + 1] += off[v];
  if (first_use) first_use->assign(3 * nf, 0);
  // Vertex ranges of at most corners_per_part corners (or one vertex), each
  // replayed on its own: the corner lists of the whole mesh (12 bytes per
  // corner) are never held at once.
  std::vector<Corner> corner;
  for (std::size_t lo = 0, hi; lo < nv && ok; lo = hi) {
    hi = lo + 1;
    while (hi < nv && off[hi + 1] - off[lo] <= corners_per_part) ++hi;
    corner.resize(static_cast<std::size_t>(off[hi] - off[lo]));
    std::vector<int> cursor(off.begin() + static_cast<std::ptrdiff_t>(lo),
                            off.begin() + static_cast<std::ptrdiff_t>(hi));
    for (std::size_t f = 0; f < nf; ++f)
      for (int j = 0; j < 3; ++j) {
        const auto v = static_cast<std::size_t>(tri[f][j]);
        if (v >= lo && v < hi)
          corner[static_cast<std::size_t>(cursor[v - lo]++ - off[lo])] = {
              static_cast<int>(3 * f) + j, tri[f][(j + 1) % 3], tri[f][(j + 2) % 3]};
      }
    detail::parallel_chunks(hi - lo, 0, {}, [&](std::size_t b, std::size_t e, int) {
      Replay r;
      for (std::size_t i = b; i < e && ok.load(std::memory_order_relaxed); ++i) {
        const std::size_t v = lo + i;
        const Corner* around = corner.data() + (off[v] - off[lo]);
        const int n = off[v + 1] - off[v];
        if (!replay_vertex(static_cast<int>(v), around, static_cast<std::size_t>(n), nullptr, nullptr, r)) {
          ok = false;
          break;
        }
        if (!first_use) continue;
        // Slot v->to makes its edge unless the opposite slot to->v came first.
        for (int c = 0; c < n; ++c) {
          int opp = -1;
          for (int d = 0; d < n; ++d)
            if (around[d].prev == around[c].next) opp = around[d].slot / 3 * 3 + (around[d].slot % 3 + 2) % 3;
          (*first_use)[static_cast<std::size_t>(around[c].slot)] = opp < 0 || opp > around[c].slot;
        }
      }
    });
  }
  return ok;
}

}  // namespace bmd::io
