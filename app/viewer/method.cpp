#include "method.h"

#include "core/errors.h"
#include "core/methods/bilateral_settings.h"

#include <cstdio>

namespace bmd::viewer {

MethodParams::MethodParams() : method(find_method("bilateral")) {
  for (const auto& m : methods()) others.emplace_back(m);
}

bool MethodParams::choose(std::string_view name) {
  if (name == "none" || name == "as-loaded") {
    method = nullptr;
    return true;
  }
  const MethodInfo* m = find_method(name);
  if (!m) return false;
  method = m;
  return true;
}

MethodSettings& MethodParams::own() {
  if (!method) throw InvalidArgument("this pane shows the mesh as loaded: choose a method for it");
  return others[std::size_t(method - methods().data())];
}

MethodSettings MethodParams::settings() const {
  if (!method) return {};
  MethodSettings s = others[std::size_t(method - methods().data())];
  if (is("bilateral")) set_bilateral_params(s, bilateral);
  return s;
}

std::string method_cli_name(const MethodParams& m) { return m.method ? m.method->name : "none"; }

const char* method_label(const MethodParams& m) { return m.method ? m.method->label.c_str() : "as loaded (no method)"; }

std::string method_summary(const MethodParams& m, double mean_edge) {
  if (m.method && m.region) {
    MethodParams whole = m;
    whole.region = nullptr;
    return method_summary(whole, mean_edge) + "; " + m.region->summary;
  }
  const double e = mean_edge > 0 ? mean_edge : 1.0;
  if (!m.method) return "as loaded";
  if (m.is("bilateral")) {
    char buf[256];
    if (m.bilateral.adaptive)
      return std::string("bilateral, adaptive σ") + (m.bilateral.preserve_volume ? ", volume kept" : "");
    const BilateralParams r = resolve_params(m.bilateral, e);
    std::snprintf(buf, sizeof buf, "bilateral σc %.4g (%.2f e) σs %.4g (%.2f e) ρ %.4g%s", r.sigma_c, r.sigma_c / e,
                  r.sigma_s, r.sigma_s / e, r.rho, r.preserve_volume ? ", volume kept" : "");
    return buf;
  }
  // The registry's own line, as `bmd denoise` prints it.
  return m.method->describe(m.settings(), e);
}

void apply_method_options(MethodParams& m, const std::string& options, double mean_edge) {
  if (!m.method) {
    if (!options.empty())
      throw InvalidArgument("'" + options.substr(0, options.find('=')) +
                            "' is not an option of the mesh as loaded (no method)");
    return;
  }
  if (!m.is("bilateral")) return apply_options(m.own(), options);
  // Lengths in mean edges become model units of the mesh as loaded, which
  // the pick and the panel work in.
  MethodSettings s = m.settings();
  apply_options(s, options);
  m.bilateral = bilateral_params(s, mean_edge > 0 ? mean_edge : 1.0);
}

bool same_step(const MethodParams& a, const MethodParams& b) {
  return a.method == b.method && a.settings() == b.settings() && a.region == b.region;
}

MethodStepper::MethodStepper(std::shared_ptr<const MeshTopology> topology, std::shared_ptr<BilateralFilter> bilateral)
    : topology_(std::move(topology)), bilateral_(std::move(bilateral)) {
  if (!bilateral_) bilateral_ = std::make_shared<BilateralFilter>(topology_);
}

MethodStepper::~MethodStepper() = default;

std::size_t MethodStepper::bytes() const { return bilateral_ ? bilateral_->bytes() : 0; }

void MethodStepper::release_workspace() {
  if (bilateral_) bilateral_->release_workspace();
}

MethodStepStats MethodStepper::step(Mesh& mesh, const MethodParams& p, const ProgressFn& progress,
                                    bool more_steps_follow) {
  if (!p.method) throw InvalidArgument("this pane shows the mesh as loaded: choose a method to step");
  // A change of settings starts the method afresh, as a new `bmd denoise`
  // would (the methods measure the mean edge at their first step).
  const MethodSettings s = p.settings();
  if (!current_ || !last_ || !(*last_ == s)) {
    current_ = p.method->make(mesh, s, {topology_, bilateral_});
    last_ = s;
  }
  if (!p.region) return current_->step(mesh, progress, more_steps_follow, p.is("bilateral") ? p.bilateral.threads : 0);
  // Kept to the region as `bmd denoise --region` keeps it.
  const std::vector<Vec3> before = positions(mesh);
  MethodStepStats stats = current_->step(mesh, progress, more_steps_follow, p.is("bilateral") ? p.bilateral.threads : 0);
  apply_region(mesh, before, p.region->weights).restate(stats);
  return stats;
}

}  // namespace bmd::viewer
