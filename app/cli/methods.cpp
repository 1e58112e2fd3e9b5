// `bmd denoise --method ...` (methods.h).
#include "methods.h"

#include "common.h"

#include "core/closest_point.h"
#include "core/errors.h"
#include "core/smoothing.h"
#include "core/volume.h"

#include <algorithm>
#include <iostream>

namespace bmd::cli {

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"bilateral", "laplacian", "taubin", "implicit", "jones",
                                                 "normal-bilateral"};
  return names;
}

namespace {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// The help group of an option owned by `methods`.
std::string group_of(const std::vector<std::string>& methods) {
  std::string g = "--method " + join(methods, ", ");
  if (methods.size() == 1 && methods[0] == "bilateral") g += " (the default)";
  return g;
}

// Steps per method when --iterations is not given.
int default_iterations(const std::string& method) {
  if (method == "laplacian") return 3;
  if (method == "taubin") return 10;
  return 1;  // implicit: one large step; jones: one pass; normal-bilateral: one run
}

void print_step(int i, const SmoothingStats& s, const std::string& extra) {
  std::cout << "iteration " << i << ": moved " << s.vertices_moved << ", fixed " << s.vertices_fixed
            << ", max displacement " << fmt(s.max_displacement) << ", mean displacement "
            << fmt(s.mean_displacement) << extra << "\n";
}

// Each method's parameters from the options (unset: the core's defaults).
LaplacianParams laplacian_params(const MethodArgs& a) {
  return {.lambda = a.lambda.value_or(LaplacianParams{}.lambda), .threads = 0};
}
TaubinParams taubin_params(const MethodArgs& a) {
  return {.lambda = a.lambda.value_or(TaubinParams{}.lambda), .mu = a.mu.value_or(TaubinParams{}.mu), .threads = 0};
}
ImplicitFairingParams implicit_params(const MethodArgs& a) {
  ImplicitFairingParams p;
  p.dt = a.dt.value_or(p.dt);
  p.op = a.op == "umbrella" ? FairingOperator::Umbrella : FairingOperator::Cotangent;
  p.solver = a.solver == "cg" ? FairingSolver::ConjugateGradient : FairingSolver::LDLT;
  p.cg_tolerance = a.cg_tolerance.value_or(p.cg_tolerance);
  p.cg_max_iterations = a.cg_max_iterations.value_or(p.cg_max_iterations);
  p.preserve_volume = !a.no_rescale;
  return p;
}
JonesParams jones_params(const MethodArgs& a) {
  JonesParams p;
  p.sigma_f_edges = a.sigma_f_edges.value_or(p.sigma_f_edges);
  p.sigma_g_edges = a.sigma_g_edges.value_or(p.sigma_g_edges);
  return p;
}
NormalBilateralParams normal_bilateral_params(const MethodArgs& a, std::optional<double> sigma_c_edges) {
  NormalBilateralParams p;
  p.sigma_c_edges = sigma_c_edges.value_or(0.0);
  p.sigma_s = a.sigma_normal.value_or(p.sigma_s);
  p.normal_iterations = a.normal_iterations.value_or(p.normal_iterations);
  p.vertex_iterations = a.vertex_iterations.value_or(p.vertex_iterations);
  return p;
}

StepStats to_step(const SmoothingStats& s) {
  return {s.vertices_moved, s.vertices_fixed, s.max_displacement, s.mean_displacement};
}

// A stepper over a class that keeps what repeated steps reuse.
template <class Stepper, class Params>
StepFn stepper_of(const Mesh& mesh, Params params) {
  auto stepper = std::make_shared<Stepper>(mesh);
  return [stepper, params](Mesh& m, bool, int threads) {
    Params p = params;
    p.threads = threads;
    return to_step(stepper->step(m, p));
  };
}

}  // namespace

std::string not_an_option_of(const std::string& option, const std::vector<std::string>& methods,
                             const std::string& method) {
  return option + " is an option of --method " + join(methods, " or ") + ", not of --method " + method;
}

void check_method_values(const MethodArgs& a) {
  if (a.cg_tolerance && !(*a.cg_tolerance > 0 && *a.cg_tolerance < 1))
    throw InvalidArgument("--cg-tolerance must be in (0, 1) (got " + fmt(*a.cg_tolerance) + ")");
  if (a.method == "taubin") {
    const double lambda = a.lambda.value_or(TaubinParams{}.lambda), mu = a.mu.value_or(TaubinParams{}.mu);
    if (!(mu >= -1 && mu < -lambda))
      throw InvalidArgument("--mu must be in [-1, -lambda) = [-1, " + fmt(-lambda) + ") (got " + fmt(mu) + ")");
  }
}

StepFn method_stepper(const MethodArgs& a, const Mesh& mesh, std::optional<double> sigma_c_edges) {
  if (a.method == "laplacian") return stepper_of<LaplacianSmoother>(mesh, laplacian_params(a));
  if (a.method == "taubin") return stepper_of<LaplacianSmoother>(mesh, taubin_params(a));
  if (a.method == "implicit") return stepper_of<ImplicitFairing>(mesh, implicit_params(a));
  if (a.method == "jones") return stepper_of<JonesFilter>(mesh, jones_params(a));
  if (a.method == "normal-bilateral")
    return stepper_of<NormalBilateralFilter>(mesh, normal_bilateral_params(a, sigma_c_edges));
  throw InvalidArgument("--method " + a.method + " has no stepper here (one of " + join(method_names(), ", ") + ")");
}

bool method_uses_edges(const MethodArgs& a, bool sigma_c_edges_given) {
  const bool umbrella = a.method == "laplacian" || a.method == "taubin" ||
                        (a.method == "implicit" && a.op == "umbrella");
  const bool centroid_default = a.method == "normal-bilateral" && !sigma_c_edges_given;
  return !umbrella && !centroid_default;
}

std::string describe_method(const MethodArgs& a, std::optional<double> sigma_c_edges) {
  std::string s = a.method;
  if (a.method == "laplacian") s += " lambda=" + fmt(laplacian_params(a).lambda);
  if (a.method == "taubin") s += " lambda=" + fmt(taubin_params(a).lambda) + " mu=" + fmt(taubin_params(a).mu);
  if (a.method == "implicit") {
    const auto p = implicit_params(a);
    s += " dt=" + fmt(p.dt) + " operator=" + a.op + " solver=" + a.solver + (p.preserve_volume ? " rescaled" : "");
  }
  if (a.method == "jones")
    s += " sigma_f=" + fmt(jones_params(a).sigma_f_edges) + "e sigma_g=" + fmt(jones_params(a).sigma_g_edges) + "e";
  if (a.method == "normal-bilateral") {
    const auto p = normal_bilateral_params(a, sigma_c_edges);
    s += " sigma_c=" + (sigma_c_edges ? fmt(*sigma_c_edges) + "e" : std::string("centroids")) +
         " sigma_normal=" + fmt(p.sigma_s) + " normal_iterations=" + std::to_string(p.normal_iterations) +
         " vertex_iterations=" + std::to_string(p.vertex_iterations);
  }
  return s;
}

MethodOptions::MethodOptions(CLI::App* den) : args_(std::make_shared<MethodArgs>()) {
  MethodArgs& a = *args_;
  den->add_option("--method", a.method,
                  "bilateral (default: Fleishman et al. 2003), laplacian, taubin (Taubin 1995), implicit (Desbrun "
                  "et al. 1999), jones (Jones et al. 2003) or normal-bilateral (Zheng et al. 2011); lengths in "
                  "mean edges. --iterations: steps of the method (default 3 bilateral and laplacian, 10 taubin "
                  "pairs, 1 otherwise)")
      ->check(CLI::IsMember(method_names()));
  auto own = [&](CLI::Option* o, std::vector<std::string> methods) { belongs_to(o, methods); };
  auto lambda_range = CLI::Validator(
      [](std::string& s) -> std::string {
        double v = std::stod(s);
        return v > 0 && v <= 1 ? "" : "must be in (0, 1] (got " + s + ")";
      },
      "in (0, 1]");

  own(den->add_option("--lambda", a.lambda, "Step of the umbrella operator, in (0, 1] (default 0.5)")
          ->check(CLI::Number & lambda_range),
      {"laplacian", "taubin"});
  own(den->add_option("--mu", a.mu, "Taubin's negative step, in [-1, -lambda) (default -0.53)")->check(CLI::Number),
      {"taubin"});
  own(den->add_option("--dt", a.dt, "lambda dt of the backward Euler step, no unit (default 5; the cotangent "
                                    "operator is scaled to match the umbrella on equilateral triangles)")
          ->check(positive_number()),
      {"implicit"});
  own(den->add_option("--operator", a.op, "umbrella or cotan (default: the curvature flow)")
          ->check(CLI::IsMember({"umbrella", "cotan"})),
      {"implicit"});
  own(den->add_option("--solver", a.solver, "ldlt (default, Eigen's SimplicialLDLT) or cg (ConjugateGradient)")
          ->check(CLI::IsMember({"ldlt", "cg"})),
      {"implicit"});
  own(den->add_option("--cg-tolerance", a.cg_tolerance, "cg: relative residual to reach, in (0, 1) (default 1e-10)")
          ->check(CLI::Range(0.0, 1.0)),
      {"implicit"});
  own(den->add_option("--cg-max-iterations", a.cg_max_iterations, "cg: iteration limit (default 2000)")
          ->check(positive_number()),
      {"implicit"});
  own(den->add_flag("--no-rescale", a.no_rescale,
                    "Skip Desbrun et al.'s volume rescaling after each step (done by default on closed meshes)"),
      {"implicit"});
  own(den->add_option("--sigma-f-edges", a.sigma_f_edges, "Spatial sigma, mean edges (default 1)")
          ->check(positive_number()),
      {"jones"});
  own(den->add_option("--sigma-g-edges", a.sigma_g_edges, "Influence sigma, mean edges (default 1)")
          ->check(positive_number()),
      {"jones"});
  own(den->add_option("--sigma-normal", a.sigma_normal, "sigma_s on normal differences |n_i - n_j|, no unit "
                                                        "(default 0.35); spatial sigma: --sigma-c-edges (default "
                                                        "the mean distance of adjacent face centroids)")
          ->check(positive_number()),
      {"normal-bilateral"});
  own(den->add_option("--normal-iterations", a.normal_iterations, "Face normal filtering iterations (default 20)")
          ->check(positive_number()),
      {"normal-bilateral"});
  own(den->add_option("--vertex-iterations", a.vertex_iterations, "Vertex update iterations (default 10)")
          ->check(positive_number()),
      {"normal-bilateral"});
}

void MethodOptions::belongs_to(CLI::Option* option, const std::vector<std::string>& methods) {
  option->group(group_of(methods));
  owned_.push_back({option, methods});
}

void MethodOptions::check() const {
  const std::string& m = args_->method;
  for (const auto& o : owned_) {
    if (o.option->count() == 0) continue;
    if (std::find(o.methods.begin(), o.methods.end(), m) != o.methods.end()) continue;
    throw InvalidArgument(not_an_option_of(o.option->get_name(), o.methods, m));
  }
  check_method_values(*args_);
}

int MethodOptions::run(const DenoiseCommon& c) const {
  const MethodArgs& a = *args_;
  check_output(c.out, c.overwrite);
  check_report_outputs(c.eval.report, c.eval.plot, c.overwrite);
  Mesh mesh = load(c.in);
  const double edge = mean_edge_length(mesh);
  // Every method but the umbrella ones measures lengths in mean edges.
  check_method_edge_units(c.in, edge, method_uses_edges(a, c.sigma_c_edges.has_value()), a.method);
  int iterations = c.iterations.value_or(default_iterations(a.method));
  const double v0 = signed_volume(mesh).volume;
  std::string parameters;  // the line printed, and kept in the saved file's comment
  auto print_parameters = [&](std::string line) {
    parameters = std::move(line);
    std::cout << parameters << "\n";
  };
  Progress prog;
  auto label = [&](int i) {
    prog.label = a.method + " " + std::to_string(i + 1) + "/" + std::to_string(iterations);
    return std::ref(prog);
  };

  if (c.eval.active()) {
    // The same steps as below, each measured (evaluate_loop.h); the probe
    // only watches the noise, it sets no parameter of these methods.
    std::optional<ProbePoint> probe;
    const double r = c.radius ? *c.radius : c.radius_edges ? *c.radius_edges * edge : 0;
    if (c.estimate_at) {
      if (*c.estimate_at >= static_cast<int>(mesh.n_vertices()))
        throw InvalidArgument(c.in + ": --estimate-at " + std::to_string(*c.estimate_at) + ": the mesh has " +
                              std::to_string(mesh.n_vertices()) + " vertices");
      probe = ProbePoint{-1, {}, *c.estimate_at, r};
    } else if (c.estimate_at_point) {
      const SurfacePoint sp = closest_surface_point(mesh, parse_point(*c.estimate_at_point));
      if (sp.face < 0) throw InvalidMesh(c.in + ": the mesh has no face, so no surface point to probe at");
      probe = ProbePoint{sp.face, sp.barycentric, -1, r};
    }
    print_parameters("parameters: " + describe_method(a, c.sigma_c_edges) + " (mean edge " + fmt(edge) + ")");
    // The saved file records the iteration it holds (a stop rule may keep an earlier one).
    iterations = run_denoise_evaluated(mesh, method_stepper(a, mesh, c.sigma_c_edges), iterations, c.eval, probe,
                                       c.threads, c.overwrite, "bmd denoise --method " + a.method);
  } else if (a.method == "laplacian" || a.method == "taubin") {
    LaplacianSmoother s(mesh);
    LaplacianParams lp = laplacian_params(a);
    TaubinParams tp = taubin_params(a);
    lp.threads = tp.threads = c.threads;
    if (a.method == "laplacian")
      print_parameters("parameters: laplacian lambda=" + fmt(lp.lambda) + " (boundary fixed)");
    else
      print_parameters("parameters: taubin lambda=" + fmt(tp.lambda) + " mu=" + fmt(tp.mu) + " (pass band " +
                       fmt(1 / tp.lambda + 1 / tp.mu, 4) + "; boundary fixed)");
    for (int i = 0; i < iterations; ++i) {
      auto st = a.method == "laplacian" ? s.step(mesh, lp, label(i)) : s.step(mesh, tp, label(i));
      prog.done();
      print_step(i + 1, st, "");
    }
  } else if (a.method == "implicit") {
    ImplicitFairingParams p = implicit_params(a);
    p.threads = c.threads;
    print_parameters("parameters: implicit dt=" + fmt(p.dt) + " operator=" + a.op + " solver=" + a.solver +
                     (p.preserve_volume ? " volume rescaled" : "") + " (mean edge " + fmt(edge) + ")");
    ImplicitFairing f(mesh);
    for (int i = 0; i < iterations; ++i) {
      auto st = f.step(mesh, p, label(i));
      prog.done();
      print_step(i + 1, st,
                 ", residual " + fmt(st.residual, 3) +
                     (st.solver_iterations ? ", cg iterations " + std::to_string(st.solver_iterations) : "") +
                     ", volume scale " + fmt(st.volume_scale));
    }
  } else if (a.method == "jones") {
    JonesParams p = jones_params(a);
    p.threads = c.threads;
    print_parameters("parameters: jones sigma_f=" + fmt(p.sigma_f_edges * edge) + " sigma_g=" +
                     fmt(p.sigma_g_edges * edge) + " (" + fmt(p.sigma_f_edges) + " and " + fmt(p.sigma_g_edges) +
                     " mean edges; mean edge " + fmt(edge) + ")");
    JonesFilter f(mesh);
    for (int i = 0; i < iterations; ++i) {
      auto st = f.step(mesh, p, label(i));
      prog.done();
      print_step(i + 1, st, ", mean triangles " + fmt(st.mean_triangles, 4));
    }
  } else if (a.method == "normal-bilateral") {
    NormalBilateralParams p = normal_bilateral_params(a, c.sigma_c_edges);
    p.threads = c.threads;
    NormalBilateralFilter f(mesh);
    for (int i = 0; i < iterations; ++i) {
      auto st = f.step(mesh, p, label(i));
      prog.done();
      if (i == 0)
        print_parameters("parameters: normal-bilateral sigma_c=" + fmt(st.sigma_c) + " (" +
                         (c.sigma_c_edges ? fmt(*c.sigma_c_edges) + " mean edges" : "mean distance of adjacent centroids") +
                         ") sigma_normal=" + fmt(p.sigma_s) + " normal iterations " +
                         std::to_string(p.normal_iterations) + ", vertex iterations " +
                         std::to_string(p.vertex_iterations) + " (boundary fixed)");
      print_step(i + 1, st, ", mean normal change " + fmt(st.mean_normal_change_deg, 4) + " deg");
    }
  } else {
    throw InvalidArgument("--method " + a.method + " is not one of " + join(method_names(), ", "));
  }

  auto vi = signed_volume(mesh);
  std::cout << "volume: " << fmt(v0) << " -> " << fmt(vi.volume) << " (ratio " << fmt(v0 != 0 ? vi.volume / v0 : 0)
            << (vi.loops_closed ? ", " + std::to_string(vi.loops_closed) + " boundary loops closed virtually" : "")
            << ")\n";
  SaveOptions so;
  so.overwrite = c.overwrite;
  so.encoding = c.ascii ? Encoding::Ascii : Encoding::Binary;
  so.comment = made_by("denoise", c.in);
  so.comment.push_back("method: " + a.method);
  // normal-bilateral prints its line after its first step: none without one.
  if (!parameters.empty()) so.comment.push_back(parameters);
  so.comment.push_back("iterations: " + std::to_string(iterations));
  save(mesh, c.out, so);
  std::cout << "wrote " << c.out << "\n";
  return 0;
}

}  // namespace bmd::cli
