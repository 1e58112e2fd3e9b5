// The comparison methods beside the bilateral filter: the
// smoothing schemes the paper compares itself with and its successor. Each
// has the filter's API shape (bilateral.h): a parameter struct whose
// default-constructed value is valid, a stats struct, a one-call function and
// a small class that keeps what repeated steps can reuse, with
// step(mesh, params, progress).
//
// Units: lengths are given in mean edge lengths (fields named *_edges),
// measured on the mesh when the method first needs it and then kept, so that
// repeated steps do not drift as the mesh shrinks. lambda, mu, dt and sigma_s
// of the normal filter have no unit (see each).
// Progress: `progress` (0..1) is called from the calling thread only;
// returning false cancels: the call throws bmd::Cancelled and the mesh is as
// it was before the call. Parameters out of range throw InvalidArgument
// naming the parameter; a mesh of another connectivity than a class was built
// for throws InvalidArgument too.
// Every method reads the positions of one step, computes all new positions,
// then writes them at once, so the result does not depend on the vertex order
// or the thread count (`threads`, 0 = all hardware threads).
// Vertices that belong to no face, and any vertex whose new position would
// not be finite, stay where they are.
//
//   bmd::taubin_denoise(mesh, {}, 10);            // 10 lambda|mu pairs
//   bmd::ImplicitFairing fairing(mesh);           // or step by step
//   fairing.step(mesh, params, progress);
#pragma once

#include "../mesh.h"
#include "../progress.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace bmd {

// Statistics of one step of any method (model units).
struct SmoothingStats {
  std::size_t vertices_moved = 0;  // given a new position (possibly equal to the old one)
  std::size_t vertices_fixed = 0;  // kept: boundary (where the method keeps it), isolated, non-finite
  double max_displacement = 0;     // model units, after volume scaling where there is one
  double mean_displacement = 0;    // over all vertices
};

// ---------------------------------------------------------------------------
// Uniform ("umbrella") Laplacian and Taubin lambda|mu smoothing
// (G. Taubin, "A signal processing approach to fair surface design",
// SIGGRAPH 1995).
//   U(x_i) = (1/|N(i)|) sum_{j in N(i)} x_j - x_i     (N(i): the 1-ring)
//   Laplacian step:  x_i' = x_i + lambda U(x_i)
//   Taubin step:     a lambda step, then a mu step (mu < -lambda < 0) on its
//                    result: the negative step undoes the low-frequency
//                    shrinking of the positive one (pass-band k_PB = 1/lambda
//                    + 1/mu, 0.113 at the defaults).
// Boundary vertices (on a boundary edge) stay fixed: the umbrella pulls them
// inward along the boundary, which would eat an open mesh's rim.
struct LaplacianParams {
  double lambda = 0.5;  // in (0, 1]
  int threads = 0;
};
struct TaubinParams {
  double lambda = 0.5;  // in (0, 1]
  double mu = -0.53;    // in [-1, -lambda): Taubin's default pair
  int threads = 0;
};

// `iterations` steps (a Taubin step is one lambda|mu pair). Returns the stats
// of the last step (zero stats for 0 iterations).
SmoothingStats laplacian_denoise(Mesh& mesh, const LaplacianParams& params = {}, int iterations = 3,
                                 const ProgressFn& progress = {});
SmoothingStats taubin_denoise(Mesh& mesh, const TaubinParams& params = {}, int iterations = 3,
                              const ProgressFn& progress = {});

// Keeps the mesh's adjacency (mesh vertex order) and the step's buffers.
class LaplacianSmoother {
 public:
  explicit LaplacianSmoother(const Mesh& mesh);
  ~LaplacianSmoother();
  LaplacianSmoother(LaplacianSmoother&&) noexcept;
  LaplacianSmoother& operator=(LaplacianSmoother&&) noexcept;
  SmoothingStats step(Mesh& mesh, const LaplacianParams& params = {}, const ProgressFn& progress = {});
  SmoothingStats step(Mesh& mesh, const TaubinParams& params, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------
// Implicit fairing (M. Desbrun, M. Meyer, P. Schroeder, A. Barr, "Implicit
// fairing of irregular meshes using diffusion and curvature flow",
// SIGGRAPH 1999). One backward Euler step of the diffusion x_t = L x:
//   (I - dt L) x' = x
// solved in its symmetric form with a diagonal mass matrix M, L = M^-1 K:
//   (M - dt K) x' = M x
//   umbrella:  K_ij = 1 for each edge ij, K_ii = -deg(i), M = diag(deg(i))
//              (L = the umbrella U above; Desbrun's section 4)
//   cotangent: K_ij = (cot a_ij + cot b_ij) / 2, K_ii = -sum_j K_ij, M_ii =
//              a third of the area of the faces around i (the curvature
//              flow of their section 5: L x = -2 H n, the mean curvature
//              normal), scaled by e^2 / 4 (e = mean edge) so that on a mesh
//              of equilateral triangles it equals the umbrella and dt means
//              the same for both operators.
// M - dt K is symmetric positive definite for dt >= 0 (K is negative
// semi-definite: a sum of per-triangle stiffness matrices), so Eigen's
// SimplicialLDLT applies; ConjugateGradient is the iterative alternative.
// The cotangent operator is rebuilt from the current positions at every step
// (curvature flow is non-linear); the umbrella's factorisation depends only on
// the connectivity and dt and is kept between steps.
// Volume: after the solve the mesh is scaled about its centroid by
// (V0/V)^(1/3) (their section 3.3), on closed meshes only: a mesh with a
// boundary keeps its boundary fixed, which a scaling would move.
// Boundary vertices stay fixed (their rows are the identity and their
// columns move to the right-hand side, keeping the system symmetric), and so
// do vertices with no face or no area; faces of near-zero area add nothing
// to the cotangent operator.
enum class FairingOperator { Umbrella, Cotangent };
enum class FairingSolver { LDLT, ConjugateGradient };

struct ImplicitFairingParams {
  // lambda dt of the paper, > 0, no unit (see the scaling above). 5: the best
  // of 1, 2, 3, 5, 10 on the Fandisk0.3 benchmark pair (noise 0.3 mean edges).
  double dt = 5;
  FairingOperator op = FairingOperator::Cotangent;
  bool preserve_volume = true;
  FairingSolver solver = FairingSolver::LDLT;
  double cg_tolerance = 1e-10;  // ConjugateGradient: relative residual to reach, in (0, 1)
  int cg_max_iterations = 2000;  // ConjugateGradient: >= 1
  int threads = 0;               // assembly only; the solve runs on the calling thread
};

struct ImplicitFairingStats : SmoothingStats {
  // max over x, y, z of |A x' - b| / |b| for the solved system, before the
  // volume scaling: LDLT reaches ~1e-15, CG its tolerance.
  double residual = 0;
  int solver_iterations = 0;  // ConjugateGradient's; 0 for LDLT
  double volume_before = 0, volume_after = 0;
  double volume_scale = 1;
};

// `iterations` backward Euler steps. Returns the stats of the last step.
// Throws InvalidMesh, leaving the mesh unchanged, when the solver fails.
ImplicitFairingStats implicit_fairing(Mesh& mesh, const ImplicitFairingParams& params = {}, int iterations = 1,
                                      const ProgressFn& progress = {});

class ImplicitFairing {
 public:
  explicit ImplicitFairing(const Mesh& mesh);
  ~ImplicitFairing();
  ImplicitFairing(ImplicitFairing&&) noexcept;
  ImplicitFairing& operator=(ImplicitFairing&&) noexcept;
  // Progress is reported between assembly, factorisation, solve and write.
  ImplicitFairingStats step(Mesh& mesh, const ImplicitFairingParams& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------
// Non-iterative, feature-preserving mesh smoothing (T. R. Jones, F. Durand,
// M. Desbrun, SIGGRAPH 2003). For every vertex p, over the triangles q whose
// centroid c_q lies within 2 sigma_f of p (grown over faces that share a
// vertex, starting at p's own faces):
//   Pi_q(p) = p - ((p - c_q) . n_q) n_q          (p projected onto q's plane)
//   p' = sum_q Pi_q(p) a_q f(|c_q - p|) g(|Pi_q(p) - p|) / sum_q a_q f g
//   f, g: Gaussians of sigma_f and sigma_g; a_q: the triangle's area.
// The normals n_q are mollified: computed from the positions after one
// non-robust pass p_m = sum_q c_q a_q f_m(|c_q - p|) / sum_q a_q f_m with
// sigma_m = sigma_f / 2 over the same triangles (the paper's section 3.2).
// One pass is the method; further steps repeat it. Every vertex with a face
// moves, boundary vertices too (a projection onto nearby planes needs no
// special case there).
struct JonesParams {
  double sigma_f_edges = 1.0;  // spatial sigma, mean edges, > 0
  double sigma_g_edges = 1.0;  // influence sigma, mean edges, > 0
  int threads = 0;
};

struct JonesStats : SmoothingStats {
  double mean_triangles = 0;  // triangles per vertex within 2 sigma_f
};

JonesStats jones_denoise(Mesh& mesh, const JonesParams& params = {}, int iterations = 1,
                         const ProgressFn& progress = {});

// Keeps the adjacency, the mean edge measured at the first step, and the
// buffers of the pass (centroids, areas, mollified normals).
class JonesFilter {
 public:
  explicit JonesFilter(const Mesh& mesh);
  ~JonesFilter();
  JonesFilter(JonesFilter&&) noexcept;
  JonesFilter& operator=(JonesFilter&&) noexcept;
  // Progress: mollification 0..0.4, the pass 0.4..1.
  JonesStats step(Mesh& mesh, const JonesParams& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------
// Bilateral normal filtering, local scheme (Y. Zheng, H. Fu, O. K.-C. Au,
// C.-L. Tai, "Bilateral normal filtering for mesh denoising", IEEE TVCG
// 17(10), 2011). Face normals n_i, centroids c_i, areas A_j; N(i): the faces
// sharing a vertex with face i, face i itself not included (it enters
// through Ws, which compares with n_i; a face with no neighbour keeps n_i).
//   n_i' = normalise( sum_{j in N(i)} A_j Wc(|c_i - c_j|) Ws(|n_i - n_j|) n_j )
//   Wc, Ws: Gaussians of sigma_c and sigma_s; normal_iterations times.
// Then the vertices are fitted to the filtered normals, vertex_iterations
// times (their eq. 11, after Sun et al. 2007):
//   x_i' = x_i + (1/|F_i|) sum_{k in F_i} n_k (n_k . (c_k - x_i))
// with F_i the faces around i and c_k recomputed every iteration.
// Boundary vertices stay fixed during the vertex update.
struct NormalBilateralParams {
  // Spatial sigma in mean edges; 0 = the mean distance between the centroids
  // of edge-adjacent faces (Zheng et al.'s default; about 0.58 mean edges on
  // a mesh of equilateral triangles), measured at the first step.
  double sigma_c_edges = 0;
  double sigma_s = 0.35;  // on |n_i - n_j| (unit normals, so no unit), > 0
  int normal_iterations = 20;  // >= 1
  int vertex_iterations = 10;  // >= 1
  int threads = 0;
  // Bytes a step may hold to compute the weights' spatial part once instead
  // of once per normal iteration: 8 per entry of the faces' neighbourhoods,
  // about 200 per vertex (115 MB at 557K vertices; 1.3M vertices fit the
  // default). Above it they are recomputed each time. The result is the same
  // to the bit either way; the time of a step of 20 normal iterations falls
  // by about a third.
  std::size_t cache_bytes = std::size_t(256) << 20;
};

struct NormalBilateralStats : SmoothingStats {
  double sigma_c = 0;  // model units, as used
  double mean_normal_change_deg = 0;  // mean angle between input and filtered face normals
};

NormalBilateralStats normal_bilateral_denoise(Mesh& mesh, const NormalBilateralParams& params = {},
                                              int iterations = 1, const ProgressFn& progress = {});

// Keeps the adjacency and the face neighbourhoods; one step is the whole
// scheme (normal iterations, then vertex iterations).
class NormalBilateralFilter {
 public:
  explicit NormalBilateralFilter(const Mesh& mesh);
  ~NormalBilateralFilter();
  NormalBilateralFilter(NormalBilateralFilter&&) noexcept;
  NormalBilateralFilter& operator=(NormalBilateralFilter&&) noexcept;
  // Progress: normal iterations 0..0.6, vertex iterations 0.6..1.
  NormalBilateralStats step(Mesh& mesh, const NormalBilateralParams& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Guided mesh normal filtering: W. Zhang, B. Deng, J. Zhang, S. Bouaziz,
// L. Liu, "Guided mesh normal filtering", Computer Graphics Forum 34(7)
// (Pacific Graphics), 2015. Per face, among the patches that contain it (the
// faces sharing a vertex with a nearby face), the most consistent one gives a
// guidance normal; a joint bilateral filter of the face normals weighs by the
// guidance instead of the noisy normals themselves; then the vertices are fit
// to the filtered normals (normal_bilateral's update). One step is the whole
// scheme. The formulas are in core/smoothing/guided_normal.cpp.
struct GuidedNormalParams {
  // Spatial sigma in mean edges; 0 = the mean distance between the centroids
  // of edge-adjacent faces (the paper's default), measured at the first step.
  double sigma_c_edges = 0;
  double sigma_r = 0.35;       // on guidance differences |g_i - g_j| (unit normals, no unit), > 0
  int normal_iterations = 20;  // >= 1; the guidance is made afresh from the normals of each
  int vertex_iterations = 10;  // >= 1
  int threads = 0;
};

struct GuidedNormalStats : SmoothingStats {
  double sigma_c = 0;                 // model units, as used
  double mean_normal_change_deg = 0;  // mean angle between input and filtered face normals
};

GuidedNormalStats guided_normal_denoise(Mesh& mesh, const GuidedNormalParams& params = {}, int iterations = 1,
                                        const ProgressFn& progress = {});

// Keeps the adjacency, the face rings and the face-face edge neighbours.
class GuidedNormalFilter {
 public:
  explicit GuidedNormalFilter(const Mesh& mesh);
  ~GuidedNormalFilter();
  GuidedNormalFilter(GuidedNormalFilter&&) noexcept;
  GuidedNormalFilter& operator=(GuidedNormalFilter&&) noexcept;
  // Progress: normal iterations 0..0.6, vertex iterations 0.6..1.
  GuidedNormalStats step(Mesh& mesh, const GuidedNormalParams& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Feature-preserving normal filtering of Sun, Rosin, Martin & Langbein,
// "Fast and effective feature-preserving mesh denoising", IEEE TVCG 13(5),
// 2007: each face normal becomes the normalised sum of its neighbours'
// normals (the faces sharing a vertex with it, itself included) weighted
//   w_ij = (n_i . n_j - T)^2  where n_i . n_j > T, else 0,
// so faces across a feature sharper than acos(T) do not mix; then the
// vertices are fitted to the filtered normals (their update, normal_scheme.h).
// One step is the whole scheme.
struct SunNormalParams {
  double threshold = 0.5;      // T in [0, 1]: neighbours at more than acos(T) (60 degrees) are left out
  int normal_iterations = 20;  // >= 1
  int vertex_iterations = 10;  // >= 1
  int threads = 0;
};

struct SunNormalStats : SmoothingStats {
  double mean_normal_change_deg = 0;  // mean angle between input and filtered face normals
};

SunNormalStats sun_normal_denoise(Mesh& mesh, const SunNormalParams& params = {}, int iterations = 1,
                                  const ProgressFn& progress = {});

class SunNormalFilter {
 public:
  explicit SunNormalFilter(const Mesh& mesh);
  ~SunNormalFilter();
  SunNormalFilter(SunNormalFilter&&) noexcept;
  SunNormalFilter& operator=(SunNormalFilter&&) noexcept;
  // Progress: normal iterations 0..0.6, vertex iterations 0.6..1.
  SunNormalStats step(Mesh& mesh, const SunNormalParams& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Mesh denoising via L0 minimisation, L. He and S. Schaefer, "Mesh denoising
// via L0 minimization", ACM TOG 32(4) (SIGGRAPH 2013). Written from our
// reading of the paper; no copy of it is at hand here, so its equation
// numbers are not cited. Over the vertex positions p (p* the input's) and one
// auxiliary vector delta_e per interior edge, it minimises
//   |p - p*|^2 + alpha |R p|^2 + beta |D p - delta|^2 + lambda |delta|_0
// alternately: delta_e = D_e p where beta |D_e p|^2 >= lambda, else 0 (the
// exact minimiser per edge), then p from the sparse system
//   (I + alpha R'R + beta D'D) p = p* + beta D' delta
// (Eigen's conjugate gradient to a relative residual of 1e-10, from the
// previous positions, x, y and z in turn). beta grows from beta0 by kappa up to beta_max and alpha halves at
// every outer iteration. D_e is the edge-based operator on the edge (p1, p3)
// with opposite vertices p2, p4 and triangle areas S_123, S_134:
//   D_e = (1 - t) p1 + t p3 - q,   q = (S_134 p2 + S_123 p4) / (S_123 + S_134),
//   t = (q - p1) . (p3 - p1) / |p3 - p1|^2,
// the offset of q (where the segment p2-p4 crosses the edge when the two
// triangles are unfolded flat) from the edge's line: zero when the two
// triangles are coplanar. Its coefficients come from the positions at the
// start of each outer iteration. R_e = p1 - p2 + p3 - p4, the regularisation
// the paper adds for noisy inputs, keeps the triangles' shapes while beta is
// small. The parameter rule: lambda = 0.02 lbar^2 gammabar and alpha0 =
// 0.1 gammabar, lbar the mean edge and gammabar the mean dihedral angle
// (radians, between adjacent face normals) of the mesh at the first step,
// kept for later ones. One step is the whole minimisation; boundary edges and
// edges of a zero-area triangle carry no term; every vertex may move.
struct L0Params {
  // lambda in units of the paper's rule 0.02 lbar^2 gammabar, > 0. 8, not 1:
  // at 1 our D keeps far too many edges (13,430 of 19,419 on the shared
  // Fandisk0.3 pair, theta 25.3 degrees against 28.4 for the input), so our D
  // is probably scaled unlike the paper's. theta at 1 / 4 / 8 / 16: Fandisk0.3
  // 25.3 / 6.7 / 2.36 / 2.42; fandisk at 0.2 mean edges of bmd noise 14.8 /
  // 2.16 / 1.71 / 1.98; Bunny0.2 17.3 / 7.5 / 7.6 / 8.3 (docs/performance.md).
  double lambda_scale = 8;
  double alpha_scale = 1;   // alpha0 in units of 0.1 gammabar, >= 0 (0: no regularisation)
  double beta0 = 1e-3;      // > 0, no unit
  double beta_max = 1e3;    // > beta0
  double kappa = 1.41421356237309505;  // sqrt(2): beta's growth per outer iteration, > 1
  int threads = 0;          // the delta update only; the solve runs on the calling thread
};

struct L0Stats : SmoothingStats {
  int outer_iterations = 0;
  std::size_t edges = 0;           // interior edges with a D term
  std::size_t feature_edges = 0;   // with delta != 0 at the end: what the minimisation kept sharp
  double lambda = 0;               // model units squared, as used
  double mean_dihedral_deg = 0;    // gammabar, as used
  long solver_iterations = 0;      // conjugate gradient iterations, all solves
  // The energy at each outer iteration's alpha, beta and D, after its delta
  // update and after its position solve: the solve never raises it.
  std::vector<double> energy_before_solve, energy_after_solve;
};

L0Stats l0_denoise(Mesh& mesh, const L0Params& params = {}, int iterations = 1, const ProgressFn& progress = {});

class L0Minimizer {
 public:
  explicit L0Minimizer(const Mesh& mesh);
  ~L0Minimizer();
  L0Minimizer(L0Minimizer&&) noexcept;
  L0Minimizer& operator=(L0Minimizer&&) noexcept;
  // Progress: one share per outer iteration. Throws InvalidMesh, leaving the
  // mesh unchanged, when a solve does not converge or the result is not finite.
  L0Stats step(Mesh& mesh, const L0Params& params = {}, const ProgressFn& progress = {});

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bmd
