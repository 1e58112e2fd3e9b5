// Bilateral mesh denoising (Fleishman, Drori, Cohen-Or 2003).
//
// For every vertex v with normal n, over its neighbours q with |v - q| < rho:
//   t = |v - q|, h = <n, q - v>, w = exp(-t^2 / 2 sigma_c^2) * exp(-h^2 / 2 sigma_s^2)
//   v' = v + n * sum(w h) / sum(w)
// All displacements are computed from the current positions, then applied at
// once, so the result depends neither on vertex order nor on thread count.
// Lengths are in model units; defaults are relative to the mean edge length.
// The formula is written out plainly in core/filter/reference.cpp; the fast
// step is core/filter/step.cpp.
//
//   bmd::bilateral_denoise(mesh);                  // 3 steps, default parameters
//   bmd::BilateralFilter filter(mesh);             // or step by step
//   for (int i = 0; i < 10; ++i) filter.step(mesh, params);
#pragma once

#include "../mesh.h"
#include "../progress.h"
#include "../topology.h"

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace bmd {

enum class NormalWeighting {
  Area,     // area-weighted face normals (the paper)
  UnitSum,  // plain sum of unit face normals, as some other implementations do
};

enum class Neighbourhood {
  Connected,  // grown over mesh edges from v, keeping vertices within rho (default)
  Ball,       // every surface vertex within rho, found with a spatial grid
};

// Adaptive mode's sigma_s: the standard deviation of |h| over which vertices.
enum class AdaptiveSigmaS {
  Neighbours,  // over the neighbours q (default): the centre is not one of them
  // As the GNF code (Zhang et al. 2015, BilateralMeshDenoising.cpp, the other
  // public implementation of this filter) computes it: the population standard
  // deviation of |h| over the neighbours and the centre (h = 0), raised by
  // 1e-12 (model units) when below 1e-12; and, as that code, a neighbour at
  // exactly rho = 2 sigma_c counts (|q - v| <= rho, where bmd's own test is
  // strict). With include_self and
  // NormalWeighting::UnitSum this is that code's filter (`bmd denoise
  // --adaptive --include-self --normal-weighting unit-sum --adaptive-sigma-s gnf`).
  WithCentreGnf,
};

// The default sigmas, in mean edge lengths of the mesh: a one-edge closeness
// window, and offsets up to about a third of an edge treated as noise (what
// `bmd denoise` uses when no sigma is given).
inline constexpr double kDefaultSigmaCEdges = 1.0;
inline constexpr double kDefaultSigmaSEdges = 0.35;

// A default-constructed BilateralParams{} is valid: zero sigmas and rho mean
// "relative to the mean edge" (resolve_params below).
struct BilateralParams {
  double sigma_c = 0;  // closeness sigma, model units; 0 = kDefaultSigmaCEdges mean edges (ignored when adaptive)
  double sigma_s = 0;  // similarity sigma, model units; 0 = kDefaultSigmaSEdges mean edges (ignored when adaptive)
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
  AdaptiveSigmaS adaptive_sigma_s = AdaptiveSigmaS::Neighbours;  // read only when adaptive
  int threads = 0;  // 0 = all hardware threads; the result is the same for any count
};

// The parameters in model units that a step uses, for a mesh whose mean edge
// length is `mean_edge`: sigma_c = 0 becomes kDefaultSigmaCEdges * mean_edge,
// sigma_s = 0 becomes kDefaultSigmaSEdges * mean_edge (not when adaptive),
// then rho = 0 becomes 2 sigma_c. Throws InvalidArgument for negative or
// non-finite values, InvalidMesh if a default is needed and mean_edge is not
// positive (a mesh with no edge of non-zero length).
BilateralParams resolve_params(const BilateralParams& params, double mean_edge);
// The same with the mean edge of `mesh` (mean_edge_length).
BilateralParams resolve_params(const BilateralParams& params, const Mesh& mesh);

struct BilateralStats {
  std::size_t vertices_moved = 0;  // had neighbours and a displacement (possibly 0)
  std::size_t vertices_fixed = 0;  // no neighbours, zero normaliser or degenerate normal
  double mean_neighbours = 0;      // over the moved vertices
  double max_displacement = 0;     // model units, before volume scaling
  double mean_displacement = 0;
  double volume_before = 0, volume_after = 0;
  double volume_scale = 1;  // factor applied (1 without preserve_volume)
  bool volume_closed_virtually = false;
  // BilateralFilter::step: centres whose neighbourhood its candidate list proved,
  // and centres whose list no longer did (searched afresh instead).
  std::size_t vertices_listed = 0, list_misses = 0;
  bool lists_rebuilt = false;
};

// The common case: `iterations` steps of `params` on `mesh`, defaults
// relative to the mesh's mean edge before the first step. Returns the stats of
// the last step. Throws InvalidArgument for out-of-range parameters.
// `progress` (0..1 over all steps) may be called from the calling thread
// only; returning false cancels (throws bmd::Cancelled) and leaves the mesh
// as the last finished step left it.
BilateralStats bilateral_denoise(Mesh& mesh, const BilateralParams& params = {}, int iterations = 3,
                                 const ProgressFn& progress = {});

// Steps on one connectivity, made cheap: owns the mesh's topology (adjacency
// in a cache-friendly order, topology.h) and a workspace kept between steps:
// for every vertex a candidate list (its connected neighbourhood at 1.1 rho,
// plus the vertices just outside it), re-checked against rho at every step,
// and the step's buffers. The list is only a shortcut: a vertex whose list no
// longer proves its neighbourhood exactly is searched afresh, so the result
// is bit-identical to bilateral_denoise's, whatever the lists hold. Lists are
// kept for the fixed-radius connected neighbourhood (not ball, not adaptive)
// and rebuilt when rho changes or too many vertices miss. Zero sigmas are
// relative to the mean edge of the mesh as the filter first needs them
// (measured once, so rho does not drift as the mesh shrinks). One call at a
// time per filter.
// Whether a run of `steps` steps on one filter should keep candidate lists
// (pass it as more_steps_follow to every step). Measured at 8.9M vertices:
// the step that builds them took 8.4 s against 2.9 s for a search afresh
// (they add ~120 bytes per vertex of fresh memory), and a listed step 1.6 s
// against 2.2 s, so they pay off after about eight steps; shorter runs
// search afresh, with the same result.
inline bool lists_pay_off(int steps) { return steps >= 8; }

class BilateralFilter {
 public:
  explicit BilateralFilter(const Mesh& mesh);  // builds the topology
  // Shares a topology built by the caller (the viewer keeps one per mesh).
  explicit BilateralFilter(std::shared_ptr<const MeshTopology> topology);
  ~BilateralFilter();
  BilateralFilter(BilateralFilter&&) noexcept;
  BilateralFilter& operator=(BilateralFilter&&) noexcept;

  // Builds the candidate lists for `params` at the mesh's current positions,
  // so that the first step costs no more than the later ones; moves nothing.
  // Does nothing if the lists are already built for this rho, or if these
  // parameters keep no lists. Throws as step does.
  void prepare(const Mesh& mesh, const BilateralParams& params = {}, const ProgressFn& progress = {});

  // One step. Throws InvalidArgument for out-of-range parameters or a mesh
  // of another connectivity than the filter's; `progress` as for
  // bilateral_denoise (cancelling leaves the mesh unchanged). Candidate lists
  // cost several steps to build at scale (lists_pay_off above): pass
  // more_steps_follow = false for a short run, which then searches afresh.
  BilateralStats step(Mesh& mesh, const BilateralParams& params = {}, const ProgressFn& progress = {},
                      bool more_steps_follow = true);

  // Frees the lists and buffers (bytes() drops to 0); the next step makes
  // them again, with the same result. For a caller that steps a big mesh
  // once in a while and needs the memory between steps (the viewer).
  void release_workspace();

  const MeshTopology& topology() const;
  std::size_t bytes() const;  // heap bytes of the lists and buffers (not the topology)

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Per-vertex normals as the filter uses them (k-ring, chosen weighting). Zero
// vector where no normal is defined.
std::vector<Vec3> filter_normals(const Mesh& mesh, int rings, NormalWeighting weighting,
                                 int threads = 0);
// The same on adjacency built once (the viewer's overlay after every step).
std::vector<Vec3> filter_normals(const Mesh& mesh, const MeshTopology& topology, int rings,
                                 NormalWeighting weighting, int threads = 0);

// 1-ring area-weighted normals (the filter's default) as float x, y, z per
// vertex in mesh order, written into `xyz` (3 n floats), on all threads by
// default: what a renderer uploads after every step, without a double copy.
// Zero where no normal is defined. Throws InvalidArgument on a size mismatch.
void area_normals_float(const Mesh& mesh, const MeshTopology& topology, std::span<float> xyz, int threads = 0);

}  // namespace bmd
