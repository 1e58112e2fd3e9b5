// The registry's entry for mesh denoising via L0 minimisation (L. He,
// S. Schaefer, "Mesh denoising via L0 minimization", SIGGRAPH 2013). The
// solver is core/smoothing/l0.cpp.
#include "core/methods/entries.h"

#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {
namespace {

L0Params params_of(const MethodSettings& s) {
  L0Params p;
  p.lambda_scale = s.get("lambda-scale");
  p.alpha_scale = s.get("alpha-scale");
  p.beta_max = s.get("beta-max");
  p.kappa = s.get("kappa");
  return p;
}

void finish(const L0Stats& s, MethodStepStats& out) {
  out.detail = ", " + std::to_string(s.outer_iterations) + " outer iterations (" +
               std::to_string(s.solver_iterations) + " cg), " + std::to_string(s.feature_edges) +
               " of " + std::to_string(s.edges) + " edges kept sharp, lambda " + g(s.lambda, 4) +
               ", mean dihedral " + g(s.mean_dihedral_deg, 4) + " deg";
}

}  // namespace

MethodInfo l0_method() {
  MethodInfo m;
  m.name = "l0";
  m.label = "L0 minimisation (He 2013)";
  m.citation = "L. He, S. Schaefer, Mesh denoising via L0 minimization, ACM TOG 32(4) (SIGGRAPH 2013)";
  m.default_iterations = 1;
  MethodOption alpha = real("alpha-scale", OptionUnit::None, 1,
                            "alpha0 in units of the paper's 0.1 x mean dihedral angle, >= 0 (default 1; 0: no "
                            "regularisation)");
  alpha.min_closed = true;
  MethodOption beta_max = real("beta-max", OptionUnit::None, 1e3,
                               "beta's last value, no unit (default 1000; beta starts at 0.001)");
  beta_max.min = 1e-3;
  MethodOption kappa = real("kappa", OptionUnit::None, 1.41421356237309505,
                            "beta's growth per outer iteration, > 1 (default sqrt 2)");
  kappa.min = 1;
  m.options = {
      real("lambda-scale", OptionUnit::None, L0Params{}.lambda_scale,
           "lambda in units of the paper's rule 0.02 x mean edge^2 x mean dihedral angle, > 0 (default 8: see smoothing.h)"),
      alpha, beta_max, kappa};
  m.check = [](const MethodSettings&) {};
  m.describe = [](const MethodSettings& s, double) {
    const L0Params p = params_of(s);
    return "l0 lambda_scale=" + g(p.lambda_scale) + " alpha_scale=" + g(p.alpha_scale) + " beta_max=" +
           g(p.beta_max) + " kappa=" + g(p.kappa);
  };
  m.make = [](const Mesh& mesh, const MethodSettings& s, const StepperShared&) -> std::unique_ptr<MethodStepper> {
    return std::make_unique<SmoothingStepper<L0Minimizer, L0Params>>(mesh, params_of(s), finish);
  };
  // Lambda follows the mean edge, measured by the method itself: the options
  // have no length unit.
  m.uses_mean_edges = [](const MethodSettings&) { return false; };
  // Not searched by --auto (no search_grid). Measured with it in the search
  // when SURE ranked impulsive noise (docs/choosing-without-reference.md):
  // SURE ranked L0 first there, where its facets give theta 2.1 to 2.5 times
  // the best (fandisk, homer, rocker arm), and on Gaussian noise the score
  // never chose it. Not measured again under the repaired score.
  return m;
}

}  // namespace bmd::methods_detail
