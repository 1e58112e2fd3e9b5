#include "triangle_bvh.h"

#include "closest_point.h"
#include "core/errors.h"
#include "core/parallel.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace bmd::detail {
namespace {

void bounds(const RTCBoundsFunctionArguments* args) {
  const auto* tris = static_cast<const Triangle*>(args->geometryUserPtr);
  const FloatBox b = float_box(tris[args->primID]);
  RTCBounds* o = args->bounds_o;
  o->lower_x = b.lo[0], o->lower_y = b.lo[1], o->lower_z = b.lo[2];
  o->upper_x = b.hi[0], o->upper_y = b.hi[1], o->upper_z = b.hi[2];
}

struct Query {
  const Triangle* tris;
  const Vec3* normals;
  Vec3 p;
  double pad;
  TriangleBvh::Hit best;
  const int* skip = nullptr;  // faces not to consider
  int n_skip = 0;
};

// Embree's search radius: the best distance so far, widened by the float
// rounding of the query point (pad) and of the radius itself.
float search_radius(double d2, double pad) {
  if (!std::isfinite(d2)) return std::numeric_limits<float>::infinity();
  return round_up(std::sqrt(d2) + pad);
}

bool visit(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<Query*>(args->userPtr);
  const Triangle& t = q->tris[args->primID];
  // The distance to the triangle's plane is a lower bound: most candidates
  // end here without the full closest-point computation.
  const double h = OpenMesh::dot(q->normals[args->primID], q->p - t.p[0]);
  if (h * h > q->best.d2) return false;
  for (int k = 0; k < q->n_skip; ++k)
    if (q->skip[k] == static_cast<int>(args->primID)) return false;
  double d2 = point_triangle_distance2(q->p, t.p[0], t.p[1], t.p[2]);
  int f = static_cast<int>(args->primID);
  if (d2 < q->best.d2 || (d2 == q->best.d2 && f < q->best.face)) {
    q->best = {d2, f};
    args->query->radius = search_radius(d2, q->pad);
    return true;
  }
  return false;
}

}  // namespace

struct TriangleBvh::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

TriangleBvh::TriangleBvh(std::vector<Triangle> triangles, int threads)
    : tris_(std::move(triangles)), rt_(std::make_unique<Embree>()) {
  double extent = 0;
  for (const auto& t : tris_)
    for (const auto& p : t.p) extent = std::max({extent, std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  // A query point rounded to float moves by at most half an ulp per axis.
  unit_normals_.resize(tris_.size());
  for (std::size_t f = 0; f < tris_.size(); ++f) {
    const Triangle& t = tris_[f];
    Vec3 n = OpenMesh::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
    const double l = n.norm();
    // Rounding in the unit normal could make the plane bound exceed the true
    // distance by ~1e-16 relative; shrink it so it stays a lower bound.
    unit_normals_[f] = l > 0 && std::isfinite(l) ? n * ((1 - 1e-12) / l) : Vec3(0, 0, 0);
  }
  pad_ = 4 * static_cast<double>(std::numeric_limits<float>::epsilon()) * extent;

  rt_->device = rtcNewDevice(nullptr);
  if (!rt_->device) throw InvalidMesh("Embree could not start (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rt_->scene = rtcNewScene(rt_->device);
  // Medium quality: low builds faster but its looser leaves double the pairs
  // that rtcCollide reports (measured on the bench's 1.1M faces).
  rtcSetSceneBuildQuality(rt_->scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry g = rtcNewGeometry(rt_->device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(tris_.size()));
  rtcSetGeometryUserData(g, tris_.data());
  rtcSetGeometryBoundsFunction(g, bounds, tris_.data());
  rtcCommitGeometry(g);
  rtcAttachGeometry(rt_->scene, g);
  rtcReleaseGeometry(g);
  // Embree builds with TBB; the arena holds it to the caller's thread count.
  tbb::task_arena arena(resolve_threads(threads));
  arena.execute([&] { rtcCommitScene(rt_->scene); });
  if (rtcGetDeviceError(rt_->device) != RTC_ERROR_NONE) throw InvalidMesh("Embree could not build the BVH");
}

TriangleBvh::~TriangleBvh() = default;

TriangleBvh::Hit TriangleBvh::distance_to(const Vec3& p, int f) const {
  const Triangle& t = tris_[f];
  return {point_triangle_distance2(p, t.p[0], t.p[1], t.p[2]), f};
}

TriangleBvh::Hit TriangleBvh::nearest(const Vec3& p, Hit start) const { return nearest_excluding(p, start, nullptr, 0); }

TriangleBvh::Hit TriangleBvh::nearest_excluding(const Vec3& p, Hit start, const int* skip, int n_skip) const {
  if (tris_.empty()) return {};
  // The float query point is off by up to half an ulp of its own size too.
  const double pad = pad_ + 4 * static_cast<double>(std::numeric_limits<float>::epsilon()) *
                                std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  Query q{tris_.data(), unit_normals_.data(), p, pad, start, skip, n_skip};
  RTCPointQuery pq;
  pq.x = static_cast<float>(p[0]);
  pq.y = static_cast<float>(p[1]);
  pq.z = static_cast<float>(p[2]);
  pq.time = 0;
  pq.radius = search_radius(start.d2, pad);
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(rt_->scene, &pq, &ctx, visit, &q);
  return q.best;
}

}  // namespace bmd::detail
