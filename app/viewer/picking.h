// Ray picking on the CPU, GL-free: an Embree BVH over clusters of faces
// (neighbours along the topology's Morton curve, boxes from float positions
// padded past every rounding) finds the candidates, and each candidate face
// is tested in double against the mesh, so a hit is exactly the brute
// force's answer (same face, same t, same barycentrics). The faces' corners
// come from the shared MeshTopology: no triangle list of its own.
#pragma once

#include "camera.h"

#include "core/mesh.h"
#include "core/topology.h"

#include <array>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace bmd::viewer {

inline glm::dvec3 to_glm(const Vec3& v) { return {v[0], v[1], v[2]}; }

struct Hit {
  int face = -1;
  std::array<int, 3> corners{-1, -1, -1};  // the face's mesh vertices, in the order of `bary`
  glm::dvec3 bary{0};   // weights of the face's corners as OpenMesh's face-vertex circulator gives them
  glm::dvec3 point{0};  // model space
  double t = 0;         // distance along the ray (model units; the ray's direction is unit length)
};

// Nearest hit of the ray with the mesh's faces (corners from `topology`) by
// testing every face: the reference the BVH is tested against, and the
// fallback when Embree cannot build.
std::optional<Hit> pick_brute_force(const Mesh& mesh, const MeshTopology& topology, const Ray& ray);

// Möller-Trumbore; returns t and barycentrics (of b, c) on a hit in front of the origin.
bool intersect_triangle(const Ray& ray, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                        double& t, double& u, double& v);

// What a PickScene's BVH was built from: a connectivity and a version of the
// positions. A new topology makes a new Embree geometry and cluster order;
// new positions keep both, and the BVH is rebuilt over the clusters' new
// boxes.
struct PickKey {
  std::uint64_t connectivity = 0;  // MeshTopology::id
  std::uint64_t positions = 0;     // e.g. the pane's positions hash
  bool operator==(const PickKey&) const = default;
};

// One mesh's BVH, kept across frames. Not thread-safe: one thread calls it
// (the frame loop); builds run on a thread of their own.
class PickScene {
 public:
  PickScene();
  ~PickScene();
  PickScene(const PickScene&) = delete;
  PickScene& operator=(const PickScene&) = delete;

  // Starts bringing the BVH up to `key` unless it is there or on its way:
  // takes the positions in float by slot now (for the boxes) and builds or
  // rebuilds on a worker thread, so the caller neither waits nor needs to
  // keep `mesh` alive. The scene keeps `topology` alive while it holds it,
  // and `positions` (xyz per slot, never written: the render arrays') until
  // the build is done, when they are the mesh's own in float, 12 bytes per
  // vertex it then does not copy; without them, or when they differ, it
  // copies the mesh's for the build.
  // A later pick waits for the build if it is not done yet.
  void update(const Mesh& mesh, std::shared_ptr<const MeshTopology> topology, const PickKey& key,
              std::shared_ptr<const std::vector<float>> positions = nullptr);

  // Nearest hit (as pick_brute_force) of the ray with `mesh`, whose
  // connectivity and positions `key` names; updates the BVH first if needed.
  std::optional<Hit> pick(const Mesh& mesh, std::shared_ptr<const MeshTopology> topology, const PickKey& key,
                          const Ray& ray, std::shared_ptr<const std::vector<float>> positions = nullptr);

  bool ready(const PickKey& key);  // built for `key` and not working (collects finished work)
  // Built, or being built, for `key`.
  bool holds(const PickKey& key) const { return built_ && key == key_; }
  // Frees the BVH and its buffers unless a build is in flight (then false);
  // the next update builds afresh.
  bool release_if_idle();
  // Bytes this scene holds now: Embree's (its memory monitor's count: the
  // BVH), the cluster order, and while a build runs its own float positions
  // (none when shared).
  std::size_t bytes() const;
  // Time of the last build on the worker (ms), and whether it was for new
  // positions only (the geometry kept).
  double last_update_ms() const { return last_ms_; }
  bool last_update_positions_only() const { return last_positions_only_; }

 private:
  struct Embree;
  void wait();
  std::unique_ptr<Embree> rt_;
  std::future<double> work_;  // the running build: its time in ms
  PickKey key_;               // what the BVH holds (or will, once work_ is done)
  bool built_ = false;
  double last_ms_ = 0;
  bool last_positions_only_ = false;
  bool pending_positions_only_ = false;
};

}  // namespace bmd::viewer
