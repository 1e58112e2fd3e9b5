// `bmd denoise`: the bilateral filter over a mesh file, or with --method one
// of the comparison methods (methods.cpp).
#include "common.h"
#include "evaluate_loop.h"
#include "methods.h"

#include "core/bilateral.h"
#include "core/errors.h"
#include "core/estimate.h"
#include "core/volume.h"

#include <iostream>
#include <optional>

namespace bmd::cli {
namespace {

struct DenoiseArgs {
  std::string in, out;
  std::optional<double> sigma_c, sigma_c_edges, sigma_s, sigma_s_edges, rho, radius, radius_edges;
  std::optional<int> estimate_at;
  std::optional<std::string> estimate_at_point;
  bool adaptive = false, preserve_volume = false, include_self = false, overwrite = false, ascii = false;
  int iterations = 3, normal_rings = 1, threads = 0;
  std::string neighbourhood = "connected", normal_weighting = "area", adaptive_sigma_s = "neighbours";
  EvalArgs eval;  // --reference --report --plot --stop-when (evaluate_loop.h)
};

int run_denoise(const DenoiseArgs& a) {
  check_output(a.out, a.overwrite);
  check_report_outputs(a.eval.report, a.eval.plot, a.overwrite);
  LoadReport rep;
  Mesh mesh = load(a.in, &rep);
  for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";  // as `bmd info` prints them
  const ModelScale scale = to_work_frame(mesh);  // lengths below are in its work frame
  std::cout << frame_note(scale);
  const bool estimating = a.estimate_at || a.estimate_at_point;
  const double edge = mean_edge_length(mesh);
  std::string in_edges;  // the model-unit options replacing what is in mean edges
  auto add = [&](bool used, const char* option) {
    if (used) in_edges += (in_edges.empty() ? "" : ", ") + std::string(option);
  };
  const bool defaults = !estimating && !a.adaptive;
  add(a.sigma_c_edges || (defaults && !a.sigma_c), "--sigma-c");
  add(a.sigma_s_edges || (defaults && !a.sigma_s), "--sigma-s");
  add(a.radius_edges.has_value(), "--radius");
  check_edge_units(a.in, edge, in_edges);
  BilateralParams p;  // sigmas left at 0 take the core's defaults, relative to the mean edge
  p.adaptive = a.adaptive;
  if (a.adaptive_sigma_s == "gnf") p.adaptive_sigma_s = AdaptiveSigmaS::WithCentreGnf;
  p.preserve_volume = a.preserve_volume;
  p.include_self = a.include_self;
  p.normal_rings = a.normal_rings;
  p.threads = cap_threads(a.threads);
  p.neighbourhood = a.neighbourhood == "ball" ? Neighbourhood::Ball : Neighbourhood::Connected;
  p.normal_weighting = a.normal_weighting == "unit-sum" ? NormalWeighting::UnitSum : NormalWeighting::Area;
  std::string how;
  std::optional<ProbePoint> probe_at_point;  // --estimate-at-point's pick, re-measured by --report
  const double r = a.radius ? scale.to_work(*a.radius) : a.radius_edges ? *a.radius_edges * edge : 0;
  if (a.estimate_at) {
    auto e = estimate_parameters(mesh, *a.estimate_at, r);
    check_estimate(e, "vertex " + std::to_string(*a.estimate_at), true, !a.sigma_s && !a.sigma_s_edges, scale);
    p = e.to_params(p);
    how = "estimated at vertex " + std::to_string(*a.estimate_at) + " from " + std::to_string(e.neighbours) + " neighbours";
  } else if (a.estimate_at_point) {
    auto pick = estimate_at_point(a.in, mesh, parse_point(*a.estimate_at_point), r, !a.sigma_s && !a.sigma_s_edges, scale);
    probe_at_point = ProbePoint{pick.surface.face, pick.surface.barycentric, -1, r};
    std::cout << "estimate point: " << describe(pick, scale) << "\n";
    p = pick.estimate.to_params(p);
    how = "estimated at that point from " + std::to_string(pick.estimate.neighbours) + " vertices";
  }
  if (a.sigma_c) p.sigma_c = scale.to_work(*a.sigma_c);
  if (a.sigma_c_edges) p.sigma_c = *a.sigma_c_edges * edge;
  if (a.sigma_s) p.sigma_s = scale.to_work(*a.sigma_s);
  if (a.sigma_s_edges) p.sigma_s = *a.sigma_s_edges * edge;
  if (a.rho) p.rho = scale.to_work(*a.rho);
  else if (!estimating) p.rho = 0;  // 2 sigma_c
  if (estimating && (a.sigma_c || a.sigma_c_edges)) p.rho = 2 * p.sigma_c;
  if (!p.adaptive) p = resolve_params(p, edge);  // in model units, to print them

  const std::string parameters =
      p.adaptive ? std::string("parameters: adaptive (per vertex sigma_c = shortest edge, sigma_s = std of |h|") +
                       (a.adaptive_sigma_s == "gnf" ? " with the centre, as the GNF code" : "") + ")"
                 : "parameters: sigma_c=" + fmt(scale.to_model(p.sigma_c)) + " sigma_s=" + fmt(scale.to_model(p.sigma_s)) +
                       " rho=" + fmt(scale.to_model(p.rho)) + " (mean edge " + fmt(scale.to_model(edge)) +
                       (how.empty() ? "" : "; " + how) + ")";
  std::cout << parameters << "\n";
  const double v0 = signed_volume(mesh).volume;
  int iterations_done = a.iterations;
  Progress prog;
  BilateralStats s;
  if (a.eval.active()) {
    // The reference and the report are in model units: no scaled frame here.
    if (scale.exp2 != 0)
      throw InvalidArgument(a.in + ": --reference, --report and --stop-when need coordinates within 2^-64..2^64 "
                            "in magnitude (this mesh is computed in a scaled frame)");
    std::optional<ProbePoint> probe = probe_at_point;
    if (a.estimate_at) probe = ProbePoint{-1, {}, *a.estimate_at, r};
    iterations_done = run_denoise_evaluated(mesh, bilateral_stepper(mesh, p), a.iterations, a.eval, probe, a.threads, a.overwrite);
  } else {
    BilateralFilter filter(mesh);
    for (int i = 0; i < a.iterations; ++i) {
      prog.label = "iteration " + std::to_string(i + 1) + "/" + std::to_string(a.iterations);
      s = filter.step(mesh, p, std::ref(prog), lists_pay_off(a.iterations));
      prog.done();
      std::cout << "iteration " << i + 1 << ": moved " << s.vertices_moved << ", fixed " << s.vertices_fixed
                << ", mean neighbours " << fmt(s.mean_neighbours, 4)
                << ", max displacement " << fmt(scale.to_model(s.max_displacement))
                << ", mean displacement " << fmt(scale.to_model(s.mean_displacement)) << "\n";
    }
  }
  auto vi = signed_volume(mesh);
  std::cout << "volume: " << scale.volume(v0) << " -> " << scale.volume(vi.volume) << " (ratio " << fmt(v0 != 0 ? vi.volume / v0 : 0)
            << (vi.loops_closed ? ", " + std::to_string(vi.loops_closed) + " boundary loops closed virtually" : "")
            << (p.preserve_volume ? ", preserved" : "") << ")\n";
  to_model_frame(mesh, scale);
  SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? Encoding::Ascii : Encoding::Binary;
  // How the file was made, in its header: the line printed above, the options
  // that shape the filter without a number of their own, and the iterations.
  so.comment = made_by("denoise", a.in);
  so.comment.push_back("method: bilateral");
  so.comment.push_back(parameters);
  so.comment.push_back("options: neighbourhood " + a.neighbourhood + ", normal rings " + std::to_string(p.normal_rings) +
                       ", normal weighting " + a.normal_weighting + (p.include_self ? ", include self" : "") +
                       (p.preserve_volume ? ", preserve volume" : "") +
                       (scale.exp2 ? ", computed scaled by 2^" + std::to_string(-scale.exp2) : ""));
  so.comment.push_back("iterations: " + std::to_string(iterations_done));
  save(mesh, a.out, so);
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

Subcommand add_denoise(CLI::App& app) {
  auto args = std::make_shared<DenoiseArgs>();
  DenoiseArgs& d = *args;
  auto* den = app.add_subcommand("denoise", "Denoise a mesh with the bilateral filter or another --method");
  den->add_option("IN", d.in, "Input mesh (.obj .ply .off .stl)")->required();
  den->add_option("-o,--output", d.out, "Output mesh; format from the extension")->required();
  auto* sc = den->add_option("--sigma-c", d.sigma_c, "Closeness sigma in model units (default 1 mean edge)")->check(positive_number());
  auto* sce = den->add_option("--sigma-c-edges", d.sigma_c_edges, "Closeness sigma in mean edge lengths")->check(positive_number());
  auto* ss = den->add_option("--sigma-s", d.sigma_s, "Similarity sigma in model units (default 0.35 mean edge)")->check(positive_number());
  auto* sse = den->add_option("--sigma-s-edges", d.sigma_s_edges, "Similarity sigma in mean edge lengths")->check(positive_number());
  auto* rho = den->add_option("--rho", d.rho, "Neighbourhood radius in model units (default 2 sigma_c)")->check(positive_number());
  auto* est = den->add_option("--estimate-at", d.estimate_at, "The paper's scheme: sigma_c = radius, rho = 2 radius, "
                              "sigma_s = std of offsets around this vertex")->check(non_negative_number());
  auto* estp = den->add_option("--estimate-at-point", d.estimate_at_point, "The same at the surface point nearest X,Y,Z "
                               "(model units; what the viewer's pick copies)")->check(point_triple());
  auto* rad = den->add_option("--radius", d.radius, "Radius for --estimate-at(-point), model units")->check(positive_number());
  auto* rade = den->add_option("--radius-edges", d.radius_edges, "Radius for --estimate-at(-point), mean edge lengths")->check(positive_number());
  auto* ada = den->add_flag("--adaptive", d.adaptive, "Per vertex: sigma_c = shortest incident edge, sigma_s = std of |h|");
  auto* ass = den->add_option("--adaptive-sigma-s", d.adaptive_sigma_s, "neighbours (default) or gnf: also count the "
                              "centre's h = 0, as the GNF code (Zhang et al. 2015) computes it")
                  ->check(CLI::IsMember({"neighbours", "gnf"}))
                  ->needs(ada);
  auto* its = den->add_option("--iterations", d.iterations, "Number of iterations (default 3; see --method)")->check(non_negative_number());
  auto* pv = den->add_flag("--preserve-volume", d.preserve_volume, "Rescale about the centroid to keep the volume after each step");
  auto* nr = den->add_option("--normal-rings", d.normal_rings, "Rings of faces averaged for the normal (default 1)")->check(CLI::Range(1, 16));
  auto* nw = den->add_option("--normal-weighting", d.normal_weighting, "area (default, the paper) or unit-sum")
      ->check(CLI::IsMember({"area", "unit-sum"}));
  auto* nb = den->add_option("--neighbourhood,--neighborhood", d.neighbourhood, "connected (default: grown over edges) or ball")
      ->check(CLI::IsMember({"connected", "ball"}));
  auto* is = den->add_flag("--include-self", d.include_self, "Count the vertex as its own neighbour (off by default)");
  den->add_option("--threads", d.threads, "Threads (default 0 = all; at most the hardware threads; the result is the same for any count)")
      ->check(non_negative_number());
  den->add_flag("--ascii", d.ascii, "Write PLY or STL as text (default binary)");
  den->add_flag("--overwrite", d.overwrite, "Replace the output file if it exists");
  sc->excludes(sce);
  ss->excludes(sse);
  rad->excludes(rade);
  est->excludes(estp);
  ada->excludes(est)->excludes(estp)->excludes(sc)->excludes(sce)->excludes(ss)->excludes(sse);
  add_eval_options(den, d.eval);
  den->callback([&d] {
    if (d.estimate_at && !d.radius && !d.radius_edges)
      throw CLI::ValidationError("--estimate-at", "needs --radius or --radius-edges");
    if (d.estimate_at_point && !d.radius && !d.radius_edges)
      throw CLI::ValidationError("--estimate-at-point", "needs --radius or --radius-edges");
    if ((d.radius || d.radius_edges) && !d.estimate_at && !d.estimate_at_point)
      throw CLI::ValidationError(d.radius ? "--radius" : "--radius-edges", "needs --estimate-at or --estimate-at-point");
  });

  // --method and the other methods' options; the options above are the
  // bilateral filter's (--sigma-c-edges also normal-bilateral's spatial sigma).
  auto methods = std::make_shared<MethodOptions>(den);
  // --estimate-at(-point) and its radius: the bilateral filter's estimate,
  // and for every method the probe of --report (refused below without it).
  for (CLI::Option* o : {sc, ss, sse, rho, ada, ass, pv, nr, nw, nb, is}) methods->belongs_to(o, {"bilateral"});
  methods->belongs_to(sce, {"bilateral", "normal-bilateral"});

  return {den, [args, methods, its] {
            methods->check();
            if (methods->bilateral()) return run_denoise(*args);
            const DenoiseArgs& a = *args;
            if ((a.estimate_at || a.estimate_at_point) && !a.eval.active())
              throw InvalidArgument(std::string(a.estimate_at ? "--estimate-at" : "--estimate-at-point") +
                                    " with --method " + methods->args().method +
                                    " places the probe of --reference, --report or --stop-when: give one of them");
            return methods->run({.in = a.in,
                                 .out = a.out,
                                 .iterations = its->count() ? std::optional<int>(a.iterations) : std::nullopt,
                                 .sigma_c_edges = a.sigma_c_edges,
                                 .threads = cap_threads(a.threads),
                                 .overwrite = a.overwrite,
                                 .ascii = a.ascii,
                                 .eval = a.eval,
                                 .estimate_at = a.estimate_at,
                                 .estimate_at_point = a.estimate_at_point,
                                 .radius = a.radius,
                                 .radius_edges = a.radius_edges});
          }};
}

}  // namespace bmd::cli
