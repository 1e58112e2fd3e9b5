// `bmd metrics`: error of a result against a clean mesh.
#include "common.h"

#include "region_args.h"

#include "core/errors.h"
#include "core/eval/evaluate.h"
#include "core/eval/self_intersections.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

namespace bmd::cli {
namespace {

// θ and the mean vertex distance over the faces and vertices of a part:
// the region (weight 1), the rest (weight 0); the border between is left out.
struct PartMetrics {
  std::size_t faces = 0, vertices = 0;
  double theta_deg = 0, mean_vertex_distance = 0;
};

PartMetrics part(const Mesh& r, const Mesh& c, const std::vector<float>& face_error, const std::vector<float>& w,
                 float in) {
  PartMetrics m;
  double theta = 0, dist = 0;
  for (auto f : r.faces()) {
    bool all = true;
    for (auto v : r.fv_range(f)) all = all && w[std::size_t(v.idx())] == in;
    if (!all) continue;
    const float e = face_error[std::size_t(f.idx())];
    theta += std::isnan(e) ? 90.0 : e;  // a collapsed face counts 90 degrees, as in theta_deg
    ++m.faces;
  }
  for (auto v : r.vertices()) {
    if (w[std::size_t(v.idx())] != in || r.is_isolated(v)) continue;
    dist += (r.point(v) - c.point(v)).norm();
    ++m.vertices;
  }
  m.theta_deg = m.faces ? theta / double(m.faces) : NAN;
  m.mean_vertex_distance = m.vertices ? dist / double(m.vertices) : NAN;
  return m;
}

int run_metrics(const std::string& result, const std::string& reference, bool json, const RegionArgs& region) {
  Mesh r = load(result), c = load(reference);
  try {
    require_same_connectivity(r, c);
  } catch (const InvalidMesh& e) {  // core's message has the counts; the files are the CLI's to name
    throw InvalidMesh(result + " against the reference " + reference + ": " + e.what());
  }
  const Evaluator eval(c);
  const ReferenceMetrics m = eval.evaluate(r, {SurfaceDistance::Never, 0});
  const std::size_t si = count_self_intersections(r);
  // NaN (nothing to measure) is written as null.
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  nlohmann::ordered_json out{{"theta_deg", number(m.theta_deg)},
                             {"ev", number(m.ev)},
                             {"mean_vertex_distance", number(m.mean_vertex_distance)},
                             {"volume_ratio", number(m.volume_ratio)},
                             {"self_intersections", si},
                             {"degenerate_faces", m.degenerate_faces}};
  if (!json) {
    std::cout << "theta_deg=" << fmt(m.theta_deg) << "\nev=" << fmt(m.ev)
              << "\nmean_vertex_distance=" << fmt(m.mean_vertex_distance) << "\nvolume_ratio=" << fmt(m.volume_ratio)
              << "\nself_intersections=" << si << "\ndegenerate_faces=" << m.degenerate_faces << "\n";
  }
  if (m.degenerate_faces)
    std::cerr << "bmd: note: " << result << ": " << m.degenerate_faces
              << " faces collapsed to zero area; each counts 90 degrees in theta_deg\n";
  if (region.active()) {
    // The region and the rest judged apart (the border between left out).
    RegionArgs plain = region;
    plain.protect = false;
    std::vector<float> w;
    {
      std::streambuf* out = std::cout.rdbuf(nullptr);  // region_weights_for's line is for denoise
      try {
        w = region_weights_for(plain, r);
      } catch (...) {
        std::cout.rdbuf(out);
        throw;
      }
      std::cout.rdbuf(out);
    }
    const std::vector<float> fe = eval.face_normal_error_deg(r);
    const PartMetrics in = part(r, c, fe, w, 1.f), rest = part(r, c, fe, w, 0.f);
    for (const auto& [name, p] : {std::pair{"region", in}, std::pair{"rest", rest}})
      out[name] = {{"faces", p.faces},
                   {"theta_deg", number(p.theta_deg)},
                   {"mean_vertex_distance", number(p.mean_vertex_distance)}};
    if (!json) {
      std::cout << "region_faces=" << in.faces << "\nregion_theta_deg=" << fmt(in.theta_deg)
                << "\nregion_mean_vertex_distance=" << fmt(in.mean_vertex_distance) << "\nrest_faces=" << rest.faces
                << "\nrest_theta_deg=" << fmt(rest.theta_deg)
                << "\nrest_mean_vertex_distance=" << fmt(rest.mean_vertex_distance) << "\n";
    }
  }
  if (json) std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

Subcommand add_metrics(CLI::App& app) {
  struct Args {
    std::string result, reference;
    bool json = false;
    RegionArgs region;
  };
  auto args = std::make_shared<Args>();
  auto& [result, reference, json, region] = *args;
  auto* met = app.add_subcommand("metrics", "Error of a result against a clean mesh with the same connectivity");
  met->add_option("RESULT", result, "Denoised mesh")->required();
  met->add_option("--reference", reference, "Clean mesh")->required();
  met->add_flag("--json", json, "Print JSON (keys theta_deg, ev, mean_vertex_distance, volume_ratio, self_intersections, degenerate_faces)");
  met->add_option("--region", region.file, "Also judge this region (bmd denoise --region's file) and the rest apart: "
                                           "region_* and rest_* lines (JSON: \"region\" and \"rest\" objects)")
      ->check(CLI::ExistingFile);
  met->add_option("--region-sphere", region.spheres, "The same for the vertices within X,Y,Z,R (model units)");
  met->add_option("--region-border", region.border_edges,
                  "The border left out between the region and the rest, mean edges (default 2)")
      ->check(app::non_negative_number());

  return {met, [args] { return run_metrics(args->result, args->reference, args->json, args->region); }};
}

}  // namespace bmd::cli
