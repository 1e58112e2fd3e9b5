// Error of a mesh against a clean reference, built once and asked after every
// filter step (the CLI's --reference, the viewer's reference panel).
//
//   bmd::Evaluator eval(clean);                 // the reference's BVH, once
//   auto m = eval.evaluate(current);            // after every step
//   auto err = eval.face_normal_error_deg(current);  // per-face overlay
//
// Closest-point queries run on Embree's BVH (Debian libembree-dev); the
// distances themselves are computed in double precision. Results are the same
// for any thread count.
#pragma once

#include "../mesh.h"

#include <memory>
#include <string>
#include <vector>

namespace bmd {

enum class SurfaceDistance {
  Auto,    // only when the connectivity differs (then the vertex metrics cannot be had)
  Always,  // also with the same connectivity (costs a BVH over `current` per call)
  Never,
};

struct EvalOptions {
  SurfaceDistance surface_distance = SurfaceDistance::Auto;
  int threads = 0;  // 0 = all hardware threads; the result is the same for any count
};

// Every value is NaN when it was not computed (see the comments for when).
struct ReferenceMetrics {
  bool same_connectivity = false;  // same vertex and face counts and the same faces
  // Same connectivity only (as `bmd metrics` defines them):
  double theta_deg = 0;             // mean angle between corresponding face normals, degrees
  double ev = 0;                    // area-weighted RMS distance of current vertices to the reference surface, model units
  double mean_vertex_distance = 0;  // mean |p_i - c_i| over referenced vertices, model units
  double max_vertex_distance = 0;   // max  |p_i - c_i|, model units
  double volume_ratio = 0;          // V(current) / V(reference)
  // Faces of zero area in `current` whose reference face has an area: each
  // counts 90 degrees in theta_deg (a collapse never scores as perfect); when
  // every face collapsed, ev is NaN.
  std::size_t degenerate_faces = 0;
  // Two-sided surface distance sampled at the vertices of both meshes (each
  // mesh's referenced vertices against the other's surface), as fractions of
  // the reference's bounding-box diagonal: mean = average of the two one-sided
  // means, hausdorff = the larger one-sided maximum. Computed when the
  // connectivity differs, or always with SurfaceDistance::Always.
  double surface_mean = 0;
  double hausdorff = 0;
};

// Throws InvalidMesh naming the first difference (vertex or face counts, or a
// face with other vertices) when `result` and `reference` do not have the same
// connectivity: the strict check `bmd metrics` makes before comparing.
void require_same_connectivity(const Mesh& result, const Mesh& reference);

class Evaluator {
 public:
  // Builds the BVH over the reference's faces. Throws InvalidMesh for a
  // reference without faces.
  explicit Evaluator(const Mesh& reference, int threads = 0);
  ~Evaluator();
  Evaluator(Evaluator&&) noexcept;
  Evaluator& operator=(Evaluator&&) noexcept;

  const Mesh& reference() const;
  double reference_bbox_diagonal() const;  // model units

  // Same vertex and face counts and the same vertex indices in every face.
  bool same_connectivity(const Mesh& current) const;

  // A sentence when the bounding-box diagonals differ by more than 10x (likely
  // different units), else empty.
  std::string units_warning(const Mesh& current) const;

  ReferenceMetrics evaluate(const Mesh& current, const EvalOptions& options = {}) const;

  // Per face of `current`, the angle in degrees between its normal and the
  // corresponding reference face's (same connectivity), or the normal of the
  // reference face nearest to its centroid (otherwise). NaN for faces of zero
  // area on either side.
  std::vector<float> face_normal_error_deg(const Mesh& current, int threads = 0) const;

  // Distance in model units from each point to the reference surface (exact,
  // double precision): the query behind Ev and the surface distances.
  std::vector<double> distances_to_reference(const std::vector<Vec3>& points, int threads = 0) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bmd
