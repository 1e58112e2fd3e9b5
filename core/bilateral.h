// Bilateral mesh denoising (Fleishman, Drori, Cohen-Or 2003).
//
// For every vertex v with normal n, over its neighbours q with |v - q| < rho:
//   t = |v - q|, h = <n, q - v>, w = exp(-t^2 / 2 sigma_c^2) * exp(-h^2 / 2 sigma_s^2)
//   v' = v + n * sum(w h) / sum(w)
// All displacements are computed from the current positions, then applied at
// once, so the result depends neither on vertex order nor on thread count.
#pragma once

#include "io.h"
#include "mesh.h"
#include "topology.h"

#include <cstddef>
#include <memory>
#include <span>

namespace bmd {

enum class NormalWeighting {
  Area,     // area-weighted face normals (the paper)
  UnitSum,  // plain sum of unit face normals, as some other implementations do
};

enum class Neighbourhood {
  Connected,  // grown over mesh edges from v, keeping vertices within rho (default)
  Ball,       // every surface vertex within rho, found with a spatial grid
};

struct BilateralParams {
  double sigma_c = 0;  // closeness sigma, model units, > 0 (ignored when adaptive)
  double sigma_s = 0;  // similarity sigma, model units, > 0 (ignored when adaptive)
  double rho = 0;      // neighbourhood radius, model units; 0 means 2 * sigma_c
  int normal_rings = 1;  // k >= 1: normal averaged over the faces of the k-ring
  NormalWeighting normal_weighting = NormalWeighting::Area;
  Neighbourhood neighbourhood = Neighbourhood::Connected;
  // Eq. 2 of the paper (images) sums over the centre pixel too. On a mesh the
  // centre's own offset is always 0, so counting it only damps every step by its
  // weight 1 in the normaliser; the paper's DenoisePoint loops over the
  // neighbours {q_i} only. Default: false.
  bool include_self = false;
  // Scale about the centroid by (V0/V)^(1/3) after the step (Desbrun et al. 1999),
  // V0 = volume before the step. Open meshes: loops closed virtually.
  bool preserve_volume = false;
  // Per vertex: sigma_c = shortest incident edge, rho = 2 sigma_c,
  // sigma_s = standard deviation of |h| over that neighbourhood.
  bool adaptive = false;
  int threads = 0;  // 0 = all hardware threads; the result is the same for any count
};

struct BilateralStats {
  std::size_t vertices_moved = 0;  // had neighbours and a displacement (possibly 0)
  std::size_t vertices_fixed = 0;  // no neighbours, zero normaliser or degenerate normal
  double mean_neighbours = 0;      // over the moved vertices
  double max_displacement = 0;     // model units, before volume scaling
  double mean_displacement = 0;
  double volume_before = 0, volume_after = 0;
  double volume_scale = 1;  // factor applied (1 without preserve_volume)
  bool volume_closed_virtually = false;
  // With a workspace: centres whose neighbourhood its candidate list proved,
  // and centres whose list no longer did (searched afresh instead).
  std::size_t vertices_listed = 0, list_misses = 0;
  bool lists_rebuilt = false;
};

// Throws InvalidArgument for out-of-range parameters. `progress` (0..1) may be
// called from the calling thread only; returning false cancels before any
// vertex has moved (throws bmd::Cancelled).
BilateralStats bilateral_step(Mesh& mesh, const BilateralParams& params,
                              const ProgressFn& progress = {});

// The same step with adjacency built once by the caller (the viewer and the
// benchmark step many times on one connectivity). Throws InvalidArgument if
// `topology` does not match the mesh's counts.
BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              const ProgressFn& progress = {});

// State kept between steps on one connectivity so that repeated steps are
// cheap: for every vertex a candidate list (its connected neighbourhood at
// 1.1 rho, plus the vertices just outside it), re-checked against rho at every
// step, and the step's buffers. The list is only a shortcut: a vertex whose list
// no longer proves its neighbourhood exactly is searched afresh, so the result
// is bit-identical with or without a workspace, whatever it holds. Lists are
// kept for the fixed-radius connected neighbourhood (not ball, not adaptive)
// and rebuilt when rho or the topology changes or too many vertices miss.
class BilateralWorkspace {
 public:
  BilateralWorkspace();
  ~BilateralWorkspace();
  BilateralWorkspace(BilateralWorkspace&&) noexcept;
  BilateralWorkspace& operator=(BilateralWorkspace&&) noexcept;
  std::size_t bytes() const;  // heap bytes held now
  struct Impl;

 private:
  friend struct WorkspaceAccess;
  std::unique_ptr<Impl> impl_;
};

// The same step, reusing `workspace` from earlier steps on this topology (one
// step at a time per workspace).
BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              BilateralWorkspace& workspace, const ProgressFn& progress = {});

// Builds the workspace's candidate lists for `params` (its rho, as a step would
// use it) at the mesh's current positions, so that the first step costs no more
// than the later ones; moves nothing. Does nothing if the lists are already
// built for this topology and rho, or if these parameters keep no lists (ball
// neighbourhood, adaptive). Throws as bilateral_step does (bad parameters,
// Cancelled).
void bilateral_prepare(const Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                       BilateralWorkspace& workspace, const ProgressFn& progress = {});

// `iterations` steps; returns the stats of the last one.
BilateralStats bilateral_denoise(Mesh& mesh, const BilateralParams& params, int iterations,
                                 const ProgressFn& progress = {});

// Per-vertex normals as the filter uses them (k-ring, chosen weighting). Zero
// vector where no normal is defined.
std::vector<Vec3> filter_normals(const Mesh& mesh, int rings, NormalWeighting weighting,
                                 int threads = 1);
// The same on adjacency built once (the viewer's overlay after every step).
std::vector<Vec3> filter_normals(const Mesh& mesh, const MeshTopology& topology, int rings,
                                 NormalWeighting weighting, int threads = 1);

// 1-ring area-weighted normals (the filter's default) as float x, y, z per
// vertex in mesh order, written into `xyz` (3 n floats), on all threads by
// default: what a renderer uploads after every step, without a double copy.
// Zero where no normal is defined. Throws InvalidArgument on a size mismatch.
void area_normals_float(const Mesh& mesh, const MeshTopology& topology, std::span<float> xyz, int threads = 0);

// Uniform ("umbrella") Laplacian smoothing, lambda in (0, 1]: the comparison
// baseline that the tests show rounds sharp edges.
void laplacian_smooth(Mesh& mesh, double lambda, int iterations);

}  // namespace bmd
