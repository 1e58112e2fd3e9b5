// `bmd denoise`: the bilateral filter over a mesh file, or with --method one
// of the comparison methods (methods.cpp).
#include "common.h"
#include "denoise_auto.h"
#include "denoise_method.h"
#include "evaluate_loop.h"
#include "methods.h"
#include "region_args.h"

#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/eval/auto_choose.h"
#include "core/filter/estimate.h"
#include "core/methods/bilateral_settings.h"
#include "core/volume.h"

#include <iostream>
#include <optional>

namespace bmd::cli {
namespace {

struct DenoiseArgs {
  std::string in, out;
  std::optional<double> radius, radius_edges;
  std::optional<int> estimate_at;
  std::optional<std::string> estimate_at_point;
  bool overwrite = false, ascii = false, automatic = false, flip_orientation = false;
  std::size_t auto_sample = AutoParams{}.search_vertices;
  int auto_confirm = AutoParams{}.confirm;
  int auto_around = -1;
  int iterations = 3, threads = 0;
  EvalArgs eval;  // --reference --report --plot --stop-when (evaluate_loop.h)
  RegionArgs region;  // --region --region-sphere --region-border --protect
  MethodSettings method;  // --method and its options, from the registry (filled after parsing)
};

int run_denoise(const DenoiseArgs& a) {
  check_output(a.out, a.overwrite);
  check_report_outputs(a.eval.report, a.eval.plot, a.overwrite);
  LoadReport rep;
  FileAttributes attrs;
  Mesh mesh = load(a.in, &rep, &attrs);
  require_surface(mesh, a.in);
  for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";  // as `bmd info` prints them
  const std::vector<float> weights = region_weights_for(a.region, mesh);  // in model units, before scaling
  const ModelScale scale = to_work_frame(mesh);  // lengths below are in its work frame
  std::cout << frame_note(scale);
  const bool estimating = a.estimate_at || a.estimate_at_point;
  const double edge = mean_edge_length(mesh);
  const MethodSettings& m = a.method;
  auto given = [&](const char* key) { return m.is_set(key); };
  auto value = [&](const char* key) { return m.get(key); };
  const bool adaptive = value("adaptive") != 0;
  std::string in_edges;  // the model-unit options replacing what is in mean edges
  auto add = [&](bool used, const char* option) {
    if (used) in_edges += (in_edges.empty() ? "" : ", ") + std::string(option);
  };
  const bool defaults = !estimating && !adaptive;
  add(given("sigma-c-edges") || (defaults && !given("sigma-c")), "--sigma-c");
  add(given("sigma-s-edges") || (defaults && !given("sigma-s")), "--sigma-s");
  add(given("rho-edges"), "--rho");
  add(a.radius_edges.has_value(), "--radius");
  check_edge_units(a.in, edge, in_edges);
  // The options without a length (sigmas left at 0 take the core's
  // defaults, relative to the mean edge); the lengths are set below, in the
  // work frame.
  BilateralParams p = bilateral_shape(m);
  p.threads = cap_threads(a.threads);
  std::string how;
  std::optional<ProbePoint> probe_at_point;  // --estimate-at-point's pick, re-measured by --report
  const double r = a.radius ? scale.to_work(*a.radius) : a.radius_edges ? *a.radius_edges * edge : 0;
  if (a.estimate_at) {
    auto e = estimate_parameters(mesh, *a.estimate_at, r);
    check_estimate(e, "vertex " + std::to_string(*a.estimate_at), true, !given("sigma-s") && !given("sigma-s-edges"), scale);
    p = e.to_params(p);
    how = "estimated at vertex " + std::to_string(*a.estimate_at) + " from " + std::to_string(e.neighbours) + " neighbours";
  } else if (a.estimate_at_point) {
    auto pick = estimate_at_point(a.in, mesh, parse_point(*a.estimate_at_point), r, !given("sigma-s") && !given("sigma-s-edges"), scale);
    probe_at_point = ProbePoint{pick.surface.face, pick.surface.barycentric, -1, r};
    std::cout << "estimate point: " << describe(pick, scale) << "\n";
    p = pick.estimate.to_params(p);
    how = "estimated at that point from " + std::to_string(pick.estimate.neighbours) + " vertices";
  }
  if (given("sigma-c")) p.sigma_c = scale.to_work(value("sigma-c"));
  if (given("sigma-c-edges")) p.sigma_c = value("sigma-c-edges") * edge;
  if (given("sigma-s")) p.sigma_s = scale.to_work(value("sigma-s"));
  if (given("sigma-s-edges")) p.sigma_s = value("sigma-s-edges") * edge;
  if (given("rho")) p.rho = scale.to_work(value("rho"));
  else if (given("rho-edges")) p.rho = value("rho-edges") * edge;
  else if (!estimating) p.rho = 0;  // 2 sigma_c
  if (estimating && !given("rho") && !given("rho-edges") && (given("sigma-c") || given("sigma-c-edges")))
    p.rho = 2 * p.sigma_c;
  if (!p.adaptive) p = resolve_params(p, edge);  // in model units, to print them

  const std::string parameters =
      p.adaptive ? std::string("parameters: adaptive (per vertex sigma_c = shortest edge, sigma_s = std of |h|") +
                       (p.adaptive_sigma_s == AdaptiveSigmaS::WithCentreGnf ? " with the centre, as the GNF code" : "") + ")"
                 : "parameters: sigma_c=" + fmt(scale.to_model(p.sigma_c)) + " sigma_s=" + fmt(scale.to_model(p.sigma_s)) +
                       " rho=" + fmt(scale.to_model(p.rho)) + " (mean edge " + fmt(scale.to_model(edge)) +
                       (how.empty() ? "" : "; " + how) + ")";
  std::cout << parameters << "\n";
  const double v0 = signed_volume(mesh).volume;
  int iterations_done = a.iterations;
  Progress prog;
  BilateralStats s;
  if (a.eval.active()) {
    refuse_scaled_evaluation(a.in, scale);
    std::optional<ProbePoint> probe = probe_at_point;
    if (a.estimate_at) probe = ProbePoint{-1, {}, *a.estimate_at, r};
    std::shared_ptr<MethodStepper> step = bilateral_stepper(mesh, p);
    if (!weights.empty()) step = in_region(std::move(step), weights);
    iterations_done = run_denoise_evaluated(mesh, *step, a.iterations, a.eval, probe, a.threads, a.overwrite);
  } else {
    BilateralFilter filter(mesh);
    for (int i = 0; i < a.iterations; ++i) {
      prog.label = "iteration " + std::to_string(i + 1) + "/" + std::to_string(a.iterations);
      const std::vector<Vec3> before = weights.empty() ? std::vector<Vec3>{} : positions(mesh);
      s = filter.step(mesh, p, std::ref(prog), lists_pay_off(a.iterations));
      if (!weights.empty()) apply_region(mesh, before, weights).restate(s);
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
  if (!p.preserve_volume && v0 != 0) warn_if_shrunk(vi.volume / v0);
  to_model_frame(mesh, scale);
  SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? Encoding::Ascii : Encoding::Binary;
  so.reverse_faces = a.flip_orientation;
  // How the file was made, in its header: the line printed above, the options
  // that shape the filter without a number of their own, and the iterations.
  so.comment = made_by("denoise", a.in);
  so.comment.push_back("method: bilateral");
  so.comment.push_back(parameters);
  so.comment.push_back("options: neighbourhood " + m.text("neighbourhood") + ", normal rings " +
                       std::to_string(p.normal_rings) + ", normal weighting " + m.text("normal-weighting") + (p.include_self ? ", include self" : "") +
                       (p.preserve_volume ? ", preserve volume" : "") +
                       (scale.exp2 ? ", computed scaled by 2^" + std::to_string(-scale.exp2) : ""));
  so.comment.push_back("iterations: " + std::to_string(iterations_done));
  if (a.region.active()) so.comment.push_back(region_comment(a.region));
  if (a.flip_orientation) so.comment.push_back("faces: wound the other way round (--flip-orientation)");
  so.attributes = &attrs;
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
  den->add_option("-o,--output", d.out,
                  "Output mesh; format from the extension. Everything else the input carries is written back "
                  "(texture coordinates, colours, polygons, groups, materials, PLY properties; vertex i stays "
                  "vertex i); vertex normals are recomputed from the new positions")
      ->required();
  auto* est = den->add_option("--estimate-at", d.estimate_at, "The paper's scheme: sigma_c = radius, rho = 2 radius, "
                              "sigma_s = std of offsets around this vertex")->check(non_negative_number());
  auto* estp = den->add_option("--estimate-at-point", d.estimate_at_point, "The same at the surface point nearest X,Y,Z "
                               "(model units; what the viewer's pick copies)")->check(point_triple());
  auto* rad = den->add_option("--radius", d.radius, "Radius for --estimate-at(-point), model units")->check(positive_number());
  auto* rade = den->add_option("--radius-edges", d.radius_edges, "Radius for --estimate-at(-point), mean edge lengths")->check(positive_number());
  auto* its = den->add_option("--iterations", d.iterations, "Number of iterations (default: the method's, see --method)")
                  ->check(non_negative_number());
  den->add_option("--threads", d.threads, "Threads (default 0 = all; at most the hardware threads; the result is the same for any count)")
      ->check(non_negative_number());
  den->add_flag("--ascii", d.ascii, "Write PLY or STL as text (default binary)");
  den->add_flag("--overwrite", d.overwrite, "Replace the output file if it exists");
  den->add_flag("--flip-orientation", d.flip_orientation,
                "Write every face wound the other way round (the viewer's View > Flip orientation; "
                "the filter's result does not depend on the orientation)");
  den->add_flag("--auto", d.automatic,
                "Choose the method, its parameters and the iterations without a reference: every method over a "
                "small grid, each stopped at the reference-free estimate's minimum and ranked by the recorrupted score of the face normals; prints the ranking and the plain command");
  auto* sample = den->add_option("--auto-sample", d.auto_sample,
                                 "With --auto: above this many vertices (at least " +
                                     std::to_string(kMinSearchVertices) + ") the search runs on a sample "
                                     "of this many in 8 patches (default " + std::to_string(d.auto_sample) +
                                     "); 0 searches the whole mesh (minutes at 500K vertices)");
  auto* confirm = den->add_option("--auto-confirm", d.auto_confirm,
                                  "With --auto: on a sampled search, run the best N again on the whole mesh, "
                                  "which ranks them (default " + std::to_string(d.auto_confirm) + ": none)")
                      ->check(non_negative_number());
  auto* around = den->add_option("--auto-around", d.auto_around,
                                 "With --auto: search on one patch of about " +
                                     std::to_string(AutoParams{}.around_vertices) +
                                     " vertices grown from this vertex (a region that matters), not on patches "
                                     "over the whole mesh; the choice applies to the whole mesh")
                     ->check(non_negative_number());
  around->excludes(sample);  // the patch's size is AutoParams::around_vertices
  rad->excludes(rade);
  est->excludes(estp);
  add_eval_options(den, d.eval);
  add_region_options(den, d.region);

  // --method and every method's options, declared from the registry.
  auto methods = std::make_shared<MethodOptions>(den, MethodOptions::Values::One);
  auto o = [&](const char* key) { return methods->option(key); };
  o("sigma-c")->excludes(o("sigma-c-edges"));
  o("sigma-s")->excludes(o("sigma-s-edges"));
  o("rho")->excludes(o("rho-edges"));
  o("adaptive-sigma-s")->needs(o("adaptive"));
  o("adaptive")->excludes(est)->excludes(estp);
  for (const char* k : {"sigma-c", "sigma-c-edges", "sigma-s", "sigma-s-edges", "rho", "rho-edges"})
    o("adaptive")->excludes(o(k));
  den->callback([&d, sample, confirm, around] {
    if (around->count() && !d.automatic) throw CLI::ValidationError("--auto-around", "needs --auto");
    if (sample->count() && !d.automatic) throw CLI::ValidationError("--auto-sample", "needs --auto");
    if (confirm->count() && !d.automatic) throw CLI::ValidationError("--auto-confirm", "needs --auto");
    if (d.auto_sample > 0 && d.auto_sample < kMinSearchVertices)
      throw CLI::ValidationError("--auto-sample", "0 (the whole mesh) or at least " +
                                                      std::to_string(kMinSearchVertices) + " vertices");
    if (d.estimate_at && !d.radius && !d.radius_edges)
      throw CLI::ValidationError("--estimate-at", "needs --radius or --radius-edges");
    if (d.estimate_at_point && !d.radius && !d.radius_edges)
      throw CLI::ValidationError("--estimate-at-point", "needs --radius or --radius-edges");
    if ((d.radius || d.radius_edges) && !d.estimate_at && !d.estimate_at_point)
      throw CLI::ValidationError(d.radius ? "--radius" : "--radius-edges", "needs --estimate-at or --estimate-at-point");
  });

  return {den, [args, methods, its] {
            methods->check();
            DenoiseArgs& a = *args;
            a.method = methods->settings();
            bool iterations_given = its->count() > 0;
            if (a.automatic) {
              if (iterations_given || a.estimate_at || a.estimate_at_point ||
                  !(a.method == MethodSettings(method("bilateral"))))
                throw InvalidArgument("--auto chooses the method, its options and --iterations: give none of them");
              check_output(a.out, a.overwrite);
              AutoChoice c = choose_automatically(a.in, a.out, cap_threads(a.threads), a.auto_sample, a.auto_confirm, a.auto_around);
              a.method = c.settings;
              a.iterations = c.iterations;
              iterations_given = true;
            }
            if (a.method.name() == "bilateral") return run_denoise(a);
            if ((a.estimate_at || a.estimate_at_point) && !a.eval.active())
              throw InvalidArgument(std::string(a.estimate_at ? "--estimate-at" : "--estimate-at-point") +
                                    " with --method " + a.method.name() +
                                    " places the probe of --reference, --report or --stop-when: give one of them");
            return run_method({.in = a.in,
                               .out = a.out,
                               .iterations = iterations_given ? std::optional<int>(a.iterations) : std::nullopt,
                               .threads = cap_threads(a.threads),
                               .overwrite = a.overwrite,
                               .ascii = a.ascii,
                               .flip_orientation = a.flip_orientation,
                               .eval = a.eval,
                               .estimate_at = a.estimate_at,
                               .estimate_at_point = a.estimate_at_point,
                               .radius = a.radius,
                               .radius_edges = a.radius_edges,
                               .region = a.region},
                              a.method);
          }};
}

}  // namespace bmd::cli
