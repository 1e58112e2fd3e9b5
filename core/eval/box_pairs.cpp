#include "box_pairs.h"

#include "core/errors.h"
#include "core/parallel.h"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

namespace bmd::detail {
namespace {

struct Boxes {
  const FloatBox* box;
};

// One float step outwards on every side, so that boxes which only touch
// overlap with room to spare whatever Embree's comparisons are.
void bounds(const RTCBoundsFunctionArguments* args) {
  const FloatBox& b = static_cast<const Boxes*>(args->geometryUserPtr)->box[args->primID];
  constexpr float inf = std::numeric_limits<float>::infinity();
  RTCBounds* o = args->bounds_o;
  o->lower_x = std::nextafter(b.lo[0], -inf), o->upper_x = std::nextafter(b.hi[0], inf);
  o->lower_y = std::nextafter(b.lo[1], -inf), o->upper_y = std::nextafter(b.hi[1], inf);
  o->lower_z = std::nextafter(b.lo[2], -inf), o->upper_z = std::nextafter(b.hi[2], inf);
}

// Embree reports each overlapping pair of one scene twice, as (i, j) and
// (j, i). Both orders are tallied per thread (count and an xor of hashed
// pairs) and i < j is kept; only when the tallies disagree is the query run
// again keeping both orders, for their union. (Keeping both every time held
// twice the pairs, 170 MB and more at 8.9M vertices, at the count's peak.)
struct Found {
  std::vector<std::pair<int, int>> lo, hi;  // reported as i < j, and as i > j (stored swapped)
  std::uint64_t lo_hash = 0, hi_hash = 0;
  std::size_t n_hi = 0;  // i > j reports, kept or not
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

// Per thread, not shared: Embree calls back once per pair of leaves, a few
// reports at a time, and shared counters would bounce between the cores.
using PerThread = tbb::enumerable_thread_specific<Found>;

// One collision query's reports, per thread, and whether it keeps the i > j
// ones too (the second run).
struct Collide {
  PerThread found;
  bool keep_hi = false;
};

void collided(void* user, RTCCollision* c, unsigned int n) {
  auto* run = static_cast<Collide*>(user);
  Found& f = run->found.local();
  for (unsigned int i = 0; i < n; ++i) {
    const int a = static_cast<int>(c[i].primID0), b = static_cast<int>(c[i].primID1);
    if (a < b) {
      f.lo.emplace_back(a, b);
      f.lo_hash ^= mix(a, b);
    } else if (b < a) {
      if (run->keep_hi) f.hi.emplace_back(b, a);
      ++f.n_hi;
      f.hi_hash ^= mix(b, a);
    }
  }
}

struct Scene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Scene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace

std::vector<std::pair<int, int>> overlapping_box_pairs(const std::vector<FloatBox>& boxes, int threads) {
  if (boxes.size() < 2) return {};
  Scene rt;
  rt.device = rtcNewDevice(nullptr);
  if (!rt.device) throw InvalidMesh("Embree could not start (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rt.scene = rtcNewScene(rt.device);
  rtcSetSceneBuildQuality(rt.scene, RTC_BUILD_QUALITY_MEDIUM);
  Boxes user{boxes.data()};
  RTCGeometry g = rtcNewGeometry(rt.device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(boxes.size()));
  rtcSetGeometryUserData(g, &user);
  rtcSetGeometryBoundsFunction(g, bounds, &user);
  rtcCommitGeometry(g);
  rtcAttachGeometry(rt.scene, g);
  rtcReleaseGeometry(g);
  // Embree builds and collides with TBB; the arena holds it to our count.
  tbb::task_arena arena(resolve_threads(threads));
  auto run = std::make_unique<Collide>();
  arena.execute([&] {
    rtcCommitScene(rt.scene);
    rtcCollide(rt.scene, rt.scene, collided, run.get());
  });
  if (rtcGetDeviceError(rt.device) != RTC_ERROR_NONE) throw InvalidMesh("Embree could not search the boxes");
  const auto tally = [](const PerThread& found) {
    std::size_t n_lo = 0, n_hi = 0;
    std::uint64_t lo_hash = 0, hi_hash = 0;
    for (const Found& f : found) n_lo += f.lo.size(), n_hi += f.n_hi, lo_hash ^= f.lo_hash, hi_hash ^= f.hi_hash;
    return n_lo == n_hi && lo_hash == hi_hash;
  };
  const bool symmetric = tally(run->found);
  if (!symmetric) {
    run = std::make_unique<Collide>();
    run->keep_hi = true;
    arena.execute([&] { rtcCollide(rt.scene, rt.scene, collided, run.get()); });
    if (rtcGetDeviceError(rt.device) != RTC_ERROR_NONE) throw InvalidMesh("Embree could not search the boxes");
  }
  const PerThread& found = run->found;
  std::size_t n_lo = 0, n_hi = 0;
  for (const Found& f : found) n_lo += f.lo.size(), n_hi += f.hi.size();
  std::vector<std::pair<int, int>> out;
  out.reserve(n_lo + n_hi);
  for (const Found& f : found) {
    out.insert(out.end(), f.lo.begin(), f.lo.end());
    out.insert(out.end(), f.hi.begin(), f.hi.end());  // empty unless the second run kept them
  }
  if (!symmetric) {
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  return out;
}

}  // namespace bmd::detail
