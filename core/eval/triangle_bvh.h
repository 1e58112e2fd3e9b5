// Embree's BVH over a set of triangles held in double precision (internal).
// Embree sees only float boxes rounded outwards, so pruning never loses the
// true answer; every distance and every decision is made in double.
#pragma once

#include "triangles.h"

#include <limits>
#include <memory>
#include <vector>

namespace bmd::detail {

class TriangleBvh {
 public:
  // Builds on at most `threads` threads (0 = all); the structure may depend
  // on the count, the answers do not.
  TriangleBvh(std::vector<Triangle> triangles, int threads);
  ~TriangleBvh();
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;

  struct Hit {
    double d2 = std::numeric_limits<double>::infinity();  // squared distance, model units^2
    int face = -1;
  };
  // The nearest triangle to p (the smallest index among equally near ones).
  // `start`, if known, is a triangle and its exact squared distance: an upper
  // bound that lets the search prune from the first node. Thread-safe.
  Hit nearest(const Vec3& p, Hit start) const;
  Hit nearest(const Vec3& p) const { return nearest(p, Hit{}); }
  // The exact squared distance from p to triangle f, for a `start`.
  Hit distance_to(const Vec3& p, int f) const;
  // As nearest, ignoring the faces in [skip, skip + n_skip) (a vertex's ring:
  // the clearance behind the Evaluator's fast path).
  Hit nearest_excluding(const Vec3& p, Hit start, const int* skip, int n_skip) const;

  const std::vector<Triangle>& triangles() const { return tris_; }
  // Face f's unit normal, shortened by 1e-12 so that |n . (p - corner)| is a
  // lower bound of p's distance to the face; zero for degenerate faces.
  const Vec3& unit_normal(int f) const { return unit_normals_[f]; }

 private:
  struct Embree;
  std::vector<Triangle> tris_;
  std::vector<Vec3> unit_normals_;  // zero for degenerate triangles
  double pad_ = 0;  // absolute slack for the float query point and radius
  std::unique_ptr<Embree> rt_;
};

}  // namespace bmd::detail
