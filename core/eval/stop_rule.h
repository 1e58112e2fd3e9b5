// When to stop stepping, from the records so far: shared by `bmd denoise
// --stop-when` and the viewer's Play / Run N.
#pragma once

#include "iteration_record.h"

#include <optional>
#include <span>
#include <string>

namespace bmd {

struct StopRule {
  // Stop when the self-intersection count rises above the fewest seen so far
  // (noise may make some at iteration 0; the filter's failure makes new ones).
  bool on_self_intersections = false;
  // > 0: stop when the probe fell by less than this fraction of its previous
  // value in the last step (0.05 = less than 5 %), or rose.
  double probe_relative_change = 0;
  // Stop when theta (against a reference) rose in the last step.
  bool theta_past_minimum = false;

  // > 0: stop when the reference-free estimate (reference_free.h) has stayed
  // above its minimum for this many steps; keep the iteration of the minimum.
  int estimate_patience = 0;
  bool any() const {
    return on_self_intersections || probe_relative_change > 0 || theta_past_minimum || estimate_patience > 0;
  }
};

struct StopReason {
  int stopped_at = 0;      // the iteration whose record triggered the rule
  int keep_iteration = 0;  // the iteration to go back to (the last good one)
  std::string text;        // for a status line: "stopped after iteration 4: theta rose from 9.6 to 11.5 degrees (best: iteration 3)"
};

// Looks at the last record against the earlier ones (records in iteration
// order, records[0] = iteration 0). nullopt: go on. The first rule that fires,
// in the order self-intersections, theta, estimate, probe. The probe and the
// estimate keep the iteration of their minimum, which may lie several steps
// back.
std::optional<StopReason> should_stop(const StopRule& rule, std::span<const IterationRecord> records);

// Parses the CLI's --stop-when list: "self-intersections", "theta",
// "probe:FRACTION" (e.g. probe:0.05), "estimate" (patience 2) or
// "estimate:STEPS", comma-separated. Throws InvalidArgument
// naming the bad item.
StopRule parse_stop_rule(const std::string& text);

}  // namespace bmd
