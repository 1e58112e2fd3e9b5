#include "triangle_bvh.h"

#include "closest_point.h"
#include "core/errors.h"
#include "core/parallel.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <mutex>
#include <string>

namespace bmd::detail {
namespace {

// The float nearest to x on the side away from the box's inside.
float down(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float up(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

void bounds(const RTCBoundsFunctionArguments* args) {
  const auto* tris = static_cast<const Triangle*>(args->geometryUserPtr);
  const Triangle& t = tris[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = down(std::min({t.p[0][0], t.p[1][0], t.p[2][0]}));
  b->lower_y = down(std::min({t.p[0][1], t.p[1][1], t.p[2][1]}));
  b->lower_z = down(std::min({t.p[0][2], t.p[1][2], t.p[2][2]}));
  b->upper_x = up(std::max({t.p[0][0], t.p[1][0], t.p[2][0]}));
  b->upper_y = up(std::max({t.p[0][1], t.p[1][1], t.p[2][1]}));
  b->upper_z = up(std::max({t.p[0][2], t.p[1][2], t.p[2][2]}));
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
  return up(std::sqrt(d2) + pad);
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

// Embree reports each overlapping pair of one scene twice, as (f, g) and
// (g, f); only f < g is decided. The other order is tallied (count and an
// xor of hashed pairs) to check that assumption: if the two tallies differ,
// every report is decided instead.
struct Pairs {
  TriangleBvh::KeepFn keep;
  const void* context;
  bool both_orders = false;  // decide (g, f) reports too
  std::mutex mutex;
  std::vector<std::pair<int, int>> out;
  std::atomic<std::uint64_t> lo_count{0}, hi_count{0}, lo_hash{0}, hi_hash{0};
};

std::uint64_t mix(int a, int b) {
  // splitmix64's finaliser over the packed pair.
  std::uint64_t x = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

void collided(void* user, RTCCollision* c, unsigned int n) {
  auto* pairs = static_cast<Pairs*>(user);
  std::pair<int, int> found[16];
  int n_found = 0;
  std::uint64_t lo = 0, hi = 0, lo_h = 0, hi_h = 0;
  auto flush = [&] {
    std::lock_guard<std::mutex> lock(pairs->mutex);
    pairs->out.insert(pairs->out.end(), found, found + n_found);
    n_found = 0;
  };
  for (unsigned int i = 0; i < n; ++i) {
    int a = static_cast<int>(c[i].primID0), b = static_cast<int>(c[i].primID1);
    if (a == b) continue;
    if (a > b) {
      std::swap(a, b);
      ++hi, hi_h ^= mix(a, b);
      if (!pairs->both_orders) continue;
    } else {
      ++lo, lo_h ^= mix(a, b);
    }
    if (pairs->keep(pairs->context, a, b)) {
      found[n_found++] = {a, b};
      if (n_found == 16) flush();
    }
  }
  if (n_found) flush();
  pairs->lo_count.fetch_add(lo, std::memory_order_relaxed);
  pairs->hi_count.fetch_add(hi, std::memory_order_relaxed);
  pairs->lo_hash.fetch_xor(lo_h, std::memory_order_relaxed);
  pairs->hi_hash.fetch_xor(hi_h, std::memory_order_relaxed);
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

std::vector<std::pair<int, int>> TriangleBvh::overlapping_pairs(int threads, KeepFn keep, const void* context) const {
  tbb::task_arena arena(resolve_threads(threads));
  for (bool both : {false, true}) {
    Pairs pairs;
    pairs.keep = keep;
    pairs.context = context;
    pairs.both_orders = both;
    arena.execute([&] { rtcCollide(rt_->scene, rt_->scene, collided, &pairs); });
    if (!both && (pairs.lo_count != pairs.hi_count || pairs.lo_hash != pairs.hi_hash)) continue;
    // Batches arrive in any order (and with both_orders a pair comes twice).
    std::sort(pairs.out.begin(), pairs.out.end());
    pairs.out.erase(std::unique(pairs.out.begin(), pairs.out.end()), pairs.out.end());
    return std::move(pairs.out);
  }
  return {};
}

}  // namespace bmd::detail
