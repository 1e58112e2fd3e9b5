#include "picking.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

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

// Corner k of face f as OpenMesh's face-vertex circulator lists it (from the
// face's halfedge's head), which is what the barycentric weights refer to:
// the topology stores the corners from the halfedge's tail.
int corner(const MeshTopology& topo, std::size_t f, int k) { return topo.order[std::size_t(topo.faces[f][(k + 1) % 3])]; }

// The exact test of face f: its hit, if the ray crosses it in front of the origin.
std::optional<Hit> exact_hit(const Mesh& mesh, const MeshTopology& topo, const Ray& ray, std::size_t f) {
  Hit h;
  glm::dvec3 p[3];
  for (int k = 0; k < 3; ++k) {
    h.corners[std::size_t(k)] = corner(topo, f, k);
    p[k] = to_glm(mesh.point(Mesh::VertexHandle(h.corners[std::size_t(k)])));
  }
  double t, u, v;
  if (!intersect_triangle(ray, p[0], p[1], p[2], t, u, v)) return std::nullopt;
  h.t = t;
  h.face = int(f);
  h.bary = {1 - u - v, u, v};
  h.point = p[0] * h.bary.x + p[1] * h.bary.y + p[2] * h.bary.z;
  return h;
}

// The brute force's order: nearer, or as near with a smaller face index.
bool better(const Hit& h, const Hit& best) { return h.t < best.t || (h.t == best.t && h.face < best.face); }

// The float at or above x.
float round_up_float(double x) {
  const float f = float(x);
  return double(f) < x ? std::nextafter(f, INFINITY) : f;
}

// Faces per Embree primitive. The BVH is built over clusters of faces that
// are neighbours along the topology's Morton curve, not over single
// triangles: at 8.9M vertices a triangle BVH held 141 bytes per vertex
// (compact leaves included) besides a triangle list of 24; clusters of 8
// hold about 9 to 25 (after a rebuild) plus the cluster order (8), and
// build in a third of the time. The float positions their boxes come from
// (12) are read during the build only.
// A pick then tests the 8 faces of each cluster its ray enters, in double.
constexpr std::uint32_t kClusterFaces = 8;

// What the bounds callback reads while a build runs.
struct Clusters {
  const float* positions = nullptr;      // 3 per slot of the topology, rounded to nearest
  const MeshTopology* topology = nullptr;
  const int* order = nullptr;  // faces along the curve; cluster c is order[8c .. 8c+8)
  std::uint32_t n_faces = 0;
  float pad = 0;  // added around every box: covers float rounding of the positions and of the ray
};

struct Query {
  const Mesh* mesh;
  const MeshTopology* topology;
  const int* order;
  std::uint32_t n_faces;
  Ray ray;         // in double, as the brute force has it
  double t_shift;  // Embree's ray starts this far along `ray` (near the model)
  double t_slack;  // added to a hit's distance before it bounds the traversal
  Hit best;
};

// Embree passes the context to the callbacks; the query rides behind it.
struct QueryContext {
  RTCIntersectContext context;
  Query* query;
};

void cluster_bounds(const RTCBoundsFunctionArguments* args) {
  const Clusters& c = *static_cast<const Clusters*>(args->geometryUserPtr);
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  const std::uint32_t b = args->primID * kClusterFaces, e = std::min(b + kClusterFaces, c.n_faces);
  for (std::uint32_t i = b; i < e; ++i)
    for (const int s : c.topology->faces[std::size_t(c.order[i])]) {
      const float* p = c.positions + 3 * std::size_t(s);
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    }
  RTCBounds& o = *args->bounds_o;
  o.lower_x = lo[0] - c.pad, o.lower_y = lo[1] - c.pad, o.lower_z = lo[2] - c.pad;
  o.upper_x = hi[0] + c.pad, o.upper_y = hi[1] + c.pad, o.upper_z = hi[2] + c.pad;
}

// Every face of the cluster is tested exactly; the best so far bounds the
// rest of the traversal (with slack, so that a face as near but of a smaller
// index, which the brute force prefers, is still visited).
void cluster_intersect(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  Query& q = *reinterpret_cast<const QueryContext*>(args->context)->query;
  const std::uint32_t b = args->primID * kClusterFaces, e = std::min(b + kClusterFaces, q.n_faces);
  bool improved = false;
  for (std::uint32_t i = b; i < e; ++i)
    if (auto h = exact_hit(*q.mesh, *q.topology, q.ray, std::size_t(q.order[i])); h && better(*h, q.best)) q.best = *h, improved = true;
  if (!improved) return;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const float tfar = round_up_float(q.best.t - q.t_shift + q.t_slack);
  if (tfar < RTCRayN_tfar(ray, args->N, 0)) RTCRayN_tfar(ray, args->N, 0) = tfar;
  RTCHitN_geomID(hit, args->N, 0) = args->geomID;
  RTCHitN_primID(hit, args->N, 0) = args->primID;
}

// The faces along the topology's Morton curve: by their smallest corner slot.
std::vector<int> faces_along_curve(const MeshTopology& topo) {
  std::vector<int> key(topo.faces.size());
  for (std::size_t f = 0; f < key.size(); ++f) key[f] = std::min({topo.faces[f][0], topo.faces[f][1], topo.faces[f][2]});
  return counting_order(key, topo.order.size());
}

}  // namespace

std::optional<Hit> pick_brute_force(const Mesh& mesh, const MeshTopology& topology, const Ray& ray) {
  Hit best;
  best.t = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < topology.faces.size(); ++f)
    if (auto h = exact_hit(mesh, topology, ray, f); h && better(*h, best)) best = *h;
  if (best.face < 0) return std::nullopt;
  return best;
}

struct PickScene::Embree {
  // Embree's allocations for this device, counted by its memory monitor.
  std::atomic<long long> bytes{0};
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;  // attached to `scene`; the scene holds the reference
  // What the callbacks read while a build runs on the worker.
  std::vector<float> positions;  // own copy, empty while `shared` holds them; both empty once built
  std::shared_ptr<const std::vector<float>> shared;
  std::vector<int> order;
  std::shared_ptr<const MeshTopology> topology;
  Clusters clusters;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // the positions' box, padded twice the clusters' pad
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  std::size_t own_bytes() const {
    return positions.capacity() * sizeof(float) + order.capacity() * sizeof(int);
  }
};

PickScene::PickScene() : rt_(std::make_unique<Embree>()) {}

PickScene::~PickScene() { wait(); }

void PickScene::wait() {
  if (!work_.valid()) return;
  last_ms_ = work_.get();
  last_positions_only_ = pending_positions_only_;
  // Only the bounds callback reads the float positions, during the build:
  // they go once it is done (12 bytes per vertex, or the shared arrays).
  std::vector<float>().swap(rt_->positions);
  rt_->shared.reset();
  rt_->clusters.positions = nullptr;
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
  std::vector<float>().swap(rt_->positions);  // (assigning {} would keep the capacity)
  rt_->shared.reset();
  std::vector<int>().swap(rt_->order);
  rt_->topology.reset();
  built_ = false;
  key_ = {};
  return true;
}

std::size_t PickScene::bytes() const { return std::size_t(std::max(0LL, rt_->bytes.load())) + rt_->own_bytes(); }

bool PickScene::ready(const PickKey& key) {
  if (!built_ || !(key == key_)) return false;
  if (work_.valid() && work_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  wait();
  return built_;
}

void PickScene::update(const Mesh& mesh, std::shared_ptr<const MeshTopology> topology, const PickKey& key,
                       std::shared_ptr<const std::vector<float>> positions) {
  if (built_ && key == key_) return;  // there, or on its way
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
  const MeshTopology& topo = *topology;
  const std::size_t nv = topo.order.size(), nf = topo.faces.size();
  const bool positions_only = built_ && key.connectivity == key_.connectivity && e.geometry && e.topology == topology;
  // The positions in float by slot (the boxes' input) and their box,
  // padded by 2^-20 of the largest coordinate plus the extent: more than the
  // positions' rounding to float and the float ray's deviation from the
  // double one within the box (2^-23 and 2^-21 of them), so every box holds
  // its faces as the double test sees them.
  // The caller's array is shared when it holds exactly these floats (checked
  // here: a pick must see the mesh's own positions), else they are copied.
  float lo[3], hi[3];
  auto scan = [&](const float* in, float* out) {
    for (int k = 0; k < 3; ++k) lo[k] = INFINITY, hi[k] = -INFINITY;
    for (std::size_t s = 0; s < nv; ++s) {
      const Vec3& p = mesh.point(Mesh::VertexHandle(topo.order[s]));
      for (int k = 0; k < 3; ++k) {
        const float x = float(p[k]);
        if (in && !(in[3 * s + std::size_t(k)] == x)) return false;
        if (out) out[3 * s + std::size_t(k)] = x;
        lo[k] = std::min(lo[k], x), hi[k] = std::max(hi[k], x);
      }
    }
    return true;
  };
  e.shared.reset();
  if (positions && positions->size() == 3 * nv && scan(positions->data(), nullptr)) {
    std::vector<float>().swap(e.positions);
    e.shared = std::move(positions);
  } else {
    e.positions.resize(3 * nv);
    scan(nullptr, e.positions.data());
  }
  float reach = 0, extent = 0;
  for (int k = 0; k < 3; ++k)
    if (nv) reach = std::max({reach, std::abs(lo[k]), std::abs(hi[k])}), extent += hi[k] - lo[k];
  const float pad = std::ldexp(reach + extent, -20);
  for (int k = 0; k < 3; ++k) e.lo[k] = lo[k] - 2 * pad, e.hi[k] = hi[k] + 2 * pad;
  if (!positions_only) {
    if (e.scene) rtcReleaseScene(e.scene);
    e.order = faces_along_curve(topo);
    e.topology = std::move(topology);  // after the old scene that read the old one is gone
    e.scene = rtcNewScene(e.device);
    // Low quality (Embree's Morton builder), also for new positions: at
    // 8.9M vertices it built in 0.7 s where the medium quality took 1.0 s;
    // a pick visits a few dozen clusters either way.
    rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_LOW);
    e.geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryBuildQuality(e.geometry, RTC_BUILD_QUALITY_LOW);
    rtcSetGeometryUserPrimitiveCount(e.geometry, unsigned((nf + kClusterFaces - 1) / kClusterFaces));
    rtcSetGeometryUserData(e.geometry, &e.clusters);
    rtcSetGeometryBoundsFunction(e.geometry, cluster_bounds, nullptr);
    rtcSetGeometryIntersectFunction(e.geometry, cluster_intersect);
    rtcAttachGeometry(e.scene, e.geometry);
    rtcReleaseGeometry(e.geometry);  // the scene keeps it
  }
  e.clusters = {e.shared ? e.shared->data() : e.positions.data(), e.topology.get(), e.order.data(), std::uint32_t(nf), pad};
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

std::optional<Hit> PickScene::pick(const Mesh& mesh, std::shared_ptr<const MeshTopology> topology, const PickKey& key,
                                   const Ray& ray, std::shared_ptr<const std::vector<float>> positions) {
  const MeshTopology& topo = *topology;
  update(mesh, topology, key, std::move(positions));
  wait();
  if (!built_) return pick_brute_force(mesh, topo, ray);
  const Embree& e = *rt_;
  // Where the ray enters and leaves the padded box of the model, in double:
  // Embree's float ray starts at the entry, so its rounding is relative to
  // the model's size, however far away the camera is.
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double o = ray.origin[k], d = ray.dir[k];
    if (d == 0) {
      if (o < e.lo[k] || o > e.hi[k]) return std::nullopt;
      continue;
    }
    double a = (e.lo[k] - o) / d, b = (e.hi[k] - o) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
  }
  if (!(t0 <= t1)) return std::nullopt;  // no face can be hit (they all lie in the box)
  Query q{&mesh, e.topology.get(), e.order.data(), e.clusters.n_faces, ray, t0, double(e.clusters.pad), {}};
  q.best.t = std::numeric_limits<double>::infinity();
  QueryContext qc;
  rtcInitIntersectContext(&qc.context);
  qc.query = &q;
  const glm::dvec3 start = ray.origin + t0 * ray.dir;
  RTCRayHit rh{};
  rh.ray.org_x = float(start.x);
  rh.ray.org_y = float(start.y);
  rh.ray.org_z = float(start.z);
  rh.ray.dir_x = float(ray.dir.x);
  rh.ray.dir_y = float(ray.dir.y);
  rh.ray.dir_z = float(ray.dir.z);
  rh.ray.tnear = 0.f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(e.scene, &qc.context, &rh);
  if (q.best.face >= 0) return q.best;
  return std::nullopt;
}

}  // namespace bmd::viewer
