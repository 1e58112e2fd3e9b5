#include "picking.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace bmd::viewer {

bool intersect_triangle(const Ray& ray, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                        double& t, double& u, double& v) {
  glm::dvec3 e1 = b - a, e2 = c - a;
  glm::dvec3 p = glm::cross(ray.dir, e2);
  double det = glm::dot(e1, p);
  // Relative threshold: model units vary by orders of magnitude between meshes.
  double scale = glm::dot(e1, e1) + glm::dot(e2, e2);
  if (std::abs(det) <= 1e-14 * scale) return false;
  double inv = 1.0 / det;
  glm::dvec3 s = ray.origin - a;
  u = glm::dot(s, p) * inv;
  if (u < 0 || u > 1) return false;
  glm::dvec3 q = glm::cross(s, e1);
  v = glm::dot(ray.dir, q) * inv;
  if (v < 0 || u + v > 1) return false;
  t = glm::dot(e2, q) * inv;
  return t > 0;
}

namespace {

struct Corners {
  glm::dvec3 a, b, c;
};

Corners corners(const Mesh& mesh, std::span<const std::uint32_t> triangles, std::size_t f) {
  auto at = [&](std::size_t k) { return to_glm(mesh.point(Mesh::VertexHandle(int(triangles[3 * f + k])))); };
  return {at(0), at(1), at(2)};
}

// The exact test of face f: its hit, if the ray crosses it in front of the origin.
std::optional<Hit> exact_hit(const Mesh& mesh, std::span<const std::uint32_t> triangles, const Ray& ray,
                             std::size_t f) {
  const Corners k = corners(mesh, triangles, f);
  double t, u, v;
  if (!intersect_triangle(ray, k.a, k.b, k.c, t, u, v)) return std::nullopt;
  Hit h;
  h.t = t;
  h.face = int(f);
  h.bary = {1 - u - v, u, v};
  h.point = k.a * h.bary.x + k.b * h.bary.y + k.c * h.bary.z;
  return h;
}

// The brute force's order: nearer, or as near with a smaller face index.
bool better(const Hit& h, const Hit& best) { return h.t < best.t || (h.t == best.t && h.face < best.face); }

// What a ray's filter callback works with: the exact best hit so far, and
// Embree's own nearest hit for the rare ray that only the float test sees
// (through a shared edge, where double and float round differently).
struct Query {
  const Mesh* mesh;
  std::span<const std::uint32_t> triangles;
  Ray ray;
  Hit best;
  Hit float_best;
};

// Embree passes the context to the filter; the query rides behind it.
struct QueryContext {
  RTCIntersectContext context;
  Query* query;
};

// Called for every triangle Embree's float test hits. Each is confirmed in
// double and then rejected, so that traversal goes on along the whole ray:
// a float t that rounds past a nearer double t can never prune the right
// face. A ray crosses the surface a few times, so this costs little.
void confirm_in_double(const RTCFilterFunctionNArguments* args) {
  Query& q = *reinterpret_cast<const QueryContext*>(args->context)->query;
  const unsigned f = RTCHitN_primID(args->hit, args->N, 0);
  if (auto h = exact_hit(*q.mesh, q.triangles, q.ray, f)) {
    if (better(*h, q.best)) q.best = *h;
  } else {
    const double t = RTCRayN_tfar(args->ray, args->N, 0);
    if (t < q.float_best.t) {
      // Embree's barycentrics, clamped into the triangle; the point from the
      // double corners.
      double u = std::clamp(double(RTCHitN_u(args->hit, args->N, 0)), 0.0, 1.0);
      double v = std::clamp(double(RTCHitN_v(args->hit, args->N, 0)), 0.0, 1.0 - u);
      const Corners k = corners(*q.mesh, q.triangles, f);
      q.float_best.face = int(f);
      q.float_best.bary = {1 - u - v, u, v};
      q.float_best.point = k.a * (1 - u - v) + k.b * u + k.c * v;
      q.float_best.t = t;
    }
  }
  args->valid[0] = 0;
}

}  // namespace

std::optional<Hit> pick_brute_force(const Mesh& mesh, std::span<const std::uint32_t> triangles, const Ray& ray) {
  Hit best;
  best.t = std::numeric_limits<double>::infinity();
  const std::size_t n = triangles.size() / 3;
  for (std::size_t f = 0; f < n; ++f)
    if (auto h = exact_hit(mesh, triangles, ray, f); h && better(*h, best)) best = *h;
  if (best.face < 0) return std::nullopt;
  return best;
}

struct PickScene::Embree {
  // Embree's allocations for this device, counted by its memory monitor.
  std::atomic<long long> bytes{0};
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;  // attached to `scene`; the scene holds the reference
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

PickScene::PickScene() : rt_(std::make_unique<Embree>()) {}

PickScene::~PickScene() { wait(); }

void PickScene::wait() {
  if (!work_.valid()) return;
  last_ms_ = work_.get();
  last_positions_only_ = pending_positions_only_;
  if (rt_->device && rtcGetDeviceError(rt_->device) != RTC_ERROR_NONE) {
    // Out of memory, most likely: picking falls back to the brute force.
    std::fprintf(stderr, "bmd-studio: Embree could not build the picking BVH; picking tests every triangle\n");
    built_ = false;
  }
}

bool PickScene::release_if_idle() {
  if (!built_ && !rt_->scene) return true;
  if (work_.valid() && work_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  wait();
  if (rt_->scene) rtcReleaseScene(rt_->scene);
  rt_->scene = nullptr;
  rt_->geometry = nullptr;
  shared_triangles_.reset();
  built_ = false;
  key_ = {};
  return true;
}

std::size_t PickScene::bytes() const { return std::size_t(std::max(0LL, rt_->bytes.load())); }

bool PickScene::ready(const PickKey& key) {
  if (!built_ || !(key == key_)) return false;
  if (work_.valid() && work_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  wait();
  return built_;
}

void PickScene::update(const Mesh& mesh, std::span<const std::uint32_t> triangles, const PickKey& key) {
  if (built_ && key == key_) return;  // there, or on its way
  build(mesh, triangles, nullptr, key);
}

void PickScene::update(const Mesh& mesh, std::shared_ptr<const std::vector<std::uint32_t>> triangles,
                       const PickKey& key) {
  if (built_ && key == key_) return;
  const std::span<const std::uint32_t> tris(*triangles);
  build(mesh, tris, std::move(triangles), key);
}

void PickScene::build(const Mesh& mesh, std::span<const std::uint32_t> triangles,
                      std::shared_ptr<const std::vector<std::uint32_t>> shared, const PickKey& key) {
  wait();
  Embree& e = *rt_;
  if (!e.device) {
    e.device = rtcNewDevice(nullptr);
    if (!e.device) {
      std::fprintf(stderr, "bmd-studio: Embree could not start; picking tests every triangle\n");
      return;
    }
    rtcSetDeviceMemoryMonitorFunction(
        e.device,
        [](void* user, ssize_t bytes, bool) {
          static_cast<std::atomic<long long>*>(user)->fetch_add(bytes);
          return true;
        },
        &e.bytes);
  }
  const std::size_t nv = mesh.n_vertices(), nf = triangles.size() / 3;
  const bool positions_only = built_ && key.connectivity == key_.connectivity && key.triangles == key_.triangles &&
                     key.n_triangles == key_.n_triangles && e.geometry;
  if (!positions_only) {
    if (e.scene) rtcReleaseScene(e.scene);
    e.scene = rtcNewScene(e.device);
    // Robust: a ray through a shared edge or vertex hits at least one of its faces.
    // Compact: leaves that refer to the vertex buffer instead of copying
    // the corners, about half the BVH's memory (248 bytes per vertex
    // without it at 8.9M vertices) for slightly slower picks.
    rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_COMPACT);
    // Low quality (Embree's Morton builder), also for new positions: on 500K
    // faces it built in 125 ms and rebuilt in 22-25 ms, where
    // RTC_BUILD_QUALITY_REFIT took 400 ms to build and 186 ms to refit. A
    // pick is a few microseconds in either tree.
    rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_LOW);
    e.geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(e.geometry, RTC_BUILD_QUALITY_LOW);
    if (shared) {
      rtcSetSharedGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, shared->data(), 0,
                                 3 * sizeof(std::uint32_t), nf);
    } else {
      auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
          e.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), nf));
      if (idx) std::memcpy(idx, triangles.data(), 3 * nf * sizeof(std::uint32_t));
    }
    rtcSetNewGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv);
    rtcSetGeometryIntersectFilterFunction(e.geometry, confirm_in_double);
    rtcAttachGeometry(e.scene, e.geometry);
    rtcReleaseGeometry(e.geometry);  // the scene keeps it
    shared_triangles_ = std::move(shared);  // after the old scene that read the old ones is gone
  }
  auto* pos = static_cast<float*>(rtcGetGeometryBufferData(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0));
  if (!pos) {
    built_ = false;
    std::fprintf(stderr, "bmd-studio: Embree could not allocate the picking BVH; picking tests every triangle\n");
    return;
  }
  const Vec3* pts = mesh.points();
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) pos[3 * i + k] = float(pts[i][k]);
  if (positions_only) rtcUpdateGeometryBuffer(e.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(e.geometry);
  key_ = key;
  built_ = true;
  pending_positions_only_ = positions_only;
  RTCScene scene = e.scene;
  work_ = std::async(std::launch::async, [scene] {
    const auto t0 = std::chrono::steady_clock::now();
    rtcCommitScene(scene);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  });
}

std::optional<Hit> PickScene::pick(const Mesh& mesh, std::span<const std::uint32_t> triangles, const PickKey& key,
                                   const Ray& ray) {
  update(mesh, triangles, key);
  return query(mesh, triangles, ray);
}

std::optional<Hit> PickScene::pick(const Mesh& mesh, std::shared_ptr<const std::vector<std::uint32_t>> triangles,
                                   const PickKey& key, const Ray& ray) {
  const std::span<const std::uint32_t> tris(*triangles);
  update(mesh, std::move(triangles), key);
  return query(mesh, tris, ray);
}

std::optional<Hit> PickScene::query(const Mesh& mesh, std::span<const std::uint32_t> triangles, const Ray& ray) {
  wait();
  if (!built_) return pick_brute_force(mesh, triangles, ray);
  Query q{&mesh, triangles, ray, {}, {}};
  q.best.t = q.float_best.t = std::numeric_limits<double>::infinity();
  QueryContext qc;
  rtcInitIntersectContext(&qc.context);
  qc.query = &q;
  RTCRayHit rh{};
  rh.ray.org_x = float(ray.origin.x);
  rh.ray.org_y = float(ray.origin.y);
  rh.ray.org_z = float(ray.origin.z);
  rh.ray.dir_x = float(ray.dir.x);
  rh.ray.dir_y = float(ray.dir.y);
  rh.ray.dir_z = float(ray.dir.z);
  rh.ray.tnear = 0.f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rt_->scene, &qc.context, &rh);
  // The float-only hit counts where it is clearly in front of every exact
  // one (its t is good to float precision only).
  const bool float_in_front = q.float_best.face >= 0 && q.float_best.t < q.best.t * (1 - 1e-5);
  if (q.best.face >= 0 && !float_in_front) return q.best;
  if (q.float_best.face >= 0) return q.float_best;
  return std::nullopt;
}

}  // namespace bmd::viewer
