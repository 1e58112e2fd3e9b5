#include "colormap.h"

#include <algorithm>
#include <cmath>

namespace bmd::viewer {

void diverging_color(float t, float rgb[3]) {
  // Control points after Moreland's cool-warm map, but passing through a light
  // neutral at 0 so "flat" reads as white and both signs saturate equally.
  static constexpr float kStops[5][3] = {
      {0.085f, 0.230f, 0.640f},  // -1
      {0.400f, 0.600f, 0.930f},  // -0.5
      {0.940f, 0.940f, 0.940f},  //  0
      {0.940f, 0.480f, 0.360f},  // +0.5
      {0.700f, 0.040f, 0.110f},  // +1
  };
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, -1.f, 1.f);
  float x = (t + 1.f) * 2.f;  // 0..4
  int i = std::min(int(x), 3);
  float f = x - float(i);
  for (int k = 0; k < 3; ++k) rgb[k] = kStops[i][k] * (1 - f) + kStops[i + 1][k] * f;
}

void colorize_symmetric(std::span<const float> values, float range, std::vector<float>& rgb_out) {
  rgb_out.resize(values.size() * 3);
  float inv = range > 0 ? 1.f / range : 0.f;
  for (std::size_t i = 0; i < values.size(); ++i) diverging_color(values[i] * inv, &rgb_out[3 * i]);
}

namespace {

void put_rgba8(const float rgb[3], std::uint8_t* out) {
  for (int k = 0; k < 3; ++k) out[k] = std::uint8_t(std::lround(std::clamp(rgb[k], 0.f, 1.f) * 255.f));
  out[3] = 255;
}

}  // namespace

void colorize_symmetric(std::span<const float> values, float range, std::vector<std::uint8_t>& rgba_out) {
  rgba_out.resize(values.size() * 4);
  const float inv = range > 0 ? 1.f / range : 0.f;
  for (std::size_t i = 0; i < values.size(); ++i) {
    float c[3];
    diverging_color(values[i] * inv, c);
    put_rgba8(c, &rgba_out[4 * i]);
  }
}

void colorize_sequential(std::span<const float> values, float range, std::vector<std::uint8_t>& rgba_out) {
  rgba_out.resize(values.size() * 4);
  const float inv = range > 0 ? 1.f / range : 0.f;
  for (std::size_t i = 0; i < values.size(); ++i) {
    float c[3] = {0.5f, 0.5f, 0.5f};
    if (!std::isnan(values[i])) viridis_color(values[i] * inv, c);
    put_rgba8(c, &rgba_out[4 * i]);
  }
}

float abs_percentile(std::span<const float> values, float percent) {
  std::vector<float> a;
  a.reserve(values.size());
  for (float v : values)
    if (std::isfinite(v)) a.push_back(std::abs(v));
  if (a.empty()) return 0;
  percent = std::clamp(percent, 0.f, 100.f);
  auto k = std::size_t(std::lround(double(percent) / 100.0 * double(a.size() - 1)));
  std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(k), a.end());
  return a[k];
}

// Nine samples of matplotlib's viridis (sRGB), linearly interpolated: enough
// for an overlay, and the map stays monotone in lightness.
void viridis_color(float t, float rgb[3]) {
  static const float k[9][3] = {{0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
                                {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
                                {0.135f, 0.659f, 0.518f}, {0.478f, 0.821f, 0.318f}, {0.993f, 0.906f, 0.144f}};
  if (!(t > 0)) t = 0;
  if (t > 1) t = 1;
  const float x = t * 8.f;
  const int i = std::min(int(x), 7);
  const float f = x - float(i);
  for (int c = 0; c < 3; ++c) rgb[c] = k[i][c] + (k[i + 1][c] - k[i][c]) * f;
}

void colorize_sequential(std::span<const float> values, float range, std::vector<float>& rgb_out) {
  rgb_out.resize(values.size() * 3);
  const float inv = range > 0 ? 1.f / range : 0.f;
  for (std::size_t i = 0; i < values.size(); ++i) {
    float* c = &rgb_out[3 * i];
    if (std::isnan(values[i])) c[0] = c[1] = c[2] = 0.5f;
    else viridis_color(values[i] * inv, c);
  }
}

}  // namespace bmd::viewer
