// Candidate lists: recording (the step reads them in lists.h). Model units.
// Compiled with the filter's flags (core/CMakeLists.txt).
#include "core/filter/lists.h"

#include <algorithm>
#include <type_traits>

namespace bmd::detail {

ListHead record_list(Scratch& s, const MeshTopology& topo, const double* P, int vi, const Centre& c, double R2,
                     ListChunk& ch) {
  const std::uint32_t stamp = s.next_stamp();
  const int* off = topo.vv_off.data();
  const int* adj = topo.vv.data();
  std::uint32_t* mark = s.stamp.data();
  if (s.queue.size() < 2 * kMaxEntries + 2) s.queue.resize(2 * kMaxEntries + 2);
  if (s.from.size() < kMaxInner + 1) s.from.resize(kMaxInner + 1);
  int* queue = s.queue.data();  // [0, qn): v and the inner vertices
  int* rim = queue + kMaxEntries + 1;
  std::uint8_t* from = s.from.data();
  std::size_t rn = 0;
  queue[0] = vi;
  mark[vi] = stamp;
  ListHead head;
  int lo = vi, hi = vi;
  const std::ptrdiff_t grown = grow_connected(
      queue, 1, [&](int u) { return std::pair(adj + off[u], adj + off[u + 1]); },
      [&](int q) {
        if (mark[q] == stamp) return true;
        mark[q] = stamp;
        return false;
      },
      [&](std::size_t, std::size_t) { return queue; },  // sized for the longest list above
      [&](int q, std::size_t qi, std::size_t qn) {
        lo = std::min(lo, q), hi = std::max(hi, q);
        const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
        if (dx * dx + dy * dy + dz * dz < R2) {
          if (qn > kMaxInner) return Visit::Stop;
          from[qn] = static_cast<std::uint8_t>(qi);
          return Visit::Enter;
        }
        if (qn - 1 + rn >= kMaxEntries) return Visit::Stop;
        rim[rn++] = q;
        return Visit::Skip;
      });
  if (grown < 0) return head;  // too long: kind 0, searched every step
  const std::size_t qn = static_cast<std::size_t>(grown);
  const std::size_t inner = qn - 1, count = inner + rn;
  head.count = static_cast<std::uint16_t>(count);
  head.inner = static_cast<std::uint8_t>(inner);
  const bool small = vi - lo <= 32767 && hi - vi <= 32767;
  head.kind = small ? 1 : 2;
  head.pbegin = static_cast<std::uint32_t>(ch.parent.size());
  ch.parent.insert(ch.parent.end(), from + 1, from + qn);
  auto emit = [&](auto& delta) {
    const std::size_t at = delta.size();
    head.begin = static_cast<std::uint32_t>(at);
    delta.resize(at + count);
    auto* d = delta.data() + at;
    using D = std::remove_reference_t<decltype(*d)>;
    for (std::size_t i = 0; i < inner; ++i) d[i] = static_cast<D>(queue[i + 1] - vi);
    for (std::size_t i = 0; i < rn; ++i) d[inner + i] = static_cast<D>(rim[i] - vi);
  };
  if (small) emit(ch.delta16);
  else emit(ch.delta32);
  return head;
}


}  // namespace bmd::detail
