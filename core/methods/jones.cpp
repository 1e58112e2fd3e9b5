// The registry's entry for Jones, Durand, Desbrun, "Non-iterative,
// feature-preserving mesh smoothing", SIGGRAPH 2003. The filter is
// core/smoothing/jones.cpp.
#include "core/methods/entries.h"

#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {
namespace {

JonesParams params_of(const MethodSettings& s) {
  JonesParams p;
  p.sigma_f_edges = s.get("sigma-f-edges");
  p.sigma_g_edges = s.get("sigma-g-edges");
  return p;
}

void finish(const JonesStats& s, MethodStepStats& out) { out.detail = ", mean triangles " + g(s.mean_triangles, 4); }

}  // namespace

MethodInfo jones_method() {
  MethodInfo m;
  m.name = "jones";
  m.label = "Jones, Durand, Desbrun 2003";
  m.citation = "T. R. Jones, F. Durand, M. Desbrun, Non-iterative, feature-preserving mesh smoothing, SIGGRAPH 2003";
  m.default_iterations = 1;
  m.options = {
      real("sigma-f-edges", OptionUnit::MeanEdges, 1, "Spatial sigma, mean edges (default 1)"),
      real("sigma-g-edges", OptionUnit::MeanEdges, 1, "Influence sigma, mean edges (default 1)"),
  };
  m.pick_radius_option = "sigma-f-edges";
  m.check = [](const MethodSettings&) {};
  m.search_grid = [](const MethodInfo& info, double) { return settings_grid(info, {{"sigma-f-edges", {1.0, 2.0}}}); };
  m.search_iterations = 3;
  m.describe = [](const MethodSettings& s, double edge) {
    const JonesParams p = params_of(s);
    return "jones sigma_f=" + g(p.sigma_f_edges * edge) + " sigma_g=" + g(p.sigma_g_edges * edge) + " (" +
           g(p.sigma_f_edges) + " and " + g(p.sigma_g_edges) + " mean edges; mean edge " + g(edge) + ")";
  };
  m.make = [](const Mesh& mesh, const MethodSettings& s, const StepperShared&) -> std::unique_ptr<MethodStepper> {
    return std::make_unique<SmoothingStepper<JonesFilter, JonesParams>>(mesh, params_of(s), finish);
  };
  m.uses_mean_edges = [](const MethodSettings&) { return true; };
  return m;
}

}  // namespace bmd::methods_detail
