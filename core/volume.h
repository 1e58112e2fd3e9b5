// Signed volume and volume preservation.
#pragma once

#include "mesh.h"

namespace bmd {

struct VolumeInfo {
  double volume = 0;             // signed, model units^3 (positive for outward normals)
  std::size_t loops_closed = 0;  // boundary loops closed virtually by a fan to their centroid
};

// Divergence theorem over the faces; each boundary loop of an open mesh is
// closed by a virtual fan to the loop's vertex centroid (mesh not modified).
VolumeInfo signed_volume(const Mesh& mesh);

// Centroid of the referenced vertices (unreferenced ones never move, never count).
Vec3 vertex_centroid(const Mesh& mesh);

// Scales the referenced vertices about their centroid by `factor`.
void scale_about_centroid(Mesh& mesh, double factor);

// Scales so the signed volume becomes `target_volume`: factor (V0/V)^(1/3).
// Returns the factor applied (1 when either volume is ~0 or signs differ).
double restore_volume(Mesh& mesh, double target_volume);

}  // namespace bmd
