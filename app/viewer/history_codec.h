// Lossless packing of the undo history's arrays (document.h). Positions are
// kept as the XOR of their double bits against a neighbouring state of the
// history: a filter step moves a vertex by a small fraction of its
// coordinate, so sign, exponent and the top of the mantissa cancel to zero
// bytes. The words are split into byte planes (all first bytes, then all
// second bytes, ...) so those zeros sit together, and zlib packs each plane
// on its own, the planes in parallel (one stream per plane: at 557K vertices
// one stream for all took 215 ms a step, more than the filter's step).
// Unpacking with the same base gives the original bits exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace bmd::viewer {

struct PackedArray {
  std::vector<std::uint8_t> bytes;  // the byte planes' zlib streams, one after the other
  std::vector<std::uint32_t> plane_bytes;  // each stream's length, plane by plane
  std::size_t words = 0;            // number of values packed
  std::size_t word_size = 0;        // bytes per value (8 for doubles, 4 for floats)
  std::size_t size_bytes() const { return bytes.capacity() + plane_bytes.capacity() * sizeof(std::uint32_t); }
};

// The bits of `values` XOR those of `base` (base empty: packed as they
// are), value by value. `base` must be empty or as long as `values`.
// Throws std::invalid_argument on mismatched lengths, std::runtime_error when zlib fails.
PackedArray pack_doubles(std::span<const double> values, std::span<const double> base);
PackedArray pack_floats(std::span<const float> values);
// The inverse: out = the packed bits XOR those of `base` (base empty: as
// packed). `out` may be `base` itself. Throws std::invalid_argument when the
// sizes differ from the packed array's, std::runtime_error on a corrupt stream.
void unpack_doubles(const PackedArray& p, std::span<const double> base, std::span<double> out);
void unpack_floats(const PackedArray& p, std::span<float> out);

}  // namespace bmd::viewer
