#include "core/eval/probe.h"

#include "core/errors.h"
#include "core/filter/estimate.h"

#include <limits>

namespace bmd {

double probe_sigma(const Mesh& mesh, const ProbePoint& point) {
  try {
    EstimatedParams e = point.face >= 0 ? estimate_parameters(mesh, point.face, point.barycentric, point.radius)
                                        : estimate_parameters(mesh, point.vertex, point.radius);
    return e.neighbours > 0 ? e.sigma_s : std::numeric_limits<double>::quiet_NaN();
  } catch (const InvalidMesh&) {
    // The point's normal is undefined on this mesh (its faces collapsed): no
    // reading, not a failure of the run.
    return std::numeric_limits<double>::quiet_NaN();
  }
}

double probe_sigma(const Mesh& mesh, int face, const Vec3& barycentric, double radius) {
  ProbePoint p;
  p.face = face;
  p.barycentric = barycentric;
  p.radius = radius;
  return probe_sigma(mesh, p);
}

}  // namespace bmd
