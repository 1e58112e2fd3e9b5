// The registry's entries for the uniform Laplacian and Taubin's lambda|mu
// (G. Taubin, "A signal processing approach to fair surface design",
// SIGGRAPH 1995). The smoother is core/smoothing/laplacian.cpp.
#include "core/methods/entries.h"

#include "core/errors.h"
#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {
namespace {

MethodOption lambda_option() {
  MethodOption o = real("lambda", OptionUnit::None, 0.5, "Step of the umbrella operator, in (0, 1] (default 0.5)");
  o.max = 1;
  return o;
}

TaubinParams taubin_params(const MethodSettings& s) {
  TaubinParams p;
  p.lambda = s.get("lambda");
  p.mu = s.get("mu");
  return p;
}

}  // namespace

MethodInfo laplacian_method() {
  MethodInfo m;
  m.name = "laplacian";
  m.label = "Laplacian (uniform)";
  m.citation = "the uniform (umbrella) Laplacian, x' = x + lambda U(x)";
  m.default_iterations = 3;
  m.options = {lambda_option()};
  m.check = [](const MethodSettings&) {};
  m.describe = [](const MethodSettings& s, double) { return "laplacian lambda=" + g(s.get("lambda")) + " (boundary fixed)"; };
  m.make = [](const Mesh& mesh, const MethodSettings& s, const StepperShared&) -> std::unique_ptr<MethodStepper> {
    LaplacianParams p;
    p.lambda = s.get("lambda");
    return std::make_unique<SmoothingStepper<LaplacianSmoother, LaplacianParams>>(mesh, p);
  };
  m.uses_mean_edges = [](const MethodSettings&) { return false; };
  m.search_grid = [](const MethodInfo& info, double) { return settings_grid(info, {}); };
  return m;
}

MethodInfo taubin_method() {
  MethodInfo m;
  m.name = "taubin";
  m.label = "Taubin λ|μ (1995)";
  m.citation = "G. Taubin, A signal processing approach to fair surface design, SIGGRAPH 1995";
  m.default_iterations = 10;
  MethodOption mu = real("mu", OptionUnit::None, -0.53, "Taubin's negative step, in [-1, -lambda) (default -0.53)");
  mu.min = -1;
  mu.min_closed = true;
  mu.max = 0;
  m.options = {lambda_option(), mu};
  m.check = [](const MethodSettings& s) {
    const double lambda = s.get("lambda"), mu = s.get("mu");
    if (!(mu >= -1 && mu < -lambda))
      throw InvalidArgument("--mu must be in [-1, -lambda) = [-1, " + g(-lambda) + ") (got " + g(mu) + ")");
  };
  m.describe = [](const MethodSettings& s, double) {
    const TaubinParams p = taubin_params(s);
    return "taubin lambda=" + g(p.lambda) + " mu=" + g(p.mu) + " (pass band " + g(1 / p.lambda + 1 / p.mu, 4) +
           "; boundary fixed)";
  };
  m.make = [check = m.check](const Mesh& mesh, const MethodSettings& s,
                             const StepperShared&) -> std::unique_ptr<MethodStepper> {
    check(s);
    return std::make_unique<SmoothingStepper<LaplacianSmoother, TaubinParams>>(mesh, taubin_params(s));
  };
  m.uses_mean_edges = [](const MethodSettings&) { return false; };
  m.search_grid = [](const MethodInfo& info, double) { return settings_grid(info, {}); };
  m.search_iterations = 20;
  return m;
}

}  // namespace bmd::methods_detail
