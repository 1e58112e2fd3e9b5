// The bilateral filter written out plainly (internal header, not installed):
// the definition that the fast step (filter/step.cpp) is tested against.
// Model units. Slow on purpose (the ball neighbourhood is O(n^2)); use
// bilateral_denoise or BilateralFilter for real work.
#pragma once

#include "core/filter/bilateral.h"
#include "core/mesh.h"

#include <vector>

namespace bmd::detail {

// The new position of every vertex (index = vertex index) after one step of
// `params` from the mesh's positions, every option included. Throws as
// BilateralFilter::step does for bad parameters.
std::vector<Vec3> reference_step(const Mesh& mesh, const BilateralParams& params);

// The normals that step uses: normal_rings, normal_weighting.
std::vector<Vec3> reference_normals(const Mesh& mesh, int rings, NormalWeighting weighting);

}  // namespace bmd::detail
