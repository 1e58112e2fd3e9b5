// weld_exact: one open-addressing table of vertex indices keyed by the
// positions' bits, so a soup of millions of triangles welds in one pass
// with 4 to 8 bytes per vertex of scratch (a node-based map needs ~50).
#include "core/io/mesh_build.h"

#include <algorithm>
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

// For every vertex, the first vertex at its position among those `take`
// admits (itself when none comes before it); empty when no admitted
// position repeats.
template <class Take>
std::vector<int> first_at_position(const std::vector<Vec3>& v, Take&& take) {
  const std::size_t n = v.size();
  const std::size_t cap = std::bit_ceil(2 * n);
  std::vector<int> table(cap, -1);
  std::vector<int> to;  // allocated at the first repeat only
  for (std::size_t i = 0; i < n; ++i) {
    if (!take(i)) {
      if (!to.empty()) to[i] = static_cast<int>(i);
      continue;
    }
    const Vec3& p = v[i];
    std::size_t k = mix(p) & (cap - 1);
    while (table[k] >= 0 && !same(v[static_cast<std::size_t>(table[k])], p)) k = (k + 1) & (cap - 1);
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
  return to;
}

}  // namespace

std::size_t weld_exact(Soup& s, LoadReport& rep) {
  const std::size_t n = s.vertices.size();
  if (n < 2) return 0;
  std::vector<int> to = first_at_position(s.vertices, [](std::size_t) { return true; });
  if (to.empty()) return 0;
  // Only vertices on the boundary of the mesh as stored are welded: a soup's
  // or a split seam's copies are, while vertices that coincide inside a
  // connected surface (collapsed by a filter) are not, and stay apart.
  std::vector<char> repeated(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (to[i] != static_cast<int>(i)) repeated[i] = repeated[static_cast<std::size_t>(to[i])] = 1;
  std::vector<std::uint64_t> edges;  // (min, max) of the edges at repeated vertices
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(t[k]), b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
      if (repeated[a] || repeated[b])
        edges.push_back(std::uint64_t{std::min(a, b)} << 32 | std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  std::vector<char> open(n, 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) open[edges[i] >> 32] = open[edges[i] & 0xffffffffu] = 1;
    i = j;
  }
  to = first_at_position(s.vertices, [&](std::size_t i) { return repeated[i] && open[i]; });
  if (to.empty()) return 0;
  // Nor two corners of one face: welding them would make the face
  // degenerate (they coincide because a filter collapsed it, not because
  // a file split them). Undone until no face has two corners welded together.
  for (bool again = true; again;) {
    again = false;
    for (const auto& t : s.triangles)
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
        if (a == b || to[ua] != to[ub]) continue;
        // The one that is not its position's first gives way.
        if (to[ub] != b) to[ub] = b; else to[ua] = a;
        again = true;
      }
  }
  std::size_t welded = 0;
  for (std::size_t i = 0; i < n; ++i) welded += to[i] != static_cast<int>(i);
  if (!welded) return 0;
  auto& a = s.attrs;
  if (a.arity.empty()) {
    // The faces as stored, before their corners move.
    a.arity.assign(s.triangles.size(), 3);
    a.corners.reserve(3 * s.triangles.size());
    for (const auto& t : s.triangles) a.corners.insert(a.corners.end(), t.begin(), t.end());
  }
  for (auto& t : s.triangles)
    for (int& c : t) c = to[static_cast<std::size_t>(c)];
  a.weld_to = std::move(to);
  rep.notes.push_back(std::to_string(welded) + (welded == 1 ? " vertex" : " vertices") +
                      " at a repeated position welded to the first there (written back moved with it)");
  return welded;
}

}  // namespace bmd::io
