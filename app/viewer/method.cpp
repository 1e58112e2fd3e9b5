#include "method.h"

#include "core/errors.h"

#include <cmath>
#include <cstdio>

namespace bmd::viewer {

const char* method_label(MethodKind k) {
  switch (k) {
    case MethodKind::AsLoaded: return "as loaded (no method)";
    case MethodKind::Bilateral: return "bilateral (Fleishman 2003)";
    case MethodKind::Laplacian: return "Laplacian (uniform)";
    case MethodKind::Taubin: return "Taubin λ|μ (1995)";
    case MethodKind::Implicit: return "implicit fairing (Desbrun 1999)";
    case MethodKind::Jones: return "Jones, Durand, Desbrun 2003";
    case MethodKind::NormalBilateral: return "bilateral normal (Zheng 2011)";
  }
  return "";
}

const char* method_cli_name(MethodKind k) {
  switch (k) {
    case MethodKind::AsLoaded: return "";
    case MethodKind::Bilateral: return "bilateral";
    case MethodKind::Laplacian: return "laplacian";
    case MethodKind::Taubin: return "taubin";
    case MethodKind::Implicit: return "implicit";
    case MethodKind::Jones: return "jones";
    case MethodKind::NormalBilateral: return "normal-bilateral";
  }
  return "";
}

std::optional<MethodKind> method_from_name(const std::string& name) {
  if (name == "none" || name == "as-loaded") return MethodKind::AsLoaded;
  for (int i = 1; i < kMethodCount; ++i)
    if (name == method_cli_name(MethodKind(i))) return MethodKind(i);
  return std::nullopt;
}

std::string method_summary(const MethodParams& m, double mean_edge) {
  const double e = mean_edge > 0 ? mean_edge : 1.0;
  char buf[256];
  switch (m.kind) {
    case MethodKind::AsLoaded: return "as loaded";
    case MethodKind::Bilateral: {
      if (m.bilateral.adaptive)
        return std::string("bilateral, adaptive σ") + (m.bilateral.preserve_volume ? ", volume kept" : "");
      const BilateralParams r = resolve_params(m.bilateral, e);
      std::snprintf(buf, sizeof buf, "bilateral σc %.4g (%.2f e) σs %.4g (%.2f e) ρ %.4g%s", r.sigma_c, r.sigma_c / e,
                    r.sigma_s, r.sigma_s / e, r.rho, r.preserve_volume ? ", volume kept" : "");
      return buf;
    }
    case MethodKind::Laplacian: std::snprintf(buf, sizeof buf, "Laplacian λ %.3g", m.laplacian.lambda); return buf;
    case MethodKind::Taubin:
      std::snprintf(buf, sizeof buf, "Taubin λ %.3g μ %.3g", m.taubin.lambda, m.taubin.mu);
      return buf;
    case MethodKind::Implicit:
      std::snprintf(buf, sizeof buf, "implicit fairing, %s, dt %.3g%s",
                    m.implicit.op == FairingOperator::Umbrella ? "umbrella" : "curvature flow", m.implicit.dt,
                    m.implicit.preserve_volume ? ", volume kept" : "");
      return buf;
    case MethodKind::Jones:
      std::snprintf(buf, sizeof buf, "Jones σf %.3g e σg %.3g e", m.jones.sigma_f_edges, m.jones.sigma_g_edges);
      return buf;
    case MethodKind::NormalBilateral:
      if (m.normal.sigma_c_edges > 0)
        std::snprintf(buf, sizeof buf, "normal filtering σc %.3g e σs %.3g, %d | %d iterations", m.normal.sigma_c_edges,
                      m.normal.sigma_s, m.normal.normal_iterations, m.normal.vertex_iterations);
      else
        std::snprintf(buf, sizeof buf, "normal filtering σs %.3g, %d | %d iterations", m.normal.sigma_s,
                      m.normal.normal_iterations, m.normal.vertex_iterations);
      return buf;
  }
  return "";
}

void apply_method_options(MethodParams& m, const std::string& options, double mean_edge) {
  const double e = mean_edge > 0 ? mean_edge : 1.0;
  std::size_t pos = 0;
  while (pos < options.size()) {
    std::size_t end = options.find(',', pos);
    if (end == std::string::npos) end = options.size();
    const std::string item = options.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) throw InvalidArgument("'" + item + "': expected key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    auto number = [&] {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || !std::isfinite(v))
        throw InvalidArgument("'" + key + "': '" + value + "' is not a number");
      return v;
    };
    auto positive = [&] {
      double v = number();
      if (!(v > 0)) throw InvalidArgument("'" + key + "' must be > 0");
      return v;
    };
    auto count = [&] {
      double v = number();
      if (!(v >= 1) || v != std::floor(v) || v > 1e6) throw InvalidArgument("'" + key + "' must be a whole number >= 1");
      return int(v);
    };
    bool known = true;
    switch (m.kind) {
      case MethodKind::Bilateral:
        if (key == "sigma-c-edges") m.bilateral.sigma_c = positive() * e;
        else if (key == "sigma-s-edges") m.bilateral.sigma_s = positive() * e;
        else if (key == "rho-edges") m.bilateral.rho = positive() * e;
        else if (key == "normal-rings") m.bilateral.normal_rings = count();
        else if (key == "preserve-volume") m.bilateral.preserve_volume = number() != 0;
        else known = false;
        break;
      case MethodKind::Laplacian:
        if (key == "lambda") m.laplacian.lambda = positive();
        else known = false;
        break;
      case MethodKind::Taubin:
        if (key == "lambda") m.taubin.lambda = positive();
        else if (key == "mu") m.taubin.mu = number();
        else known = false;
        break;
      case MethodKind::Implicit:
        if (key == "dt") m.implicit.dt = positive();
        else if (key == "operator" && (value == "umbrella" || value == "cotan"))
          m.implicit.op = value == "umbrella" ? FairingOperator::Umbrella : FairingOperator::Cotangent;
        else if (key == "operator") throw InvalidArgument("'operator' is umbrella or cotan, not '" + value + "'");
        else if (key == "rescale") m.implicit.preserve_volume = number() != 0;
        else known = false;
        break;
      case MethodKind::Jones:
        if (key == "sigma-f-edges") m.jones.sigma_f_edges = positive();
        else if (key == "sigma-g-edges") m.jones.sigma_g_edges = positive();
        else known = false;
        break;
      case MethodKind::NormalBilateral:
        if (key == "sigma-c-edges") m.normal.sigma_c_edges = positive();
        else if (key == "sigma-normal") m.normal.sigma_s = positive();
        else if (key == "normal-iterations") m.normal.normal_iterations = count();
        else if (key == "vertex-iterations") m.normal.vertex_iterations = count();
        else known = false;
        break;
      case MethodKind::AsLoaded: known = false; break;
    }
    if (!known)
      throw InvalidArgument("'" + key + "' is not an option of " +
                            (m.kind == MethodKind::AsLoaded ? std::string("the mesh as loaded (no method)")
                                                            : std::string("--method ") + method_cli_name(m.kind)));
  }
}

bool same_step(const MethodParams& a, const MethodParams& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case MethodKind::AsLoaded: return true;
    case MethodKind::Bilateral: {
      const BilateralParams &x = a.bilateral, &y = b.bilateral;
      return x.sigma_c == y.sigma_c && x.sigma_s == y.sigma_s && x.rho == y.rho && x.normal_rings == y.normal_rings &&
             x.normal_weighting == y.normal_weighting && x.neighbourhood == y.neighbourhood &&
             x.include_self == y.include_self && x.preserve_volume == y.preserve_volume && x.adaptive == y.adaptive;
    }
    case MethodKind::Laplacian: return a.laplacian.lambda == b.laplacian.lambda;
    case MethodKind::Taubin: return a.taubin.lambda == b.taubin.lambda && a.taubin.mu == b.taubin.mu;
    case MethodKind::Implicit: {
      const ImplicitFairingParams &x = a.implicit, &y = b.implicit;
      return x.dt == y.dt && x.op == y.op && x.preserve_volume == y.preserve_volume && x.solver == y.solver &&
             x.cg_tolerance == y.cg_tolerance && x.cg_max_iterations == y.cg_max_iterations;
    }
    case MethodKind::Jones:
      return a.jones.sigma_f_edges == b.jones.sigma_f_edges && a.jones.sigma_g_edges == b.jones.sigma_g_edges;
    case MethodKind::NormalBilateral: {
      const NormalBilateralParams &x = a.normal, &y = b.normal;
      return x.sigma_c_edges == y.sigma_c_edges && x.sigma_s == y.sigma_s &&
             x.normal_iterations == y.normal_iterations && x.vertex_iterations == y.vertex_iterations;
    }
  }
  return false;
}

MethodStepper::MethodStepper(std::shared_ptr<const MeshTopology> topology, std::shared_ptr<BilateralFilter> bilateral)
    : topology_(std::move(topology)), bilateral_(std::move(bilateral)) {
  if (!bilateral_) bilateral_ = std::make_shared<BilateralFilter>(topology_);
}

MethodStepper::~MethodStepper() = default;

namespace {
BilateralStats from(const SmoothingStats& s) {
  BilateralStats b;
  b.vertices_moved = s.vertices_moved;
  b.vertices_fixed = s.vertices_fixed;
  b.max_displacement = s.max_displacement;
  b.mean_displacement = s.mean_displacement;
  return b;
}
}  // namespace

BilateralStats MethodStepper::step(Mesh& mesh, const MethodParams& p, const ProgressFn& progress,
                                   bool more_steps_follow) {
  // A change of parameters starts the method afresh, as a new `bmd denoise`
  // would (the methods measure the mean edge at their first step).
  const bool fresh = !last_ || !same_step(*last_, p);
  BilateralStats st;
  switch (p.kind) {
    case MethodKind::AsLoaded: throw InvalidArgument("this pane shows the mesh as loaded: choose a method to step");
    case MethodKind::Bilateral: st = bilateral_->step(mesh, p.bilateral, progress, more_steps_follow); break;
    case MethodKind::Laplacian:
    case MethodKind::Taubin:
      if (fresh || !laplacian_) laplacian_ = std::make_unique<LaplacianSmoother>(mesh);
      st = from(p.kind == MethodKind::Laplacian ? laplacian_->step(mesh, p.laplacian, progress)
                                                : laplacian_->step(mesh, p.taubin, progress));
      break;
    case MethodKind::Implicit: {
      if (fresh || !implicit_) implicit_ = std::make_unique<ImplicitFairing>(mesh);
      ImplicitFairingStats s = implicit_->step(mesh, p.implicit, progress);
      st = from(s);
      st.volume_scale = s.volume_scale;
      st.volume_before = s.volume_before;
      st.volume_after = s.volume_after;
      break;
    }
    case MethodKind::Jones:
      if (fresh || !jones_) jones_ = std::make_unique<JonesFilter>(mesh);
      st = from(jones_->step(mesh, p.jones, progress));
      break;
    case MethodKind::NormalBilateral:
      if (fresh || !normal_) normal_ = std::make_unique<NormalBilateralFilter>(mesh);
      st = from(normal_->step(mesh, p.normal, progress));
      break;
  }
  last_ = p;
  return st;
}

}  // namespace bmd::viewer
