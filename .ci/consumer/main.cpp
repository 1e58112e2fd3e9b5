// Loads a mesh, runs three filter steps through the installed public API and
// checks that the vertices moved and stayed finite. Exit 0 on success. The
// other includes check that every module's installed headers find each other.
#include <bmd/errors.h>
#include <bmd/eval/auto_choose.h>
#include <bmd/eval/evaluate.h>
#include <bmd/eval/stop_rule.h>
#include <bmd/filter/bilateral.h>
#include <bmd/filter/estimate.h>
#include <bmd/io/io.h>
#include <bmd/mesh.h>
#include <bmd/methods/methods.h>
#include <bmd/region/region.h>
#include <bmd/smoothing/smoothing.h>
#include <bmd/tile/tile.h>

#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer MESH\n");
    return 2;
  }
  try {
    bmd::Mesh mesh = bmd::load_mesh(argv[1]);
    const std::vector<bmd::Vec3> before = bmd::positions(mesh);
    const double edge = bmd::mean_edge_length(mesh);
    bmd::BilateralParams p;
    p.sigma_c = edge;
    p.sigma_s = 0.35 * edge;
    bmd::bilateral_denoise(mesh, p, 3);
    const std::vector<bmd::Vec3> after = bmd::positions(mesh);
    double moved = 0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(after[i][k])) {
          std::fprintf(stderr, "consumer: vertex %zu is not finite\n", i);
          return 1;
        }
      }
      moved = std::max(moved, double((after[i] - before[i]).norm()));
    }
    std::printf("consumer: %zu vertices, largest move %.3g mean edges\n", after.size(), moved / edge);
    if (!(moved > 1e-3 * edge)) {
      std::fprintf(stderr, "consumer: the filter moved nothing\n");
      return 1;
    }
  } catch (const bmd::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
