// Colour maps for per-vertex overlays.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace bmd::viewer {

// Diverging blue-white-red: -1 -> blue, 0 -> white, +1 -> red (input clamped).
void diverging_color(float t, float rgb[3]);

// Maps values to RGB triples (3 floats per value) with the range [-range, +range].
void colorize_symmetric(std::span<const float> values, float range, std::vector<float>& rgb_out);

// Perceptually uniform sequential map (viridis): 0 -> dark purple, 1 ->
// yellow (input clamped).
void viridis_color(float t, float rgb[3]);
// Maps values to RGB with [0, range] over viridis; NaN values get grey.
void colorize_sequential(std::span<const float> values, float range, std::vector<float>& rgb_out);

// The same as 8-bit RGBA (4 bytes per value, alpha 255): what the GL vertex
// buffers hold, a third of the floats' memory for the same 8-bit image.
void colorize_symmetric(std::span<const float> values, float range, std::vector<std::uint8_t>& rgba_out);
void colorize_sequential(std::span<const float> values, float range, std::vector<std::uint8_t>& rgba_out);

// The p-th percentile (0..100) of |values|; 0 for an empty input.
float abs_percentile(std::span<const float> values, float percent);

}  // namespace bmd::viewer
