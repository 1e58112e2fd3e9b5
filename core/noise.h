// Synthetic noise for experiments and tests.
#pragma once

#include "mesh.h"

#include <cstdint>

namespace bmd {

enum class NoiseDirection { Normal, Random };
enum class NoiseScale { MeanEdge, BBoxDiagonal };

struct NoiseParams {
  double sigma = 0.2;  // standard deviation, as a multiple of `scale`
  NoiseScale scale = NoiseScale::MeanEdge;
  NoiseDirection direction = NoiseDirection::Normal;  // along the area-weighted normal, or uniform on the sphere
  double impulsive_fraction = 0;  // 0: every vertex; (0,1]: only that fraction, chosen at random
  std::uint64_t seed = 1;
};

struct NoiseStats {
  std::size_t vertices_displaced = 0;
  double sigma_model = 0;  // sigma in model units
};

// Same seed and mesh give the same result on every platform (own generator
// and Gaussian transform, no std:: distributions). Unreferenced vertices stay.
NoiseStats add_noise(Mesh& mesh, const NoiseParams& params);

}  // namespace bmd
