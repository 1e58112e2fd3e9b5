// `bmd denoise --auto` (denoise_auto.h).
#include "denoise_auto.h"

#include "common.h"

#include "core/errors.h"
#include "core/eval/auto_choose.h"

#include "shell_quote.h"

#include <algorithm>
#include <iostream>
#include <limits>

namespace bmd::cli {

AutoChoice choose_automatically(const std::string& in, const std::string& out, int threads, std::size_t sample,
                                int confirm, int around) {
  const Mesh mesh = load(in);
  require_surface(mesh, in);
  Progress prog("auto: settings");
  AutoParams p;
  p.threads = threads;
  p.search_vertices = sample > 0 ? sample : std::numeric_limits<std::size_t>::max();
  p.confirm = confirm;
  if (around >= int(mesh.n_vertices()))
    throw InvalidArgument(in + ": --auto-around " + std::to_string(around) + " is not a vertex (the mesh has " +
                          std::to_string(mesh.n_vertices()) + ")");
  p.around = around;
  AutoResult r;
  try {
    r = auto_choose(mesh, p, std::ref(prog));
  } catch (const InvalidArgument& e) {  // the vertex's place in the mesh: name the file
    if (around < 0) throw;
    throw InvalidArgument(in + ": --auto-around " + std::to_string(around) + ": " + e.what());
  }
  prog.done();
  std::cout << noise_level_line(r.noise) << "\n";
  if (around >= 0 && !r.sample_vertices)
    std::cout << "auto: the mesh has no more than " << p.around_vertices
              << " vertices, so the region around vertex " << around << " is the whole mesh\n";
  if (r.sample_vertices) {
    std::cout << "auto: the grid ran on a sample of " << r.sample_vertices << " vertices "
              << (r.around >= 0 ? "around vertex " + std::to_string(r.around) : std::string("in patches")) << " (scored; "
              << r.sample_margin << " more around them, not scored)";
    const auto confirmed = std::count_if(r.ranked.begin(), r.ranked.end(), [](const AutoCandidate& c) { return !c.on_sample; });
    if (confirmed > 0) std::cout << "; the best " << confirmed << " again on the whole mesh, which ranks them";
    std::cout << "\n";
  }
  std::cout << "auto: " << r.ranked.size() << " settings, each at the reference-free estimate's minimum, ranked by "
            << "the recorrupted score of the face normals "
            << (r.ranking == NoiseModel::WithImpulses
                    ? "with the impulses repaired in its comparison copy (the noise is heavy-tailed: its RMS is above "
                      "1.1 times the robust level)"
                    : "(the noise looks Gaussian)")
            << ":\n";
  // Which way the score's added noise goes, and why (auto_choose.h, kIsotropicRatio).
  std::cout << "auto: tangential noise level " << fmt(r.tangential) << " ("
            << fmt(r.tangential / r.noise.mean_edge, 4) << " mean edges): the score adds its noise "
            << (r.isotropic ? "in every direction (the vertices are jittered within the surface about as much as across it)"
                            : "along the normals")
            << "\n";
  for (std::size_t i = 0; i < r.ranked.size(); ++i) {
    const AutoCandidate& c = r.ranked[i];
    std::cout << "  " << (i + 1) << ". " << c.label << ", " << c.iterations << " iterations: ";
    std::cout << "score " << fmt(c.score, 4);
    std::cout << ", estimate " << fmt(c.estimate) << (c.on_sample ? " (on the sample)" : "") << "\n";
  }
  for (const auto& f : r.failed) std::cout << "  left out: " << f << "\n";
  const AutoCandidate& best = r.ranked.front();
  std::cout << "auto: the same mesh as: bmd denoise " << app::shell_quote(in) << " -o " << app::shell_quote(out)
            << command_options(best.settings, best.settings.name() != "bilateral") << " --iterations "
            << best.iterations << "\n";
  return {best.settings, best.iterations};
}

}  // namespace bmd::cli
