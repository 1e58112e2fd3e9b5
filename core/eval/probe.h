// The noise probe: the paper's sigma_s estimate (estimate.h) re-run on the
// current mesh at the picked point and radius after every step. While noise is
// being removed it falls; when it stops falling the filter has done its work.
#pragma once

#include "../mesh.h"

namespace bmd {

// A picked point: a face and barycentric weights of its corners in halfedge
// order (or a vertex, face = -1), and the radius in model units.
struct ProbePoint {
  int face = -1;
  Vec3 barycentric{1.0 / 3, 1.0 / 3, 1.0 / 3};
  int vertex = -1;  // used when face < 0
  double radius = 0;
};

// Standard deviation of the offsets from the tangent plane within the radius,
// in model units (estimate_parameters(...).sigma_s). NaN when no vertex lies
// within the radius. Throws InvalidArgument for an index out of range or a
// radius that is not positive.
double probe_sigma(const Mesh& mesh, const ProbePoint& point);
double probe_sigma(const Mesh& mesh, int face, const Vec3& barycentric, double radius);

}  // namespace bmd
