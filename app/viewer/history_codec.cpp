// Byte planes + zlib (level 1: the history is packed on the frame loop, and
// the planes of XOR deltas are mostly zeros, which level 1 already takes).
#include "history_codec.h"

#include <zlib.h>

#include <bit>
#include <climits>
#include <stdexcept>
#include <string>

namespace bmd::viewer {

namespace {

template <class W, class T>
PackedArray pack(std::span<const T> values, std::span<const T> base) {
  static_assert(sizeof(W) == sizeof(T));
  if (!base.empty() && base.size() != values.size()) throw std::invalid_argument("pack_words: base of another length");
  const std::size_t n = values.size(), k = sizeof(W);
  std::vector<std::uint8_t> planes(n * k);
  for (std::size_t i = 0; i < n; ++i) {
    W w = std::bit_cast<W>(values[i]);
    if (!base.empty()) w ^= std::bit_cast<W>(base[i]);
    for (std::size_t b = 0; b < k; ++b) planes[b * n + i] = std::uint8_t(w >> (8 * b));
  }
  PackedArray p;
  p.words = n;
  p.word_size = k;
  if (planes.size() > std::size_t(UINT_MAX) / 2) throw std::runtime_error("pack_words: array too large for zlib");
  uLongf len = compressBound(uLong(planes.size()));
  p.bytes.resize(len);
  if (compress2(p.bytes.data(), &len, planes.data(), uLong(planes.size()), 1) != Z_OK)
    throw std::runtime_error("pack_words: zlib failed");
  p.bytes.resize(len);
  p.bytes.shrink_to_fit();
  return p;
}

template <class W, class T>
void unpack(const PackedArray& p, std::span<const T> base, std::span<T> out) {
  const std::size_t n = p.words, k = sizeof(W);
  if (p.word_size != k || out.size() != n || (!base.empty() && base.size() != n))
    throw std::invalid_argument("unpack_words: sizes do not match the packed array");
  std::vector<std::uint8_t> planes(n * k);
  uLongf len = uLongf(planes.size());
  if (uncompress(planes.data(), &len, p.bytes.data(), uLong(p.bytes.size())) != Z_OK || len != planes.size())
    throw std::runtime_error("unpack_words: corrupt history entry");
  for (std::size_t i = 0; i < n; ++i) {
    W w = 0;
    for (std::size_t b = 0; b < k; ++b) w |= W(planes[b * n + i]) << (8 * b);
    out[i] = std::bit_cast<T>(base.empty() ? w : W(w ^ std::bit_cast<W>(base[i])));
  }
}

}  // namespace

PackedArray pack_doubles(std::span<const double> values, std::span<const double> base) {
  return pack<std::uint64_t>(values, base);
}
PackedArray pack_floats(std::span<const float> values) { return pack<std::uint32_t, float>(values, {}); }
void unpack_doubles(const PackedArray& p, std::span<const double> base, std::span<double> out) {
  unpack<std::uint64_t>(p, base, out);
}
void unpack_floats(const PackedArray& p, std::span<float> out) { unpack<std::uint32_t, float>(p, {}, out); }

}  // namespace bmd::viewer
