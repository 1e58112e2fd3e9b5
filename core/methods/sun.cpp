// The registry's entry for the feature-preserving denoising of X. Sun,
// P. L. Rosin, R. R. Martin, F. C. Langbein, "Fast and effective
// feature-preserving mesh denoising", IEEE TVCG 13(5), 2007. The filter is
// core/smoothing/sun_normal.cpp.
#include "core/methods/entries.h"

#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {
namespace {

SunNormalParams params_of(const MethodSettings& s) {
  SunNormalParams p;
  p.threshold = s.get("threshold");
  p.normal_iterations = int(s.get("normal-iterations"));
  p.vertex_iterations = int(s.get("vertex-iterations"));
  return p;
}

void finish(const SunNormalStats& s, MethodStepStats& out) {
  out.detail = ", mean normal change " + g(s.mean_normal_change_deg, 4) + " deg";
}

}  // namespace

MethodInfo sun_method() {
  MethodInfo m;
  m.name = "sun";
  m.label = "feature-preserving normal (Sun 2007)";
  m.citation = "X. Sun, P. L. Rosin, R. R. Martin, F. C. Langbein, Fast and effective feature-preserving mesh "
               "denoising, IEEE TVCG 13(5), 2007";
  m.default_iterations = 1;
  MethodOption t = real("threshold", OptionUnit::None, 0.5,
                        "T on n_i . n_j: neighbours at more than acos(T) do not mix, in [0, 1] (default 0.5)");
  t.min_closed = true;
  t.max = 1;
  m.options = {t};
  for (MethodOption& o : normal_filter_options(false)) m.options.push_back(std::move(o));
  m.check = [](const MethodSettings&) {};
  // The default threshold with few and many normal iterations. Not a higher
  // T: a face an impulse tilts by more than acos(T) never averages with its
  // neighbours, so T = 0.8 (37 degrees) kept impulsive noise, and --auto
  // chose it by position error where theta was 2-2.7x the best.
  m.search_grid = [](const MethodInfo& info, double) {
    return settings_grid(info, {{"normal-iterations", {5, 20}}});
  };
  m.search_iterations = 8;
  m.describe = [](const MethodSettings& s, double) {
    const SunNormalParams p = params_of(s);
    return "sun threshold=" + g(p.threshold) + " normal_iterations=" + std::to_string(p.normal_iterations) +
           " vertex_iterations=" + std::to_string(p.vertex_iterations) + " (boundary fixed)";
  };
  m.make = [](const Mesh& mesh, const MethodSettings& s, const StepperShared&) -> std::unique_ptr<MethodStepper> {
    return std::make_unique<SmoothingStepper<SunNormalFilter, SunNormalParams>>(mesh, params_of(s), finish);
  };
  m.uses_mean_edges = [](const MethodSettings&) { return false; };
  return m;
}

}  // namespace bmd::methods_detail
