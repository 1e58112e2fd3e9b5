// weld_exact: one open-addressing table of vertex indices keyed by the
// positions' bits, so a soup of millions of triangles welds in one pass
// with 4 to 8 bytes per vertex of scratch (a node-based map needs ~50).
#include "core/io/mesh_build.h"

#include <bit>
#include <cstdint>
#include <cstring>

namespace bmd::io {

namespace {

// The bits of a coordinate, with -0 read as +0: the same point either way.
std::uint64_t bits(double v) {
  if (v == 0) v = 0;
  return std::bit_cast<std::uint64_t>(v);
}

std::uint64_t mix(const Vec3& p) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (int a = 0; a < 3; ++a) {
    h ^= bits(p[a]);
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
  }
  return h;
}

bool same(const Vec3& a, const Vec3& b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

}  // namespace

std::size_t weld_exact(Soup& s, LoadReport& rep) {
  const std::size_t n = s.vertices.size();
  if (n < 2) return 0;
  std::size_t cap = std::bit_ceil(2 * n);
  std::vector<int> table(cap, -1);
  std::vector<int> to;  // allocated at the first repeat only
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = s.vertices[i];
    std::size_t k = mix(p) & (cap - 1);
    while (table[k] >= 0 && !same(s.vertices[static_cast<std::size_t>(table[k])], p)) k = (k + 1) & (cap - 1);
    if (table[k] < 0) {
      table[k] = static_cast<int>(i);
      if (!to.empty()) to[i] = static_cast<int>(i);
      continue;
    }
    if (to.empty()) {
      to.resize(n);
      for (std::size_t j = 0; j < i; ++j) to[j] = static_cast<int>(j);
    }
    to[i] = table[k];
  }
  if (to.empty()) return 0;
  std::size_t welded = 0;
  for (std::size_t i = 0; i < n; ++i) welded += to[i] != static_cast<int>(i);
  // Welding must give a manifold mesh, as a soup or split seams of one
  // do. Vertices that coincide in a connected mesh (collapsed by a filter,
  // or a model's own touching parts) would make it non-manifold: they are
  // left apart, and the mesh is built as stored.
  std::vector<std::array<int, 3>> stored = s.triangles;
  for (auto& t : s.triangles)
    for (int& c : t) c = to[static_cast<std::size_t>(c)];
  if (!builds_directly(s)) {
    s.triangles = std::move(stored);
    rep.notes.push_back(std::to_string(welded) + (welded == 1 ? " vertex" : " vertices") +
                        " at a repeated position left apart (welding would make the mesh non-manifold)");
    return 0;
  }
  auto& a = s.attrs;
  if (a.arity.empty()) {
    // The faces as stored, before their corners move.
    a.arity.assign(s.triangles.size(), 3);
    a.corners.reserve(3 * s.triangles.size());
    for (const auto& t : stored) a.corners.insert(a.corners.end(), t.begin(), t.end());
  }
  a.weld_to = std::move(to);
  rep.notes.push_back(std::to_string(welded) + (welded == 1 ? " vertex" : " vertices") +
                      " at a repeated position welded to the first there (written back moved with it)");
  return welded;
}

}  // namespace bmd::io
