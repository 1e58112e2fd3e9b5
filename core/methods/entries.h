// The registry's entries, one file each beside this (internal header).
#pragma once

#include "core/methods/methods.h"

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace bmd::methods_detail {

MethodInfo bilateral_method();         // bilateral.cpp
MethodInfo laplacian_method();         // laplacian.cpp
MethodInfo taubin_method();            // laplacian.cpp (the same smoother)
MethodInfo implicit_method();          // implicit.cpp
MethodInfo jones_method();             // jones.cpp
MethodInfo normal_bilateral_method();  // normal_bilateral.cpp
MethodInfo guided_method();            // guided.cpp
MethodInfo sun_method();               // sun.cpp
MethodInfo l0_method();                // l0.cpp

// A number for a "parameters:" line: %g, as the CLI has always printed them.
inline std::string g(double v, int digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// A stepper over one of smoothing.h's classes: the class keeps what repeated
// steps reuse, the parameters are fixed, and `finish` (may be null) adds the
// method's own figures to the common stats.
template <class Filter, class Params>
class SmoothingStepper final : public MethodStepper {
 public:
  using Stats = decltype(std::declval<Filter&>().step(std::declval<Mesh&>(), std::declval<const Params&>(),
                                                      std::declval<const ProgressFn&>()));
  using Finish = void (*)(const Stats&, MethodStepStats&);
  SmoothingStepper(const Mesh& mesh, Params params, Finish finish = nullptr)
      : filter_(mesh), params_(params), finish_(finish) {}
  MethodStepStats step(Mesh& mesh, const ProgressFn& progress, bool, int threads) override {
    Params p = params_;
    p.threads = threads;
    const Stats s = filter_.step(mesh, p, progress);
    MethodStepStats out;
    out.vertices_moved = s.vertices_moved;
    out.vertices_fixed = s.vertices_fixed;
    out.max_displacement = s.max_displacement;
    out.mean_displacement = s.mean_displacement;
    if (finish_) finish_(s, out);
    return out;
  }

 private:
  Filter filter_;
  Params params_;
  Finish finish_;
};

// Options by kind: a Real is > 0 unless its bounds are changed; a Count is
// in [1, max]; flags and choices default to 0 (off, the first choice).
inline MethodOption option(std::string key, OptionType type, double def, std::string help) {
  MethodOption o;
  o.key = std::move(key);
  o.type = type;
  o.default_value = def;
  o.help = std::move(help);
  return o;
}
inline MethodOption real(std::string key, OptionUnit unit, double def, std::string help) {
  MethodOption o = option(std::move(key), OptionType::Real, def, std::move(help));
  o.unit = unit;
  return o;
}
inline MethodOption count(std::string key, double def, double max, std::string help) {
  MethodOption o = option(std::move(key), OptionType::Count, def, std::move(help));
  o.min = 1;
  o.min_closed = true;
  o.max = max;
  return o;
}
// The options the face-normal filters share (normal_bilateral, guided, sun):
// one command-line option per key. With_range adds the spatial and the range
// sigma that bilateral and guided normal filtering weigh by.
inline std::vector<MethodOption> normal_filter_options(bool with_range) {
  std::vector<MethodOption> o;
  if (with_range) {
    o.push_back(real("sigma-c-edges", OptionUnit::MeanEdges, kUnset,
                     "Spatial sigma in mean edges (default: the mean distance of adjacent face centroids)"));
    o.push_back(real("sigma-normal", OptionUnit::None, 0.35,
                     "Range sigma on unit-normal differences, no unit (default 0.35): of the normals "
                     "(normal-bilateral), of the guidance normals (guided)"));
  }
  o.push_back(count("normal-iterations", 20, 1e6, "Face normal filtering iterations (default 20)"));
  o.push_back(count("vertex-iterations", 10, 1e6, "Vertex update iterations (default 10)"));
  return o;
}
inline MethodOption flag(std::string key, std::string help) {
  return option(std::move(key), OptionType::Flag, 0, std::move(help));
}
inline MethodOption choice(std::string key, std::vector<std::string> choices, std::string help) {
  MethodOption o = option(std::move(key), OptionType::Choice, 0, std::move(help));
  o.choices = std::move(choices);
  return o;
}

}  // namespace bmd::methods_detail
