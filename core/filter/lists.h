// Candidate lists of the connected neighbourhood (internal header, not
// installed): repeated steps on one connectivity read a vertex's neighbours
// from a short list instead of searching. Model units (squared distances).
#pragma once

#include "core/filter/neighbourhood.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bmd::detail {

// For centre v, recorded by a breadth-first search at radius R = 1.1 rho: the
// vertices it reached inside R ("inner", with the queue index of the vertex
// they were reached from) and the vertices it tested and left outside ("rim":
// every neighbour of an inner vertex that is not itself inner). At a later step
// the list proves the connected rho-neighbourhood exactly if
//   (a) no rim vertex is within rho: the neighbourhood cannot leave the inner
//       set, since a path out would pass a rim vertex within rho; and
//   (b) every inner vertex within rho was reached from one within rho (or from
//       v): then all of them are connected to v inside the rho-ball.
// Then the neighbourhood is exactly the inner vertices within rho. Otherwise the
// vertex is searched afresh. The margin 0.1 rho keeps (a) true for many steps.

constexpr double kListMargin = 1.1;
// Slots per list chunk: a chunk of lists is filled by the one thread that
// parallel_chunks hands those slots to.
constexpr std::size_t kChunk = kParallelChunk;
constexpr unsigned kMaxInner = 253;   // inner entries per list (queue indices 1..253)
constexpr unsigned kMaxEntries = 65535;

// Per vertex of a chunk: where its list is. kind 0: no list (searched every
// step), 1: slot offsets as int16, 2: as int32 (a neighbour far away in slot order).
struct ListHead {
  std::uint32_t begin = 0;   // first entry in delta16 or delta32
  std::uint32_t pbegin = 0;  // first inner entry's parent in `parent`
  std::uint16_t count = 0;  // inner + rim entries
  std::uint8_t inner = 0;   // inner entries (first in the list)
  std::uint8_t kind = 0;
};

struct ListChunk {
  std::vector<ListHead> head;        // per slot of the chunk
  std::vector<std::int16_t> delta16;  // candidate slot - centre slot
  std::vector<std::int32_t> delta32;
  std::vector<std::uint8_t> parent;  // per inner entry: queue index of the vertex it was reached from (0 = v)
  std::size_t bytes() const {
    return head.capacity() * sizeof(ListHead) + delta16.capacity() * 2 + delta32.capacity() * 4 + parent.capacity();
  }
};

// Records the list of centre `vi` (radius^2 R2) into `ch`; returns the head.
// An inner entry's parent is the vertex it was first reached from. kind 0 if
// the list would be too long. As cheap as a search: grow_connected at R,
// into scratch arrays, copied once.
ListHead record_list(Scratch& s, const MeshTopology& topo, const double* P, int vi, const Centre& c, double R2,
                     ListChunk& ch);

// The neighbourhood of `vi` from its list: (t^2, h) of the inner entries within
// rho into T2, H; -1 if the list does not prove the neighbourhood. Branch-free
// over the entries, so the CPU never mispredicts on the geometry.
template <class Delta>
inline int listed_gather(const Delta* delta, const std::uint8_t* parent, const ListHead& hd, int vi, const double* P,
                  const Centre& c, double* T2, double* H) {
  std::uint8_t acc[256];  // by queue index: within rho and connected to v through the parents
  acc[0] = 1;
  unsigned fail = 0;
  int cnt = 0;
  for (unsigned j = 0; j < hd.inner; ++j) {
    const int q = vi + delta[j];
    const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
    const double t2 = dx * dx + dy * dy + dz * dz;
    const unsigned w = t2 < c.rho2;
    const unsigned pa = acc[parent[j]];
    fail |= w & (pa ^ 1u);  // within rho, but its parent is not
    acc[j + 1] = static_cast<std::uint8_t>(w & pa);
    T2[cnt] = t2;
    H[cnt] = c.nx * dx + c.ny * dy + c.nz * dz;
    cnt += static_cast<int>(w & pa);
  }
  for (unsigned j = hd.inner; j < hd.count; ++j) {  // the rim: none may be within rho
    const int q = vi + delta[j];
    const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
    fail |= dx * dx + dy * dy + dz * dz < c.rho2;
  }
  return fail ? -1 : cnt;
}


// The same with AVX-512 (core/filter/gather_avx512.cpp): the rim first (any
// within rho ends the look), then the inner entries into a bit mask of those
// within rho, then the parent test and the compaction over its set bits. Same
// arithmetic in the same order, so the same bits as listed_gather. For lists
// of at most kVectorMaxEntries entries; pt2, ph hold as many plus 8.
constexpr unsigned kVectorMaxEntries = 1024;
// (The target attribute is part of the function's identity in GCC: the
// declaration must carry it too.)
#define BMD_GATHER_TARGET __attribute__((target("avx512f,avx512bw,avx512vl,bmi")))
template <class Delta>
BMD_GATHER_TARGET int listed_gather_avx512(const Delta* delta, const std::uint8_t* parent, const ListHead& hd, int vi,
                                           const double* P, const Centre& c, double* pt2, double* ph, double* T2,
                                           double* H);
extern template BMD_GATHER_TARGET int listed_gather_avx512(const std::int16_t*, const std::uint8_t*, const ListHead&,
                                                           int, const double*, const Centre&, double*, double*,
                                                           double*, double*);
extern template BMD_GATHER_TARGET int listed_gather_avx512(const std::int32_t*, const std::uint8_t*, const ListHead&,
                                                           int, const double*, const Centre&, double*, double*,
                                                           double*, double*);

}  // namespace bmd::detail
