// The registry's entry for implicit fairing (M. Desbrun, M. Meyer,
// P. Schroeder, A. Barr, "Implicit fairing of irregular meshes using
// diffusion and curvature flow", SIGGRAPH 1999). The solver is
// core/smoothing/implicit_fairing.cpp.
#include "core/methods/entries.h"

#include "core/errors.h"
#include "core/smoothing/smoothing.h"

namespace bmd::methods_detail {
namespace {

ImplicitFairingParams params_of(const MethodSettings& s) {
  ImplicitFairingParams p;
  p.dt = s.get("dt");
  p.op = s.get("operator") == 0 ? FairingOperator::Cotangent : FairingOperator::Umbrella;
  p.solver = s.get("solver") == 1 ? FairingSolver::ConjugateGradient : FairingSolver::LDLT;
  p.cg_tolerance = s.get("cg-tolerance");
  p.cg_max_iterations = int(s.get("cg-max-iterations"));
  p.preserve_volume = s.get("no-rescale") == 0;
  return p;
}

void finish(const ImplicitFairingStats& s, MethodStepStats& out) {
  out.volume_before = s.volume_before;
  out.volume_after = s.volume_after;
  out.volume_scale = s.volume_scale;
  out.detail = ", residual " + g(s.residual, 3) +
               (s.solver_iterations ? ", cg iterations " + std::to_string(s.solver_iterations) : "") +
               ", volume scale " + g(s.volume_scale);
}

}  // namespace

MethodInfo implicit_method() {
  MethodInfo m;
  m.name = "implicit";
  m.label = "implicit fairing (Desbrun 1999)";
  m.citation = "M. Desbrun, M. Meyer, P. Schroeder, A. Barr, Implicit fairing of irregular meshes using diffusion "
               "and curvature flow, SIGGRAPH 1999";
  m.default_iterations = 1;
  MethodOption tol = real("cg-tolerance", OptionUnit::None, 1e-10,
                          "cg: relative residual to reach, in (0, 1) (default 1e-10)");
  tol.max = 1;  // 0 and 1 are refused by check below, which names the open range
  tol.min_closed = true;
  m.options = {
      real("dt", OptionUnit::None, 5,
           "lambda dt of the backward Euler step, no unit (default 5; the cotangent operator is scaled to match "
           "the umbrella on equilateral triangles)"),
      choice("operator", {"cotan", "umbrella"}, "umbrella or cotan (default: the curvature flow)"),
      choice("solver", {"ldlt", "cg"}, "ldlt (default, Eigen's SimplicialLDLT) or cg (ConjugateGradient)"),
      tol,
      count("cg-max-iterations", 2000, 1e9, "cg: iteration limit (default 2000)"),
      flag("no-rescale", "Skip Desbrun et al.'s volume rescaling after each step (done by default on closed meshes)"),
  };
  m.check = [](const MethodSettings& s) {
    const double t = s.get("cg-tolerance");
    if (!(t > 0 && t < 1)) throw InvalidArgument("--cg-tolerance must be in (0, 1) (got " + g(t) + ")");
  };
  m.describe = [](const MethodSettings& s, double edge) {
    const ImplicitFairingParams p = params_of(s);
    return "implicit dt=" + g(p.dt) + " operator=" + s.text("operator") + " solver=" + s.text("solver") +
           (p.preserve_volume ? " volume rescaled" : "") + " (mean edge " + g(edge) + ")";
  };
  m.make = [check = m.check](const Mesh& mesh, const MethodSettings& s,
                             const StepperShared&) -> std::unique_ptr<MethodStepper> {
    check(s);
    return std::make_unique<SmoothingStepper<ImplicitFairing, ImplicitFairingParams>>(mesh, params_of(s), finish);
  };
  m.uses_mean_edges = [](const MethodSettings& s) { return s.get("operator") == 0; };
  m.search_grid = [](const MethodInfo& info, double) { return settings_grid(info, {{"dt", {1.0, 5.0}}}); };
  m.search_iterations = 4;
  return m;
}

}  // namespace bmd::methods_detail
