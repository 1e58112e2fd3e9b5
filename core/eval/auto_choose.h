// Choosing without a reference: every registry method over its small
// search grid (methods.h, MethodInfo::search_grid) and over iterations,
// against the mesh's own noise RMS (noise_level.h). What `bmd denoise
// --auto` and the viewer's Suggest run.
//
// Each candidate steps from the input until the reference-free estimate
// (reference_free.h) has risen for `patience` steps or `max_iterations` is
// reached; its iteration is the estimate's minimum, where that estimate is
// measured to sit within a step of theta's. The candidates are then ranked at
// that iteration, on one scale across methods, where the white/smooth split
// cannot rank (docs/choosing-without-reference.md has the measurements): by
// the recorrupted-to-recorrupted score of their face normals (recorrupted.h),
// with the impulses repaired in its comparison copy when the noise is
// heavy-tailed (the noise RMS above 1.1 times the robust level), and its
// added noise in every direction when the vertices are jittered within the
// surface about as much as across it (kIsotropicRatio). The score
// runs each candidate once more. Candidates run in parallel, each
// on its own copies of the mesh and one thread (those confirmed on the whole
// mesh one at a time, each step on every thread), so the ranking is the same
// for any thread count; ties keep the registry's order.
#pragma once

#include "../methods/methods.h"
#include "../noise_level.h"
#include "recorrupted.h"
#include "../progress.h"

#include <cstddef>
#include <string>
#include <vector>

namespace bmd {

// The smallest search sample: smaller patches have too few faces away from
// their cut to tell candidates apart.
inline constexpr std::size_t kMinSearchVertices = 1000;

struct AutoParams {
  int max_iterations = 12;  // per candidate, >= 1 (methods whose steps are whole schemes stop sooner: search_iterations)
  int patience = 2;         // steps above the minimum before a candidate stops, >= 1
  // Model units; 0 = the mesh's noise RMS (noise_level.h). A level given here
  // has no robust part to tell heavy tails by: the Gaussian model ranks.
  double noise_sigma = 0;
  double alpha = 0.5;       // the recorrupted pair's alpha (recorrupted.h), > 0
  // Above this many vertices (>= kMinSearchVertices) the grid runs on a sample
  // (search_sample) of this many scored vertices, with a margin around them
  // (4,369 more at 557K), and the best `confirm` candidates (0: none) run again on the
  // whole mesh, one at a time on every thread, which ranks them (and stops
  // them again). `bmd denoise --auto` on the 557K-vertex benchmark bunny
  // (bmd-bench --write-mesh), 2 threads, takes 21.5 s in all with these
  // defaults on a VM at half speed. Confirming three makes the choice the
  // whole mesh's on 35 of the benchmark's 38 pairs searched on a 4,000-vertex
  // sample (28 without), but takes 173 s there (guided filtering, among the
  // three, is stepped on the whole mesh until its estimate rises): past the
  // minute a choice should take, so it is off unless asked for
  // (`--auto-confirm`; docs/choosing-without-reference.md).
  std::size_t search_vertices = 40000;
  int confirm = 0;  // >= 0
  // A vertex (>= 0; -1: none), for a choice made where the user points (the
  // viewer's pick): the grid runs on one patch of about `around_vertices`
  // (>= kMinSearchVertices) grown from it, with the same unscored margin,
  // instead of patches spread over the mesh; the whole mesh when it has no
  // more vertices than that. The choice then applies to the whole mesh, as
  // any choice does, so a patch of smooth surface only asks for smoothing.
  int around = -1;
  std::size_t around_vertices = 10000;
  int threads = 0;          // candidates in parallel (confirmed ones: each step's threads); 0 = all hardware threads
};

struct AutoCandidate {
  MethodSettings settings;
  int iterations = 0;     // the estimate's minimum (0 = the input itself)
  double estimate = 0;    // model units: the reference-free estimate there
  // What the ranking sorts by, there: the recorrupted score (mean squared
  // difference of unit face normals from their targets, dimensionless, >= 0;
  // recorrupted.h).
  double score = 0;
  bool on_sample = false; // measured on the search sample only (not confirmed on the whole mesh)
  std::string label;      // "normal-bilateral sigma-normal=0.35 normal-iterations=20"
};

// Above how many vertices auto_choose searches a sample (around_vertices
// when `around` is set, else search_vertices): where `confirm` counts.
inline std::size_t sampled_above(const AutoParams& p) {
  return p.around >= 0 ? p.around_vertices : p.search_vertices;
}

// The score's noise model for this noise: with impulses when the RMS is
// above 1.1 times the robust level (heavy tails), Gaussian otherwise.
NoiseModel ranking_for(const NoiseLevel& noise);
// The level of the noise the score adds along the normals (model units): the
// robust level with impulses (they are repaired, not added), the RMS otherwise.
double added_noise_level(const NoiseLevel& noise, NoiseModel model);

// The noise counts as isotropic, and the score adds it in every direction at
// the normal level, when the tangential level (tangential_noise.h) is at least
// this fraction of that level; below, along the normals only. The benchmark's
// Gaussian pairs (noise along the normals) read 0.18 to 0.67 times their
// level, but for the cow and the rocker arm at 0.1 mean edges (0.80 and 1.25:
// their own sampling reads 0.12 and 0.14 mean edges); with
// `bmd noise --direction random`, 0.81 to 2.4 times. A model choice between
// the two, and the wrong model costs either way: adding the noise in every
// direction to the 38 pairs of noise along the normals took them from 29
// within 1.10 of the oracle to 24; adding it along the normals to 18 pairs
// of random-direction noise left 6 of them within (13 in every direction;
// docs/choosing-without-reference.md, "Noise in every direction").
inline constexpr double kIsotropicRatio = 0.75;

// Whether the score adds its noise in every direction: the tangential level
// (model units) against the level it adds (added_noise_level). Never when
// that level is 0 (impulses on a noiseless bulk).
inline bool isotropic_noise(double tangential, const NoiseLevel& noise, NoiseModel model) {
  const double added = added_noise_level(noise, model);
  return added > 0 && tangential >= kIsotropicRatio * added;
}

struct AutoResult {
  NoiseLevel noise;  // what the estimates compared against: noise.rms (only sigma, rms and mean_edge when given)
  NoiseModel ranking = NoiseModel::Gaussian;  // the score's noise model
  double tangential = 0;   // model units: the tangential noise level (tangential_noise.h) of what was searched (the sample's)
  bool isotropic = false;  // the score's added noise in every direction (kIsotropicRatio), else along the normals
                           // (never when that noise is 0: impulses on a noiseless bulk)
  std::vector<AutoCandidate> ranked;      // best first
  std::vector<std::string> failed;        // settings whose method could not run here, with the reason
  std::size_t sample_vertices = 0;        // the search sample's scored vertices, 0 when the whole mesh was searched
  std::size_t sample_margin = 0;          // the sample's vertices around them, not scored
  int around = -1;                        // the vertex the sample was grown from (AutoParams::around), -1: patches over the mesh
};

// A search sample: patches of a mesh, as a mesh of their own, and which of
// its vertices count.
struct SearchSample {
  Mesh mesh;
  // Per vertex of `mesh`: 1 in a patch's core, 0 in the margin of `margin`
  // rings grown around the cores. The cut is the sample's boundary, which
  // the methods keep fixed, so near it no candidate can remove noise; the
  // margin keeps that out of the estimate and the score, which count the
  // cores only (the mesh's own boundary stays in them). Empty: all count.
  std::vector<char> scored;
  std::size_t scored_vertices = 0;
};

// About `vertices` vertices of `mesh` in `patches` patches grown over the
// 1-ring from evenly spaced centres (from `around` alone when it is >= 0: one
// patch), each then grown by `margin` rings that are not scored, with the
// faces among them. The mesh itself (scored empty) when it has no more
// vertices than that.
SearchSample search_sample(const Mesh& mesh, std::size_t vertices, int patches = 8, int margin = 2, int around = -1);

// The ranking: the confirmed candidates first (all of them when the whole
// mesh was searched), then the others by their rank on the sample. Throws
// InvalidMesh when the mesh shows no noise level (no faces, or no patch to
// fit), Cancelled when `progress` returns false.
AutoResult auto_choose(const Mesh& mesh, const AutoParams& params = {}, const ProgressFn& progress = {});

}  // namespace bmd
