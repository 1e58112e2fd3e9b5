// Byte planes + zlib, one run-length stream per plane (deflate_plane says
// why), the planes in parallel.
#include "history_codec.h"

#include "core/parallel.h"

#include <zlib.h>

#include <bit>
#include <climits>
#include <stdexcept>
#include <string>

namespace bmd::viewer {

namespace {

// One plane as a zlib stream with the run-length strategy: XOR deltas' planes
// are long runs of zeros (sign, exponent, top of the mantissa) or nearly
// random bytes (the bottom), where searching for longer matches (zlib's
// default) costs time and finds nothing more. False when zlib fails.
bool deflate_plane(const std::uint8_t* src, std::size_t n, std::vector<std::uint8_t>& out) {
  z_stream z{};
  if (deflateInit2(&z, 1, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK) return false;
  out.resize(deflateBound(&z, uLong(n)));
  z.next_in = const_cast<Bytef*>(src);
  z.avail_in = uInt(n);
  z.next_out = out.data();
  z.avail_out = uInt(out.size());
  const bool ok = deflate(&z, Z_FINISH) == Z_STREAM_END;
  out.resize(z.total_out);
  deflateEnd(&z);
  return ok;
}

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
  if (n > std::size_t(UINT_MAX) / 2) throw std::runtime_error("pack_words: array too large for zlib");
  // Each plane its own stream, in parallel: the same bytes for any thread count.
  std::vector<std::vector<std::uint8_t>> streams(k);
  std::vector<char> failed(k, 0);
  bmd::detail::parallel_chunks(
      k, 0, {},
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t plane = b; plane < e; ++plane) {
          failed[plane] = !deflate_plane(planes.data() + plane * n, n, streams[plane]);
        }
      },
      1);
  std::size_t total = 0;
  for (std::size_t plane = 0; plane < k; ++plane) {
    if (failed[plane]) throw std::runtime_error("pack_words: zlib failed");
    total += streams[plane].size();
  }
  p.bytes.reserve(total);
  for (const auto& st : streams) {
    p.bytes.insert(p.bytes.end(), st.begin(), st.end());
    p.plane_bytes.push_back(std::uint32_t(st.size()));
  }
  return p;
}

template <class W, class T>
void unpack(const PackedArray& p, std::span<const T> base, std::span<T> out) {
  const std::size_t n = p.words, k = sizeof(W);
  if (p.word_size != k || out.size() != n || (!base.empty() && base.size() != n))
    throw std::invalid_argument("unpack_words: sizes do not match the packed array");
  if (p.plane_bytes.size() != k) throw std::runtime_error("unpack_words: corrupt history entry");
  std::vector<std::size_t> at(k + 1, 0);
  for (std::size_t plane = 0; plane < k; ++plane) at[plane + 1] = at[plane] + p.plane_bytes[plane];
  if (at[k] != p.bytes.size()) throw std::runtime_error("unpack_words: corrupt history entry");
  std::vector<std::uint8_t> planes(n * k);
  std::vector<char> bad(k, 0);
  bmd::detail::parallel_chunks(
      k, 0, {},
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t plane = b; plane < e; ++plane) {
          uLongf len = uLongf(n);
          bad[plane] = uncompress(planes.data() + plane * n, &len, p.bytes.data() + at[plane],
                                  uLong(p.plane_bytes[plane])) != Z_OK ||
                       len != n;
        }
      },
      1);
  for (char b : bad)
    if (b) throw std::runtime_error("unpack_words: corrupt history entry");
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
