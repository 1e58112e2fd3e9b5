#include "command_line.h"

#include <cctype>
#include <cstdio>

namespace bmd::viewer {

namespace {

bool same(const BilateralParams& a, const BilateralParams& b) {
  return a.sigma_c == b.sigma_c && a.sigma_s == b.sigma_s && a.rho == b.rho && a.normal_rings == b.normal_rings &&
         a.normal_weighting == b.normal_weighting && a.neighbourhood == b.neighbourhood &&
         a.include_self == b.include_self && a.preserve_volume == b.preserve_volume && a.adaptive == b.adaptive;
}

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string options(const BilateralParams& p) {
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

std::string denoise_command(const std::filesystem::path& input, std::span<const BilateralParams> steps,
                            double mean_edge, const std::filesystem::path& output) {
  std::string cmd;
  std::filesystem::path in = input;
  std::size_t i = 0;
  int part = 0;
  while (i < steps.size()) {
    const BilateralParams p = steps[i].adaptive ? steps[i] : resolve_params(steps[i], mean_edge);
    std::size_t j = i + 1;
    while (j < steps.size() && same(steps[j], steps[i])) ++j;
    const bool last = j == steps.size();
    std::filesystem::path out = output;
    if (!last) out += ".step" + std::to_string(j) + ".ply";
    if (part++ > 0) cmd += " && ";
    cmd += "bmd denoise " + shell_quote(in.string()) + " -o " + shell_quote(out.string()) + options(p) +
           " --iterations " + std::to_string(j - i);
    in = out;
    i = j;
  }
  return cmd;
}

}  // namespace bmd::viewer
