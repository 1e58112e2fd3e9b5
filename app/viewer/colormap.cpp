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

}  // namespace bmd::viewer
