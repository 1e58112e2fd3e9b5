// How much noise a mesh carries, measured on the mesh alone (no reference
// mesh): what a user with one scan needs to set sigma_s, and what the
// reference-free estimate (reference_free.h) compares against.
//
// Model. Each vertex is a point of a smooth surface moved along the surface
// normal by independent zero-mean noise of one standard deviation sigma over
// the whole mesh (what add_noise does, and the noise of the Fandisk benchmark
// pair). Within a few mean edges a smooth surface is, to second order, a
// quadric height field over its tangent plane, so the residuals of a
// least-squares fit of
//   h = a x^2 + b xy + c y^2 + d x + e y + f
// over the patch's PCA plane are the noise, not the curvature. With k vertices
// and 6 fitted terms, RSS / sigma^2 follows chi-square with k - 6 degrees of
// freedom for Gaussian noise (so RSS / (k - 6) is sigma^2 on average).
//
// The whole-mesh estimate fits such a quadric in up to max_patches patches
// and combines them robustly. A patch is the vertices within the patch radius
// of a centre vertex in the tangent plane (the PCA plane of what a ball of 1.5
// radii reaches over edges, grown as estimate.h grows the paper's pick): a
// cylinder, since a ball would cut off the vertices the noise moved furthest
// and read the noise low (by 1.5 % at 0.3 mean edges). Each patch gives
// t = RSS / median(chi2_{k-6}) (the median by Wilson & Hilferty 1931), so the
// median of t over patches is sigma^2 whatever each patch's k, and it does not
// hang on the noise's kurtosis as a variance or a low quantile would
// (uniform or Laplace noise: within about 3 %). Patches across a sharp feature (a
// CAD crease) or detail the quadric cannot follow fit badly and lie above:
// those whose RSS exceeds the chi-square's 3-sigma (99.87 %) point at the
// current estimate are dropped and the median taken again, until none is
// dropped. Each pass lowers the bar, so this descends from a median that the
// features inflated (on the Fandisk most patches are such: the plain median
// reads 0.1 as 0.29) to the level of the patches that fit; clean ones lose
// 0.13 %, a negligible bias. The idea, a robust scale over residuals of
// local fits, is Donoho & Johnstone's noise level from wavelet residuals
// (Biometrika 1994) carried over to polynomial surface fits (Cazals & Pouget,
// SGP 2003, fit such jets for differential quantities).
//
// The quadric only selects. The bar lets through detail of up to about 0.9
// sigma^2 per degree of freedom (at 40 vertices the chi-square's 3-sigma point
// is 1.9 times its median), and on organic shapes most kept patches
// carry some (their clean residuals are a few times sigma^2 at the median):
// read from the quadric, the level was 7 to 24 % high on the bunny, spot,
// homer and rocker arm with noise (docs/choosing-without-reference.md). So
// the level is the median, over the kept patches, of the same t from a cubic
// jet over the same vertices (10 terms, k - 10 degrees of freedom), which
// follows a third order of that detail, with its residuals measured along the
// surface's normal rather than as heights (noise along the normal lies
// 1 / cos above a surface sloping by that angle from the patch's plane; the
// slope is the quadric's, as a cubic's gradient near the rim follows the
// noise). On a plane or sphere the level moves by under 1 % (0.5 to 0.7 %
// low on average over seeds and levels, where the quadric read within
// 0.5 %); on the benchmark's Gaussian pairs the median reading goes from 1.16
// to 1.04 times the truth.
//
// Units. `sigma` is in model units. `sigma_edges` = sigma / mean_edge, with
// mean_edge = mean_edge_length(mesh) of the mesh as given, noise included:
// the length the filter resolves its defaults against (bilateral.h), so
// sigma_edges can be used as a sigma_s in mean edges directly. Noise lengthens
// edges (|e|^2 grows by 2 sigma^2 on average), so relative to the mean edge of
// the clean surface the same sigma is larger: 0.3 clean edges reads as about
// 0.28 noisy edges. Compare model units when the clean mesh is known
// (NoiseStats::sigma_model).
//
// Assumptions and limits: the noise is independent between vertices and of one
// level everywhere; detail smaller than the patch (a few mean edges) counts as
// noise; sharp features are kept out by the rejection, not by a feature
// detector, so a mesh made mostly of features and fine detail reads high
// (Fandisk with noise: -2.5 to +1.5 %, the bundled pair +3 %, with about 40 %
// of the patches kept); jitter of the vertices within the surface is not
// measured here (tangential_noise.h measures it).
#pragma once

#include "filter/estimate.h"
#include "mesh.h"

#include <cstddef>
#include <optional>

namespace bmd {

// Fewest vertices for a patch of the whole-mesh estimate: the cubic's 10 terms
// and at least 4 degrees of freedom, where the Wilson-Hilferty median is still
// within 1 %.
inline constexpr std::size_t kNoisePatchMinVertices = 14;

// A default-constructed NoiseLevelParams{} is valid.
struct NoiseLevelParams {
  // Patch radius, in mean edges (> 0). 3 holds about 37 vertices on a
  // regular mesh: 27 degrees of freedom over the cubic's 10 terms, so one
  // patch gives sigma to about 14 % and the median of thousands to under 1 %.
  // Measured (seeds 1..5, noise 0.1 to 0.3): the Fandisk at 2 +3 % on average
  // (a crease still hides in some patches; up to +9 %), at 3 -2.5 to +1.5 %,
  // at 4 -2.4 to +0.7 %; a plane and the sphere of 10K vertices -3.4 to +0.8 %
  // at 2, -1.9 to +0.5 % at 3. At 2 a regular grid holds 13 vertices in a
  // patch, under the 14 a patch needs (kNoisePatchMinVertices): a clean regular
  // mesh then reads NaN.
  double patch_radius_edges = 3.0;
  // Patch centres (>= 1): evenly spaced indices among the vertices that belong
  // to a face (all of them when there are fewer), not random, so the result
  // is a function of the mesh alone.
  int max_patches = 4000;
  int threads = 0;  // 0 = all hardware threads; the result is identical for any count (>= 0)
};

struct NoiseLevel {
  double sigma = 0;        // model units: standard deviation of the noise along the normal
  double sigma_edges = 0;  // the same in mean edges of this mesh (sigma / mean_edge)
  std::size_t patches = 0;       // centres sampled
  std::size_t patches_used = 0;  // patches whose fit entered the final median (too small and degenerate
                                 // patches, and those rejected as across a feature, left out)
  double mean_edge = 0;          // mean_edge_length(mesh), model units
  // The noise's RMS, model units (>= sigma): sigma measures the Gaussian bulk
  // robustly and so reads impulsive noise (a few vertices moved far) as
  // almost none; rms counts the impulses' energy too, which is what the
  // reference-free estimate needs (the energy a result should remove). Each
  // patch that fits at sigma once the residuals beyond 4 sigma are set aside
  // (at most 30 % of its vertices: more is a feature) gives RSS / (k - 10) of
  // all its residuals against that fit (the cubic jet, residuals along the
  // normal, as sigma's); rms is the root of their median, and at least sigma.
  // For Gaussian noise rms ~ sigma.
  double rms = 0;
  double rms_edges = 0;
};

// The whole mesh: the robust combination of local fits above. sigma and
// sigma_edges are NaN when no patch could be fitted (every patch under
// kNoisePatchMinVertices vertices: a very coarse mesh or a small radius). Throws InvalidMesh for a
// mesh without faces or without an edge of non-zero length, InvalidArgument
// for parameters out of range.
NoiseLevel estimate_noise_level(const Mesh& mesh, const NoiseLevelParams& params = {});
// The same where no level is an answer, not an error (what the reports, the
// sweep and the viewer show): nullopt for a mesh without faces or edge
// lengths, and when no patch could be fitted.
std::optional<NoiseLevel> measured_noise_level(const Mesh& mesh, const NoiseLevelParams& params = {});

struct PickNoiseLevel {
  double sigma = 0;    // model units: robust standard deviation of the residuals (see pick_noise_level)
  double std_dev = 0;  // model units: sqrt(RSS / degrees of freedom), the plain (non-robust) one
  std::size_t vertices = 0;   // the pick's vertices
  bool few_vertices = false;  // under 8: too few for the quadric; see pick_noise_level
};

// The paper's pick (estimate_parameters: the vertices within its radius): the
// noise there, from the k residuals of a quadric height field fitted over the
// PCA plane of the pick's vertices. std_dev: all of them. sigma: clip and
// refit, i.e. the vertices whose residual lies further than 4 robust sigmas
// from the residuals' median are dropped and the fit redone, until none is
// dropped; the robust sigma is the MAD (Hampel 1974) times 1.4826 (its
// Gaussian consistency factor), times sqrt(k / (k - 6)) (least-squares
// residuals fall short of the noise by that on average), times k / (k - 0.8)
// (the MAD's small-sample bias, Croux & Rousseeuw 1992); the last fit's
// residuals give sigma as std_dev does. So a few wild vertices neither count
// nor bend the fit, yet sigma scatters no more than std_dev: the MAD alone
// would scatter 20 % where this does 12 %. One pick has few vertices (about
// 37 at a radius of 3 mean edges), so it measures sigma only to about 12 %
// (one pick in four is off by more than 15 %); the whole-mesh estimate is far
// steadier. The pick's ball cuts off the vertices the noise moved furthest,
// so both read about 2 % low at 0.3 mean edges. With 4 to 7 vertices a plane
// is fitted instead (3 terms) and few_vertices is set; with fewer, sigma =
// std_dev = 0 and few_vertices is set. Throws InvalidArgument for a vertex
// index out of range.
PickNoiseLevel pick_noise_level(const Mesh& mesh, const EstimatedParams& pick);

}  // namespace bmd
