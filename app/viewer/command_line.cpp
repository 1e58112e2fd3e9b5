#include "command_line.h"

#include <cctype>
#include <cstdio>

namespace bmd::viewer {

namespace {

// The pane's settings as `bmd denoise` options: the bilateral filter's
// lengths resolved in model units (as the panel shows them), so the command
// does not depend on a mean edge measured again.
std::string options(const MethodParams& m, double mean_edge) {
  if (m.as_loaded()) return "";
  MethodSettings s = m.settings();
  if (m.is("bilateral") && !m.bilateral.adaptive) {
    const BilateralParams r = resolve_params(m.bilateral, mean_edge);
    s.set("sigma-c", r.sigma_c);
    s.set("sigma-s", r.sigma_s);
    s.set("rho", r.rho);
  }
  return command_options(s, !m.is("bilateral"));
}

}  // namespace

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
    if (steps[i].region) cmd += steps[i].region->options.empty() ? " --region UNSAVED-REGION" : steps[i].region->options;
    in = out;
    i = j;
  }
  return cmd;
}

}  // namespace bmd::viewer
