// Test helper for the GUI tests: the library's answer for a pick, to compare
// with what the viewer dumped.
//   bmd-viewer-estimate MESH FACE B0 B1 B2 RADIUS   (surface point)
//   bmd-viewer-estimate MESH --vertex V RADIUS      (vertex centre)
// prints sigma_c=, sigma_s=, rho=, neighbours=, nearest_vertex= lines.
#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  try {
    bmd::EstimatedParams e;
    if (argc == 5 && std::string(argv[2]) == "--vertex") {
      bmd::Mesh m = bmd::load_mesh(argv[1]);
      e = bmd::estimate_parameters(m, std::atoi(argv[3]), std::strtod(argv[4], nullptr));
    } else if (argc == 7) {
      bmd::Mesh m = bmd::load_mesh(argv[1]);
      bmd::Vec3 b(std::strtod(argv[3], nullptr), std::strtod(argv[4], nullptr), std::strtod(argv[5], nullptr));
      e = bmd::estimate_parameters(m, std::atoi(argv[2]), b, std::strtod(argv[6], nullptr));
    } else {
      std::fprintf(stderr, "usage: %s MESH FACE B0 B1 B2 RADIUS | MESH --vertex V RADIUS\n", argv[0]);
      return 2;
    }
    std::printf("sigma_c=%.17g\nsigma_s=%.17g\nrho=%.17g\nneighbours=%zu\nnearest_vertex=%d\n", e.sigma_c, e.sigma_s,
                e.rho, e.neighbours, e.nearest_vertex);
    return 0;
  } catch (const bmd::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
