// `bmd estimate`: the paper's parameter estimate around a vertex or at the
// surface point nearest a given position.
#include "common.h"

#include "core/filter/estimate.h"
#include "core/volume.h"

#include <iostream>
#include <optional>

namespace bmd::cli {
namespace {

struct EstimateArgs {
  std::string in;
  std::optional<int> vertex;
  std::optional<std::string> point;
  std::optional<double> radius, radius_edges;
};

int run_estimate(const EstimateArgs& a) {
  Mesh m = load(a.in);
  const ModelScale scale = to_work_frame(m);  // lengths below are in its work frame
  check_edge_units(a.in, mean_edge_length(m), a.radius ? "" : "--radius");
  const double r = a.radius ? scale.to_work(*a.radius) : *a.radius_edges * mean_edge_length(m);
  std::cout << frame_note(scale);
  EstimatedParams e;
  if (a.vertex) {
    e = estimate_parameters(m, *a.vertex, r);
    check_estimate(e, "vertex " + std::to_string(*a.vertex), true, false, scale);
  } else {
    const PointPick pick = estimate_at_point(a.in, m, parse_point(*a.point), r, false, scale);
    const SurfacePoint& s = pick.surface;
    e = pick.estimate;
    std::cout << "point=" << exact(scale.to_model(s.point[0])) << "," << exact(scale.to_model(s.point[1])) << ","
              << exact(scale.to_model(s.point[2])) << "\nface=" << s.face << "\nbarycentric=" << exact(s.barycentric[0])
              << "," << exact(s.barycentric[1]) << "," << exact(s.barycentric[2])
              << "\nnearest_vertex=" << e.nearest_vertex << "\ndistance=" << exact(scale.to_model(s.distance)) << "\n";
  }
  std::cout << "sigma_c=" << exact(scale.to_model(e.sigma_c)) << "\nsigma_s=" << exact(scale.to_model(e.sigma_s))
            << "\nrho=" << exact(scale.to_model(e.rho)) << "\nneighbours=" << e.neighbours << "\n";
  return 0;
}

}  // namespace

Subcommand add_estimate(CLI::App& app) {
  auto args = std::make_shared<EstimateArgs>();
  EstimateArgs& a = *args;
  auto* esc = app.add_subcommand("estimate", "The paper's parameter estimate around a vertex or a surface point");
  esc->add_option("IN", a.in, "Mesh")->required();
  auto* ev = esc->add_option("--vertex", a.vertex, "Centre vertex, 0-based")->check(non_negative_number());
  auto* ep = esc->add_option("--point", a.point, "Centre: the surface point nearest X,Y,Z (model units)")
                 ->check(point_triple());
  auto* er = esc->add_option("--radius", a.radius, "Radius in model units")->check(positive_number());
  auto* ere = esc->add_option("--radius-edges", a.radius_edges, "Radius in mean edge lengths")->check(positive_number());
  er->excludes(ere);
  ev->excludes(ep);
  esc->callback([&a] {
    if (!a.vertex && !a.point) throw CLI::RequiredError("--vertex or --point");
    if (!a.radius && !a.radius_edges) throw CLI::RequiredError("--radius or --radius-edges");
  });

  return {esc, [args] { return run_estimate(*args); }};
}

}  // namespace bmd::cli
