#include "command_line.h"

#include <cctype>
#include <cstdio>

namespace bmd::viewer {

namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string bilateral_options(const BilateralParams& p) {
  std::string s;
  if (p.adaptive) s += " --adaptive";
  else s += " --sigma-c " + num(p.sigma_c) + " --sigma-s " + num(p.sigma_s) + " --rho " + num(p.rho);
  if (p.normal_rings != 1) s += " --normal-rings " + std::to_string(p.normal_rings);
  if (p.normal_weighting == NormalWeighting::UnitSum) s += " --normal-weighting unit-sum";
  if (p.neighbourhood == Neighbourhood::Ball) s += " --neighbourhood ball";
  if (p.include_self) s += " --include-self";
  if (p.preserve_volume) s += " --preserve-volume";
  return s;
}

std::string options(const MethodParams& m, double mean_edge) {
  switch (m.kind) {
    case MethodKind::AsLoaded: return "";
    case MethodKind::Bilateral:
      return bilateral_options(m.bilateral.adaptive ? m.bilateral : resolve_params(m.bilateral, mean_edge));
    case MethodKind::Laplacian: return " --method laplacian --lambda " + num(m.laplacian.lambda);
    case MethodKind::Taubin: return " --method taubin --lambda " + num(m.taubin.lambda) + " --mu " + num(m.taubin.mu);
    case MethodKind::Implicit: {
      const ImplicitFairingParams& p = m.implicit;
      std::string s = " --method implicit --dt " + num(p.dt) + " --operator " +
                      (p.op == FairingOperator::Umbrella ? "umbrella" : "cotan");
      if (p.solver == FairingSolver::ConjugateGradient)
        s += " --solver cg --cg-tolerance " + num(p.cg_tolerance) + " --cg-max-iterations " +
             std::to_string(p.cg_max_iterations);
      if (!p.preserve_volume) s += " --no-rescale";
      return s;
    }
    case MethodKind::Jones:
      return " --method jones --sigma-f-edges " + num(m.jones.sigma_f_edges) + " --sigma-g-edges " +
             num(m.jones.sigma_g_edges);
    case MethodKind::NormalBilateral: {
      const NormalBilateralParams& p = m.normal;
      std::string s = " --method normal-bilateral";
      if (p.sigma_c_edges > 0) s += " --sigma-c-edges " + num(p.sigma_c_edges);
      return s + " --sigma-normal " + num(p.sigma_s) + " --normal-iterations " + std::to_string(p.normal_iterations) +
             " --vertex-iterations " + std::to_string(p.vertex_iterations);
    }
  }
  return "";
}

}  // namespace

std::string shell_quote(const std::string& w) {
  bool safe = !w.empty();
  for (char c : w)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' || c == '-' || c == '+' ||
          c == ',' || c == ':' || c == '='))
      safe = false;
  if (safe) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string denoise_command(const std::filesystem::path& input, std::span<const MethodParams> steps,
                            double mean_edge, const std::filesystem::path& output) {
  std::string cmd;
  std::filesystem::path in = input;
  std::size_t i = 0;
  int part = 0;
  while (i < steps.size()) {
    std::size_t j = i + 1;
    while (j < steps.size() && same_step(steps[j], steps[i])) ++j;
    const bool last = j == steps.size();
    std::filesystem::path out = output;
    if (!last) out += ".step" + std::to_string(j) + ".ply";
    if (part++ > 0) cmd += " && ";
    cmd += "bmd denoise " + shell_quote(in.string()) + " -o " + shell_quote(out.string()) + options(steps[i], mean_edge) +
           " --iterations " + std::to_string(j - i);
    in = out;
    i = j;
  }
  return cmd;
}

}  // namespace bmd::viewer
