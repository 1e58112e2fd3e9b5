// `bmd noise`: seeded synthetic noise.
#include "common.h"

#include "core/noise.h"

#include <cstdint>
#include <iostream>
#include <optional>

namespace bmd::cli {
namespace {

struct NoiseArgs {
  std::string in, out, direction = "normal";
  std::optional<double> sigma_edges, sigma_diagonal;
  double impulsive = 0;
  std::uint64_t seed = 1;
  bool overwrite = false, ascii = false;
};

int run_noise(const NoiseArgs& a) {
  check_output(a.out, a.overwrite);
  FileAttributes attrs;
  Mesh mesh = load(a.in, nullptr, &attrs);
  NoiseParams p;
  if (a.sigma_diagonal) {
    p.sigma = *a.sigma_diagonal;
    p.scale = NoiseScale::BBoxDiagonal;
  } else {
    p.sigma = *a.sigma_edges;
  }
  p.direction = a.direction == "random" ? NoiseDirection::Random : NoiseDirection::Normal;
  p.impulsive_fraction = a.impulsive;
  p.seed = a.seed;
  auto s = add_noise(mesh, p);
  std::cout << "noise: sigma=" << fmt(s.sigma_model) << " (model units), " << s.vertices_displaced
            << " vertices displaced, seed " << a.seed << "\n";
  SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? Encoding::Ascii : Encoding::Binary;
  so.comment = made_by("noise", a.in);
  so.comment.push_back("noise: sigma=" + fmt(s.sigma_model) + " (model units; " +
                       (a.sigma_diagonal ? fmt(*a.sigma_diagonal) + " bounding-box diagonals"
                                         : fmt(*a.sigma_edges) + " mean edges") +
                       "), direction " + a.direction + ", seed " + std::to_string(a.seed) +
                       (a.impulsive > 0 ? ", impulsive fraction " + fmt(a.impulsive) : ""));
  so.attributes = &attrs;
  save(mesh, a.out, so);
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

Subcommand add_noise(CLI::App& app) {
  auto args = std::make_shared<NoiseArgs>();
  NoiseArgs& n = *args;
  auto* noi = app.add_subcommand("noise", "Add seeded synthetic noise");
  noi->add_option("IN", n.in, "Input mesh")->required();
  noi->add_option("-o,--output", n.out, "Output mesh")->required();
  auto* se = noi->add_option("--sigma-edges", n.sigma_edges, "Noise sigma in mean edge lengths")->check(non_negative_number());
  auto* sd = noi->add_option("--sigma-diagonal", n.sigma_diagonal, "Noise sigma as a fraction of the bounding-box diagonal")
                 ->check(non_negative_number());
  se->excludes(sd);
  noi->add_option("--direction", n.direction, "normal (default) or random")->check(CLI::IsMember({"normal", "random"}));
  noi->add_option("--impulsive", n.impulsive, "Displace only this fraction of the vertices (0..1)")->check(CLI::Range(0.0, 1.0));
  noi->add_option("--seed", n.seed, "Random seed (default 1)");
  noi->add_flag("--ascii", n.ascii, "Write PLY or STL as text (default binary)");
  noi->add_flag("--overwrite", n.overwrite, "Replace the output file if it exists");
  noi->callback([&n] {
    if (!n.sigma_edges && !n.sigma_diagonal) throw CLI::RequiredError("--sigma-edges or --sigma-diagonal");
  });

  return {noi, [args] { return run_noise(*args); }};
}

}  // namespace bmd::cli
