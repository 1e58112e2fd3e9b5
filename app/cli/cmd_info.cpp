// `bmd info`: what a mesh file holds.
#include "common.h"

#include "core/noise_level.h"
#include "core/tangential_noise.h"
#include "core/eval/auto_choose.h"
#include "core/eval/self_intersections.h"
#include "core/topology.h"
#include "core/volume.h"

#include <cstddef>
#include <iostream>
#include <string>

namespace bmd::cli {

namespace {

// "12 crossing face pairs", with what the count could not do or found besides.
std::string self_intersections_text(const Mesh& m) {
  SelfIntersectionCount c;
  count_self_intersections(m, nullptr, 0, &c);
  std::string t = (c.complete ? "" : "at least ") + std::to_string(c.pairs) + " crossing face pairs";
  if (c.duplicate_faces) t += " (" + std::to_string(c.duplicate_faces) + " duplicate faces among them)";
  if (!c.complete)
    t += "; the count stopped at its budget of " + std::to_string(SelfIntersectionCount::kTestsPerFace) +
         " exact tests per face: the faces lie over each other by the thousand";
  return t;
}

// The jitter within the surface (tangential_noise.h), measured as `bmd
// denoise --auto` measures it (on its search sample above its size), and
// which way that makes the score add its noise: what --auto will print.
std::string jitter_line(const Mesh& m, const NoiseLevel& nl) {
  const AutoParams defaults;
  const std::size_t size = sampled_above(defaults);
  const bool sampled = m.n_vertices() > size;
  const double tau = sampled ? tangential_noise_level(search_sample(m, size).mesh) : tangential_noise_level(m);
  std::string t = "jitter within the surface: " + fmt(tau) + " (" + fmt(tau / nl.mean_edge, 4) + " mean edges" +
                  (sampled ? ", on a sample of " + std::to_string(size) + " vertices" : "") + ")";
  const NoiseModel model = ranking_for(nl);
  if (added_noise_level(nl, model) > 0)  // else --auto has no noise to choose against
    t += std::string(": --auto scores with noise ") +
         (isotropic_noise(tau, nl, model) ? "in every direction" : "along the normals");
  return t;
}

// Above this many faces `bmd info` leaves the self-intersection count out
// unless asked: the count costs about as much as the load itself (at 17.8M
// faces, 5 s of a 10 s report on 2 cores), and the rest of the report is
// what a quick look at a big scan wants. The viewer's Judge tab and `bmd
// metrics` count at any size.
constexpr std::size_t kDefaultSelfIntersectionMaxFaces = 4'000'000;

struct InfoArgs {
  std::string in;
  std::size_t self_intersection_max_faces = kDefaultSelfIntersectionMaxFaces;
};

int run_info(const InfoArgs& a) {
  const std::string& in = a.in;
  LoadReport rep;
  FileAttributes attrs;
  Mesh m = load(in, &rep, &attrs);
  auto s = summarize(m);
  auto v = signed_volume(m);
  std::cout << "file: " << in << " (" << rep.format << ")\n"
            << "vertices: " << s.vertices << " (" << s.unreferenced_vertices << " unreferenced)\n"
            << "faces: " << s.faces;
  if (rep.polygons_triangulated) std::cout << " (" << rep.polygons_triangulated << " polygons triangulated)";
  std::cout << "\nedges: " << s.edges << "\n"
            << "boundary loops: " << s.boundary_loops << " (" << s.boundary_edges << " boundary edges)\n"
            << "non-manifold: " << rep.faces_on_split_vertices << " faces kept on " << rep.vertices_added_by_split
            << " split vertices\n"
            << "degenerate faces: " << s.degenerate_faces << "\n"
            << "self-intersections: "
            << (s.faces <= a.self_intersection_max_faces
                    ? self_intersections_text(m)
                    : "not counted (" + std::to_string(s.faces) + " faces, more than --self-intersections-max-faces " +
                          std::to_string(a.self_intersection_max_faces) + ")")
            << "\n"
            << "mean edge length: " << fmt(s.mean_edge) << "\n"
            << "bounding box: [" << fmt(s.bbox_min[0]) << ", " << fmt(s.bbox_min[1]) << ", " << fmt(s.bbox_min[2])
            << "] - [" << fmt(s.bbox_max[0]) << ", " << fmt(s.bbox_max[1]) << ", " << fmt(s.bbox_max[2]) << "]\n"
            << "volume: " << fmt(v.volume);
  if (v.loops_closed) std::cout << " (" << v.loops_closed << " boundary loops closed virtually)";
  std::cout << "\n";
  // What a save writes back besides positions and faces (attributes.h).
  if (!attrs.carried.empty()) {
    std::string names;
    for (const auto& c : attrs.carried) names += (names.empty() ? "" : ", ") + c;
    std::cout << "carries: " << names << " (written back on saving; vertex normals recomputed)\n";
  }
  // The noise level from the mesh alone (noise_level.h): a scan's sigma_s.
  if (s.faces > 0 && s.mean_edge > 0) {
    const auto nl = measured_noise_level(m);
    std::cout << (nl ? noise_level_line(*nl) : "noise level: not measured (no patch of " + std::to_string(kNoisePatchMinVertices) + " vertices or more)") << "\n";
    if (nl) std::cout << jitter_line(m, *nl) << "\n";
  }
  for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";
  return 0;
}

}  // namespace

Subcommand add_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  auto* inf = app.add_subcommand("info", "Counts, boundary, non-manifold and degenerate elements, size, volume");
  inf->add_option("IN", args->in, "Mesh")->required();
  inf->add_option("--self-intersections-max-faces", args->self_intersection_max_faces,
                  "Count crossing face pairs only on meshes of at most this many faces (0: never)")
      ->default_val(kDefaultSelfIntersectionMaxFaces)
      ->check(app::non_negative_number());

  return {inf, [args] { return run_info(*args); }};
}

}  // namespace bmd::cli
