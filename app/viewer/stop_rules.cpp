// Play and Run N stop by themselves: the chosen stop rule on the pane's
// records, and the way back to the iteration it keeps.
#include "viewer.h"

namespace bmd::viewer {

// Play and Run N stop by themselves when the chosen rule fires on the pane's
// records, and go back to the iteration the rule keeps (undoable).
void Viewer::apply_stop_rule(PaneId pane) {
  // Steps of Play or Run N, the last one of a Run included.
  if (!s_.work.auto_step || pane != s_.doc.active()) return;
  StopRule rule;
  if (s_.work.scripted_rule) {
    rule = *s_.work.scripted_rule;
  } else {
    rule.on_self_intersections = s_.judge.stop_on_self_intersections && s_.judge.self_intersections;
    rule.probe_relative_change = s_.judge.stop_on_probe ? double(s_.judge.probe_change) : 0.0;
    rule.theta_past_minimum = s_.judge.stop_on_theta && s_.judge.evaluator != nullptr;
    if (s_.judge.stop_on_estimate && !s_.judge.evaluator && s_.judge.estimator)
      rule.estimate_patience = s_.judge.estimate_patience;
  }
  if (!rule.any()) return;
  const auto recs = s_.doc.records(pane);
  auto why = should_stop(rule, recs);
  if (!why) return;
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  go_to_iteration(why->keep_iteration);
  set_status(why->text + (s_.doc.iteration() == why->keep_iteration
                              ? " · showing iteration " + std::to_string(why->keep_iteration) + " (Redo: the later ones)"
                              : ""));
}

bool Viewer::go_to_iteration(int target) {
  if (s_.work.job) return false;
  // Not across a Flip orientation entry: going to an iteration must not turn
  // the faces round (the pinned state below still reaches it).
  while (s_.doc.iteration() > target && s_.doc.undo_depth() > 0 && !s_.doc.undo_is_flip())
    if (!s_.doc.undo()) break;
  while (s_.doc.iteration() < target && s_.doc.redo_depth() > 0 && !s_.doc.redo_is_flip())
    if (!s_.doc.redo()) break;
  // Beyond the undo budget the best state is still pinned.
  const auto& pin = s_.doc.pinned(s_.doc.active());
  if (s_.doc.iteration() != target && pin && pin->state.iteration == target) s_.doc.restore_pinned();
  sync_document();
  return s_.doc.iteration() == target;
}

}  // namespace bmd::viewer
