// `bmd estimate`: the paper's parameter estimate around a vertex.
#include "common.h"

#include "core/estimate.h"
#include "core/volume.h"

#include <iostream>
#include <optional>

namespace bmd::cli {
namespace {

int run_estimate(const std::string& in, int vertex, std::optional<double> radius, std::optional<double> radius_edges) {
  Mesh m = load(in);
  const ModelScale scale = to_work_frame(m);  // lengths below are in its work frame
  check_edge_units(in, mean_edge_length(m), radius ? "" : "--radius");
  double r = radius ? scale.to_work(*radius) : *radius_edges * mean_edge_length(m);
  auto e = estimate_parameters(m, vertex, r);
  check_estimate(e, "vertex " + std::to_string(vertex), true, false, scale);
  std::cout << frame_note(scale) << "sigma_c=" << exact(scale.to_model(e.sigma_c))
            << "\nsigma_s=" << exact(scale.to_model(e.sigma_s)) << "\nrho=" << exact(scale.to_model(e.rho))
            << "\nneighbours=" << e.neighbours << "\n";
  return 0;
}

}  // namespace

Subcommand add_estimate(CLI::App& app) {
  struct Args {
    std::string in;
    int vertex = 0;
    std::optional<double> r, re;
  };
  auto args = std::make_shared<Args>();
  auto& [est_in, est_vertex, est_r, est_re] = *args;
  auto* esc = app.add_subcommand("estimate", "The paper's parameter estimate around a vertex");
  esc->add_option("IN", est_in, "Mesh")->required();
  esc->add_option("--vertex", est_vertex, "Centre vertex, 0-based")->required()->check(non_negative_number());
  auto* er = esc->add_option("--radius", est_r, "Radius in model units")->check(positive_number());
  auto* ere = esc->add_option("--radius-edges", est_re, "Radius in mean edge lengths")->check(positive_number());
  er->excludes(ere);
  esc->callback([&est_r, &est_re] {
    if (!est_r && !est_re) throw CLI::RequiredError("--radius or --radius-edges");
  });

  return {esc, [args] { return run_estimate(args->in, args->vertex, args->r, args->re); }};
}

}  // namespace bmd::cli
