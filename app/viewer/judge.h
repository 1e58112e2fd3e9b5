// Judging a pane's result while it is chosen: against a reference
// mesh when one is loaded (core/evaluate.h), and without one by the noise
// probe (the pick's sigma_s measured again, core/probe.h), the
// self-intersection count (core/self_intersections.h) and the volume. GL-free;
// runs on the workers.
#pragma once

#include "core/eval/evaluate.h"
#include "core/eval/iteration_record.h"
#include "core/mesh.h"
#include "core/eval/probe.h"
#include "core/eval/reference_free.h"
#include "core/eval/self_intersections.h"
#include "core/eval/stop_rule.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace bmd::viewer {

// A finder the judging jobs take turns with (it caches per connectivity).
struct SharedSelfIntersectionFinder {
  std::mutex mutex;
  SelfIntersectionFinder finder;
};

// What an evaluation needs; immutable once handed to a worker.
struct JudgeContext {
  std::shared_ptr<const Evaluator> evaluator;  // null: no reference
  std::optional<ProbePoint> probe;             // the pick, when there is one
  bool self_intersections = true;
  std::shared_ptr<SharedSelfIntersectionFinder> finder;  // null: a finder of its own
  double volume0 = 0;  // of the mesh as loaded: the volume ratio without a reference
  // The reference-free estimate against the mesh as loaded (null: off).
  std::shared_ptr<const ReferenceFreeEstimator> estimator;
};

struct Judgement {
  IterationRecord record;
  std::vector<std::uint8_t> intersecting_faces;  // per face, when counted
  std::vector<float> face_error_deg;             // per face, with a reference of the same connectivity
};

// The record of `mesh` at `iteration` (max_displacement and ms come from the
// step, NaN for iteration 0).
Judgement judge(const Mesh& mesh, const JudgeContext& ctx, int iteration, double max_displacement, double ms);

// Per vertex, the mean of the adjacent faces' values that are not NaN (NaN
// when none): per-face errors drawn on a per-vertex renderer.
std::vector<float> face_values_to_vertices(const Mesh& mesh, const std::vector<float>& per_face);

}  // namespace bmd::viewer
