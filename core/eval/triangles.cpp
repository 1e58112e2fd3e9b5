#include "triangles.h"

#include "core/parallel.h"
#include "core/topology.h"

#include <algorithm>

namespace bmd::detail {

FloatBox float_box(const Triangle& t) {
  FloatBox b;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = round_down(std::min({t.p[0][k], t.p[1][k], t.p[2][k]}));
    b.hi[k] = round_up(std::max({t.p[0][k], t.p[1][k], t.p[2][k]}));
  }
  return b;
}

std::vector<std::array<int, 3>> face_corners(const Mesh& mesh, int threads) {
  std::vector<std::array<int, 3>> out(mesh.n_faces());
  parallel_chunks(out.size(), resolve_threads(threads), {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      auto h = mesh.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));
      auto& c = out[f];
      for (int k = 0; k < 3; ++k) {
        c[k] = mesh.to_vertex_handle(h).idx();
        h = mesh.next_halfedge_handle(h);
      }
    }
  });
  return out;
}

std::vector<int> faces_along_curve(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners,
                                   std::vector<int>* slot_out) {
  const int threads = resolve_threads(0);
  const auto order = morton_order(mesh);
  std::vector<int> slot(order.size());
  parallel_chunks(order.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) slot[order[i]] = static_cast<int>(i);
  });
  // A counting sort on the first corner's slot, faces taken in index order:
  // the order of sorting (slot, face) pairs, in two linear passes instead of
  // a sort of 17.8M pairs (3 s of one core at 8.9M vertices).
  std::vector<int> key(corners.size());
  parallel_chunks(corners.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) key[f] = std::min({slot[corners[f][0]], slot[corners[f][1]], slot[corners[f][2]]});
  });
  std::vector<int> out = counting_order(key, order.size());
  if (slot_out) *slot_out = std::move(slot);
  return out;
}

std::vector<Triangle> face_triangles(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners) {
  std::vector<Triangle> out(corners.size());
  const Vec3* pts = mesh.points();
  for (std::size_t f = 0; f < corners.size(); ++f)
    for (int k = 0; k < 3; ++k) out[f].p[k] = pts[corners[f][k]];
  return out;
}

}  // namespace bmd::detail
