// A mesh's faces as plain arrays (internal): corner indices in halfedge order
// and corner positions, what the BVH and the exact tests read.
#pragma once

#include "core/mesh.h"

#include <array>
#include <vector>

namespace bmd::detail {

struct Triangle {
  Vec3 p[3];
};

std::vector<std::array<int, 3>> face_corners(const Mesh& mesh);
std::vector<Triangle> face_triangles(const Mesh& mesh, const std::vector<std::array<int, 3>>& corners);

}  // namespace bmd::detail
