// Choosing without a reference: every registry method over its small
// search grid (methods.h, MethodInfo::search_grid) and over iterations,
// ranked by the reference-free estimate (reference_free.h) against the
// mesh's own noise level (noise_level.h). What `bmd denoise --auto`, `bmd
// sweep` without --reference and the viewer's Suggest run.
//
// Each candidate steps from the input until its estimate has risen for
// `patience` steps or `max_iterations` is reached; its best iteration is the
// estimate's minimum. Candidates run in parallel, each on its own copy of the
// mesh and one thread, so the ranking is the same for any thread count; ties
// keep the registry's order.
#pragma once

#include "methods.h"
#include "noise_level.h"
#include "progress.h"

#include <string>
#include <vector>

namespace bmd {

struct AutoParams {
  int max_iterations = 12;  // per candidate, >= 1 (methods whose steps are whole schemes stop sooner: search_iterations)
  int patience = 2;         // steps above the minimum before a candidate stops, >= 1
  double noise_sigma = 0;   // model units; 0 = estimated from the mesh (noise_level.h)
  int threads = 0;          // candidates in parallel; 0 = all hardware threads
};

struct AutoCandidate {
  MethodSettings settings;
  int iterations = 0;     // the estimate's minimum (0 = the input itself)
  double estimate = 0;    // model units
  std::string label;      // "normal-bilateral sigma-normal=0.35 normal-iterations=20"
};

struct AutoResult {
  NoiseLevel noise;  // what the estimate compared against (only sigma and mean_edge when given)
  std::vector<AutoCandidate> ranked;      // best first
  std::vector<std::string> failed;        // settings whose method could not run here, with the reason
};

// Throws InvalidMesh when the mesh shows no noise level (no faces, or no
// patch to fit), Cancelled when `progress` returns false.
AutoResult auto_choose(const Mesh& mesh, const AutoParams& params = {}, const ProgressFn& progress = {});

}  // namespace bmd
