// The paper's user-assisted parameter selection: the user picks a point on a
// region that should be smooth and a radius; sigma_c = radius, rho = 2 sigma_c,
// sigma_s = standard deviation of the offsets of the vertices within the radius
// from the tangent plane at the point.
#pragma once

#include "bilateral.h"
#include "../mesh.h"

#include <cstddef>
#include <vector>

namespace bmd {

struct EstimatedParams {
  double sigma_c = 0, sigma_s = 0, rho = 0;  // model units
  std::size_t neighbours = 0;                // vertices within the radius (a centre vertex included)
  Vec3 centre{0, 0, 0};
  Vec3 normal{0, 0, 0};  // tangent-plane normal used for the offsets
  int nearest_vertex = -1;
  std::vector<int> vertices;  // indices of the vertices within the radius
  // The smallest radius (model units) that finds two vertices, the fewest with
  // a spread of offsets: any radius above it does. For a vertex centre, the
  // distance to its nearest neighbour. Infinite if no second vertex is reachable.
  double radius_for_two = 0;

  // The estimate as filter parameters: `base` with sigma_c, sigma_s and rho
  // taken from it (the one place these are copied over).
  BilateralParams to_params(BilateralParams base = {}) const {
    base.sigma_c = sigma_c;
    base.sigma_s = sigma_s;
    base.rho = rho;
    return base;
  }
};

// Centred on vertex `v` (0-based, file order), tangent plane from its
// area-weighted normal. radius in model units, > 0. The vertices are those
// reached over mesh edges from the centre while within the radius (so the far
// side of a thin part does not count); the centre vertex is one of them (offset
// 0), so a face point on a vertex gives the same result as the vertex.
EstimatedParams estimate_parameters(const Mesh& mesh, int vertex, double radius);

// Centred on a point of face `face` given by barycentric weights (b0, b1, b2)
// of its corners in halfedge order; normal = barycentric blend of the corners'
// area-weighted normals. Growth starts from the face's corners.
EstimatedParams estimate_parameters(const Mesh& mesh, int face, const Vec3& barycentric,
                                    double radius);

}  // namespace bmd
