// The point of a mesh's surface nearest to a given point, as a face and
// barycentric weights: what a pick on the surface is, so that a point written
// down in one place (the viewer, a script) names the same pick in another.
// Model units.
//
// A linear scan over every face: O(faces) for one query, a few milliseconds
// for a million faces, which suits one pick from the command line. Many
// queries want a bounding-volume hierarchy instead.
#pragma once

#include "mesh.h"

#include <limits>

namespace bmd {

struct SurfacePoint {
  int face = -1;                 // -1: the mesh has no face
  Vec3 barycentric{0, 0, 0};     // weights of the face's corners in halfedge order (fv_range), sum 1
  Vec3 point{0, 0, 0};           // the nearest surface point
  double distance = std::numeric_limits<double>::infinity();  // from the query to `point`
};

// The nearest point of triangle (a, b, c) to p, as weights of a, b, c. A
// degenerate triangle (collinear or coincident corners) gives the nearest
// point of its edges.
Vec3 closest_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Over every face; on a tie the face of lowest index. Throws InvalidArgument
// for a query that is not finite, or so far that its squared distance to
// every face overflows.
SurfacePoint closest_surface_point(const Mesh& mesh, const Vec3& query);

}  // namespace bmd
