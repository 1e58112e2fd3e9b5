// Commands: what the panel, the menu and the keys ask of the document (open,
// step, undo, redo, reset, save, quit), the jobs that carry them out, and the
// view state that follows the document (colours, highlight, recent files).
#include "viewer.h"

#include "colormap.h"
#include "command_line.h"
#include "state_dump.h"

#include "heap_trim.h"

#include "core/errors.h"
#include "core/noise_level.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace bmd::viewer {

namespace {

std::filesystem::path recent_file() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path base = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".config" : "");
  if (base.empty()) return {};
  return base / "bmd-studio" / "recent.txt";
}

}  // namespace

void Viewer::poll_job() {
  WorkState& w = s_.work;
  if (w.job && w.job->kind() == Job::Kind::Step && !w.step_geometry_shown && w.job->geometry_ready()) {
    w.step_geometry_shown = true;
    w.job_finished = true;  // draw it now
    apply_step_geometry(w.job->pane(), std::move(*w.job->step_geometry));
  }
  if (w.job && w.job->done()) {
    w.job_finished = true;
    std::unique_ptr<Job> job = std::move(w.job);
    job->join();
    // A step that failed put its pane's positions back: readable again.
    if (job->kind() == Job::Kind::Step) s_.doc.end_step(job->pane());
    // What the job freed (a load's temporaries, a step's old arrays) back to
    // the OS, from this thread's heap too, where its results were adopted.
    if (job->kind() == Job::Kind::Load || job->kind() == Job::Kind::Step) app::release_freed_memory();
    if (!job->error.empty()) {
      w.playing = false;
      w.run_remaining = 0;
      if (job->kind() == Job::Kind::Reference) {
        // A reference that fails to load changes nothing else.
        set_status("Reference not loaded: " + job->error, true);
        if (!job->cancelled) {
          s_.dialog.error_message = "Could not load the reference.\n\n" + job->error;
          s_.dialog.popup_to_open = "Error";
        }
        if (scripted_) {
          s_.script.exit_code = 1;
          s_.quit = true;
        }
      } else if (job->kind() == Job::Kind::Evaluate) {
        set_status("Judging failed: " + job->error, true);
      } else if (job->kind() == Job::Kind::Suggest) {
        set_status(job->cancelled ? "Suggest cancelled; nothing changed" : "Suggest failed: " + job->error,
                   !job->cancelled);
      } else if (job->kind() == Job::Kind::Load && job->cancelled) {
        set_status(s_.doc.has_mesh() ? "Open cancelled; kept the current mesh" : "Open cancelled");
      } else if (job->kind() == Job::Kind::Load) {
        set_status("Open failed: " + job->error + (s_.doc.has_mesh() ? " (kept the current mesh)" : ""), true);
        s_.dialog.error_message = "Could not open the mesh.\n\n" + job->error;
        s_.dialog.popup_to_open = "Error";
        if (scripted_) {
          s_.script.exit_code = 1;
          s_.quit = true;
        }
      } else if (job->cancelled) {
        set_status("Step cancelled; the mesh is unchanged");
      } else {
        set_status("Step failed: " + job->error, true);
        if (scripted_) {
          s_.script.exit_code = 1;
          s_.quit = true;
        }
      }
    } else if (job->load_result) {
      apply_load(std::move(*job->load_result));
    } else if (job->suggestion) {
      apply_suggestion(std::move(*job->suggestion));
    } else if (job->reference_result) {
      s_.judge.evaluator = std::move(job->reference_result);
      s_.judge.reference_path = job->reference_path;
      s_.judge.notes = std::move(job->reference_notes);
      s_.doc.clear_judgements();  // measured against another reference (or none) until now
      std::string msg = "Reference " + s_.judge.reference_path.filename().string();
      for (const auto& n : s_.judge.notes) msg += "; " + n;
      set_status(msg);
    } else if (job->kind() == Job::Kind::Evaluate && job->judgement) {
      s_.doc.set_judgement(job->pane(), job->judged_iteration, s_.judge.evaluating_hash, std::move(*job->judgement));
      sync_document();
    } else if (job->step_curvature) {
      apply_step_curvature(job->pane(), std::move(*job->step_curvature));  // its geometry came first
      if (job->judgement) {
        s_.doc.set_judgement(job->pane(), job->judged_iteration, s_.doc.pane(job->pane()).positions_hash,
                             std::move(*job->judgement));
        sync_document();
        apply_stop_rule(job->pane());
      }
    }
    w.step_geometry_shown = false;
  }
  // The frame benchmark times each step alone: the next one waits until the
  // frame showing this one is drawn (otherwise they overlap, as Run N does).
  // The first one waits until the view is drawn and cached, as it is by the
  // time a person presses Space.
  const bool first_unsettled =
      s_.doc.iteration() == 0 && !renderer_->scene_cache_valid() && s_.frame < s_.load_frame + 30;
  const bool bench_hold =
      opt_.bench_frames > 0 && (s_.script.step_frame_t0 >= 0 || s_.script.overlay_frame_t0 >= 0 || first_unsettled);
  if (!w.job && s_.doc.has_mesh() && w.playing && w.play_steps >= s_.judge.play_cap) {
    w.playing = false;
    set_status("Play stopped after " + std::to_string(w.play_steps) + " steps, its cap (Judge tab)");
  }
  if (!w.job && s_.doc.has_mesh() && (w.playing || w.run_remaining > 0) && !bench_hold) {
    if (w.run_remaining > 0) --w.run_remaining;
    else ++w.play_steps;
    if (!start_step(true)) {
      w.playing = false;
      w.run_remaining = 0;
    }
  }
  maybe_start_judging();
}

std::shared_ptr<const JudgeContext> Viewer::judge_context() const {
  if (!s_.doc.has_mesh()) return nullptr;
  auto ctx = std::make_shared<JudgeContext>();
  ctx->evaluator = s_.judge.evaluator;
  ctx->self_intersections = s_.judge.self_intersections;
  ctx->finder = s_.judge.finder;
  ctx->volume0 = s_.doc.volume0();
  ctx->estimator = s_.judge.estimator;
  if (s_.pick.centre && s_.pick.radius > 0 && !s_.pick.dragging) {
    ProbePoint pp;
    pp.face = s_.pick.centre->face;  // -1 for --pick VERTEX: then the vertex
    pp.vertex = s_.pick.nearest_corner;
    const glm::dvec3& b = s_.pick.centre->bary;
    pp.barycentric = Vec3(b.x, b.y, b.z);
    pp.radius = s_.pick.radius;
    ctx->probe = pp;
  }
  if (!ctx->evaluator && !ctx->probe && !ctx->self_intersections && !ctx->estimator) return nullptr;
  return ctx;
}

// An idle viewer judges what has no record yet (the mesh just loaded, a new
// reference, a state reached by undo across a dropped branch), one pane at a
// time, off the frame loop.
void Viewer::maybe_start_judging() {
  WorkState& w = s_.work;
  if (w.job || w.playing || w.run_remaining > 0 || !s_.doc.has_mesh() || opt_.bench_frames > 0) return;
  auto ctx = judge_context();
  if (!ctx) return;
  const bool overlays = s_.view.overlay == OverlayKind::NormalError || s_.view.overlay == OverlayKind::SelfIntersections;
  for (Slot sl : {s_.doc.active(), s_.doc.active() == Slot::Before ? Slot::After : Slot::Before}) {
    if (!s_.doc.needs_judgement(sl, overlays)) continue;
    const Pane& p = s_.doc.pane(sl);
    s_.judge.evaluating_hash = p.positions_hash;
    w.job = Job::evaluate(p.current, ctx, p.iteration, sl);
    w.job_started = glfwGetTime();
    return;
  }
}

void Viewer::start_reference(const std::filesystem::path& path) {
  if (!s_.doc.has_mesh()) return set_status("Open a mesh first, then its reference");
  if (s_.work.job) return set_status("Busy: wait for the current job");
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  s_.work.job = Job::reference(path, s_.doc.pane(s_.doc.active()).current);
  s_.work.job_started = glfwGetTime();
  set_status("Loading reference " + path.string() + " ...");
}

// Play and Run N stop by themselves when the chosen rule fires on the pane's
// records, and go back to the iteration the rule keeps (undoable).
void Viewer::apply_stop_rule(Slot pane) {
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
  while (s_.doc.iteration() > target && s_.doc.undo_depth() > 0) s_.doc.undo();
  while (s_.doc.iteration() < target && s_.doc.redo_depth() > 0) s_.doc.redo();
  // Beyond the undo budget the best state is still pinned.
  const auto& pin = s_.doc.pinned(s_.doc.active());
  if (s_.doc.iteration() != target && pin && pin->state.iteration == target) s_.doc.restore_pinned();
  sync_document();
  return s_.doc.iteration() == target;
}

void Viewer::start_load(const std::filesystem::path& path) {
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  s_.work.job.reset();  // a running step is cancelled: its result is for the old mesh
  if (benchmark_.rss_before_load == 0) benchmark_.rss_before_load = sample_memory().rss;
  s_.work.job = Job::load(path);
  s_.work.job_started = glfwGetTime();
  set_status("Loading " + path.string() + " ...");
}

void Viewer::apply_load(LoadResult&& r) {
  benchmark_.load_memory = std::move(r.memory);
  s_.doc.adopt(std::move(r));
  // A reference belongs to the mesh it was loaded for.
  const bool had_reference = s_.judge.evaluator != nullptr;
  s_.judge.evaluator.reset();
  s_.judge.notes.clear();
  // On by default where a count stays near a third of a second per step
  // (557K vertices: 0.29-0.37 s on 2 threads with the finder kept across steps).
  s_.judge.self_intersections = s_.doc.original().n_vertices() <= 600000;
  // The reference-free estimate keeps the input's positions, normals and
  // 1-ring (~80 bytes per vertex): on by default up to 2M vertices.
  s_.judge.estimator.reset();
  s_.judge.suggestion.reset();
  if (s_.doc.original().n_vertices() <= 2000000 && s_.doc.original().n_faces() > 0) {
    // No noise level on this mesh (none measurable): no estimate.
    if (const auto nl = measured_noise_level(s_.doc.original()); nl && nl->rms > 0) {
      s_.judge.estimator = std::make_shared<const ReferenceFreeEstimator>(s_.doc.original(), nl->rms);
    }
  }
  s_.load_frame = s_.frame;
  s_.pick.centre.reset();
  s_.pick.end.reset();
  s_.pick.estimate.reset();
  s_.pick.dragging = false;
  s_.pick.radius = 0;
  s_.input.drag = DragMode::None;
  sync_document();
  // A three-quarter view from above reads shape better than looking down an axis.
  s_.view.camera.rotation = glm::angleAxis(glm::radians(-30.0), glm::dvec3(0, 1, 0)) *
                       glm::angleAxis(glm::radians(-20.0), glm::dvec3(1, 0, 0));
  fit_view();
  add_recent(s_.doc.path().string());
  std::string title = "bmd-studio — " + s_.doc.path().filename().string();
  glfwSetWindowTitle(window_, title.c_str());
  const LoadReport& rep = s_.doc.report();
  std::string msg = "Opened " + s_.doc.path().string() + ": " + std::to_string(s_.doc.current().n_vertices()) +
                    " vertices, " + std::to_string(s_.doc.current().n_faces()) + " faces";
  if (rep.polygons_triangulated)
    msg += ", " + std::to_string(rep.polygons_triangulated) + " polygons (filtered as triangles, saved as polygons)";
  if (rep.vertices_added_by_split) msg += ", " + std::to_string(rep.vertices_added_by_split) + " vertices split";
  if (had_reference) msg += " (the reference was for the previous mesh: cleared)";
  // Reconstructions are often wound the other way round: say why the mesh
  // shows its back-face tint from outside.
  if (s_.doc.volume0() < 0)
    msg += "; its faces are wound inward (volume < 0), so from outside they are back faces, tinted olive";
  set_status(msg);
  if (!opt_.reference.empty() && !s_.script.reference_started) {
    s_.script.reference_started = true;
    start_reference(opt_.reference);
  }
}

// What the document changed becomes what the view re-uploads and recolours.
void Viewer::sync_document() {
  DocumentChanges c = s_.doc.take_changes();
  if (c.mesh) {
    s_.scene.dirty_topology = true;
    set_highlight({});
    refit_curvature_range();
    return;
  }
  if (c.geometry[0]) s_.scene.dirty_before = true;
  if (c.geometry[1]) s_.scene.dirty_after = true;
  const bool judged_overlay = s_.view.overlay == OverlayKind::NormalError ||
                              s_.view.overlay == OverlayKind::SelfIntersections;
  const bool moved_overlay = s_.view.overlay == OverlayKind::Displacement;
  for (int i = 0; i < 2; ++i)
    if (c.curvature[i] || (judged_overlay && c.judged[i]) || (moved_overlay && c.geometry[i])) recolor_slot(Slot(i));
}

bool Viewer::start_step(bool automatic) {
  s_.work.auto_step = automatic;
  if (s_.work.job && s_.work.job->kind() == Job::Kind::Evaluate) {
    ++s_.work.run_remaining;  // after the judgement in progress
    return true;
  }
  if (!s_.doc.has_mesh() || s_.work.job) return false;
  std::string why;
  if (!s_.doc.can_step(why)) {
    set_status("Cannot step: " + why, true);
    return false;
  }
  // The filter's candidate lists (about 120 bytes per vertex) pay off over
  // a run of steps; on a big mesh a single step searches afresh, which is
  // also faster for that one step (bilateral.h, lists_pay_off).
  const bool more_steps_follow = s_.doc.original().n_vertices() <= kListsAlwaysUpTo || s_.work.playing ||
                                 lists_pay_off(s_.work.run_remaining + 1);
  MethodParams params;
  try {
    params = s_.doc.step_params();  // the method, and the region when one is enabled
  } catch (const Error& e) {
    set_status(std::string("Cannot step: ") + e.what(), true);
    s_.work.playing = false;
    s_.work.run_remaining = 0;
    return false;
  }
  s_.work.job = Job::step(s_.doc.step_mesh(), s_.doc.shared_original(), s_.doc.shared_topology(),
                          s_.doc.stepper(), params, s_.doc.iteration() + 1, s_.doc.active(), judge_context(),
                          more_steps_follow);
  s_.work.job_started = glfwGetTime();
  return true;
}

// The step's new shape: positions and normals. Its curvature (and colours)
// follow when the worker has them; until then the previous ones stay.
void Viewer::apply_step_geometry(Slot pane, StepResult&& r) {
  double ms = (glfwGetTime() - s_.work.job_started) * 1000.0;
  const MethodStepStats stats = r.stats;
  const std::size_t dropped_before = s_.doc.pane(pane).history_dropped;
  s_.doc.apply_step_geometry(pane, std::move(r));
  const Pane& p = s_.doc.pane(pane);
  sync_document();
  s_.script.step_frame_t0 = s_.script.overlay_frame_t0 = s_.work.job_started;
  s_.pick.show_marker = false;
  if (s_.pick.highlight_on) set_highlight({});
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s iteration %d: %zu vertices moved, max displacement %.3g, %.0f ms",
                pane == Slot::Before ? "A" : "B", s_.doc.iteration(pane), stats.vertices_moved, stats.max_displacement,
                ms);
  std::string msg = buf;
  if (s_.doc.last_step_too_large()) msg += ". Note: a vertex moved more than half of ρ (σs too large?)";
  // The history budget (document.h) says when it drops entries.
  if (p.history_dropped > dropped_before)
    msg += p.undo.empty() ? ". No undo: one step of this mesh is larger than the history budget ("
                              + std::to_string(s_.doc.budget().max_bytes >> 20) + " MB)"
                          : ". Undo history full: the oldest step was dropped";
  set_status(msg);
}

void Viewer::apply_step_curvature(Slot pane, std::vector<float>&& curvature) {
  s_.doc.apply_step_curvature(pane, std::move(curvature));
  sync_document();
  if (s_.script.overlay_frame_t0 >= 0) s_.script.overlay_pending = true;
}

void Viewer::undo() {
  if (s_.work.job) return set_status("Busy: wait for the step to finish");
  if (s_.doc.undo_depth() == 0) return set_status("Nothing to undo");
  s_.work.playing = false;
  s_.doc.undo();
  sync_document();
  set_status("Undo: back to iteration " + std::to_string(s_.doc.iteration()));
}

void Viewer::redo() {
  if (s_.work.job) return set_status("Busy: wait for the step to finish");
  if (s_.doc.redo_depth() == 0) return set_status("Nothing to redo");
  s_.doc.redo();
  sync_document();
  set_status("Redo: iteration " + std::to_string(s_.doc.iteration()));
}

void Viewer::reset_to_loaded() {
  if (s_.work.job) return set_status("Busy: wait for the step to finish");
  if (!s_.doc.reset()) return set_status("Already as loaded");
  s_.work.playing = false;
  sync_document();
  set_status("Reset to the mesh as loaded (undo brings the result back)");
}

void Viewer::start_suggest() {
  if (!s_.doc.has_mesh()) return set_status("Open a mesh first");
  if (s_.work.job) return set_status("Busy: wait for the current job");
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  s_.work.job = Job::suggest(s_.doc.shared_original());
  s_.work.job_started = glfwGetTime();
  set_status("Suggesting: every method over its grid, ranked by SURE (Esc cancels) ...");
}

// The choice becomes pane B's method and parameters, pane B goes back to the
// mesh as loaded (undoable), and Run is set to the chosen iterations.
void Viewer::apply_suggestion(AutoResult&& r) {
  const AutoCandidate& best = r.ranked.front();
  s_.doc.set_active(Slot::After);
  s_.doc.reset();
  MethodParams& m = s_.doc.method(Slot::After);
  m.choose(best.settings.name());
  s_.doc.default_parameters(Slot::After);
  apply_method_options(m, options_string(best.settings), s_.doc.mean_edge());
  s_.work.run_n = std::max(1, best.iterations);
  sync_document();
  char buf[160];
  std::snprintf(buf, sizeof buf, "Suggested for pane B: %s, %d iterations (SURE %.4f mean edges); press Run",
                best.label.c_str(), best.iterations, best.sure / s_.doc.mean_edge());
  set_status(buf);
  s_.judge.suggestion = std::move(r);
}

void Viewer::stop_work() {
  if (s_.work.job) s_.work.job->cancel();
  s_.work.playing = false;
  s_.work.run_remaining = 0;
}

std::string Viewer::reproduce_command() const {
  if (!s_.doc.has_mesh() || s_.doc.steps().empty()) return {};
  const std::filesystem::path& in = s_.doc.path();
  std::filesystem::path out = in.stem().string() + "-it" + std::to_string(s_.doc.iteration()) + ".ply";
  return denoise_command(in, s_.doc.steps(), s_.doc.mean_edge(), out, bmd_program());
}

void Viewer::swap_panes() {
  if (s_.work.job) return set_status("Busy: wait for the step to finish");
  s_.doc.swap_panes();
  sync_document();
  set_status("Swapped A and B");
}

void Viewer::choose_method(const MethodInfo* info) {
  if (s_.doc.iteration() == 0 || s_.work.job) {
    if (s_.work.job) return set_status("Busy: change the method once the step is done", true);
    s_.doc.method().method = info;
    return;
  }
  s_.dialog.pending_method = info;
  s_.dialog.popup_to_open = "Change method";
}

void Viewer::copy_command() {
  const std::string cmd = reproduce_command();
  if (cmd.empty()) return set_status("Iteration 0 is the mesh as loaded: no command to copy");
  ImGui::SetClipboardText(cmd.c_str());
  set_status("Copied: " + cmd);
}

void Viewer::refit_curvature_range() {
  // Fitted to the mesh as loaded, then held fixed so colours compare across steps.
  float r = abs_percentile(s_.doc.before().curvature, s_.view.curvature_percentile);
  s_.view.curvature_range = r > 0 ? r : 1.f;
  recolor();
}

void Viewer::recolor() {
  recolor_slot(Slot::Before);
  recolor_slot(Slot::After);
}

// After a step only its pane changed: its colours alone are redone and uploaded.
void Viewer::recolor_slot(Slot s) {
  std::vector<std::uint8_t>& rgb = s == Slot::Before ? s_.scene.before_rgb : s_.scene.after_rgb;
  const Pane& p = s_.doc.pane(s);
  // A step is writing the pane's positions: its colours follow its geometry.
  if (s_.doc.stepping(s)) return;
  const Mesh& mesh = *p.current;
  // Per-vertex values in slot order, for the overlays that are not the curvature.
  auto to_slots = [&](const std::vector<float>& per_vertex) {
    std::vector<float> slots(per_vertex.size());
    for (std::size_t v = 0; v < per_vertex.size(); ++v) slots[std::size_t(s_.doc.slot_of(int(v)))] = per_vertex[v];
    return slots;
  };
  switch (s_.view.overlay) {
    case OverlayKind::Curvature: colorize_symmetric(p.arrays->curvature, s_.view.curvature_range, rgb); break;
    case OverlayKind::NormalError: {
      // Judged per face; shown per vertex as the mean over its faces (the
      // renderer's colours are per vertex). Grey until judged.
      const bool have = p.judged_overlays && p.judged_hash == p.positions_hash &&
                        p.face_error_deg.size() == mesh.n_faces();
      std::vector<float> v = have ? face_values_to_vertices(mesh, p.face_error_deg)
                                  : std::vector<float>(mesh.n_vertices(), NAN);
      colorize_sequential(to_slots(v), s_.view.error_range_deg, rgb);
      break;
    }
    case OverlayKind::Displacement: {
      const Mesh& o = s_.doc.original();
      const double e = s_.doc.mean_edge() > 0 ? s_.doc.mean_edge() : 1.0;
      std::vector<float> v(mesh.n_vertices());
      for (auto vh : mesh.vertices())
        v[std::size_t(vh.idx())] = float((mesh.point(vh) - o.point(vh)).norm() / e);
      colorize_sequential(to_slots(v), s_.view.displacement_range_edges, rgb);
      break;
    }
    case OverlayKind::SelfIntersections: {
      const bool have = p.judged_overlays && p.judged_hash == p.positions_hash &&
                        p.intersecting_faces.size() == mesh.n_faces();
      std::vector<float> v(mesh.n_vertices(), have ? 0.f : NAN);
      if (have)
        for (auto f : mesh.faces())
          if (p.intersecting_faces[std::size_t(f.idx())])
            for (auto vh : mesh.fv_range(f)) v[std::size_t(vh.idx())] = 1.f;
      colorize_sequential(to_slots(v), 1.f, rgb);  // crossing faces yellow, the rest dark
      break;
    }
    case OverlayKind::FileColours: {
      // Per file vertex; a copy made for the filter shows its original's.
      const FileAttributes& a = s_.doc.attributes();
      const std::size_t n = mesh.n_vertices();
      rgb.assign(4 * n, 128);
      for (std::size_t v = 0; v < n; ++v) {
        std::size_t f = v < a.file_vertices ? v : std::size_t(a.copy_of[v - a.file_vertices]);
        if (3 * f + 2 >= a.colors.size()) continue;  // no colours: grey
        std::uint8_t* c = &rgb[4 * std::size_t(s_.doc.slot_of(int(v)))];
        for (int k = 0; k < 3; ++k) c[k] = std::uint8_t(std::clamp(a.colors[3 * f + k], 0.f, 1.f) * 255.f + 0.5f);
        c[3] = 255;
      }
      break;
    }
  }
  if (s == Slot::Before) s_.scene.dirty_colors_before = true;
  else s_.scene.dirty_colors_after = true;
}

void Viewer::request_open(const std::string& path) {
  if (s_.doc.unsaved() && !opt_.no_confirm) {
    s_.dialog.pending = PendingAction::Open;
    s_.dialog.pending_path = path;
    s_.dialog.popup_to_open = "Unsaved changes";
    return;
  }
  start_load(path);
}

void Viewer::request_quit() {
  if (s_.doc.unsaved() && !opt_.no_confirm && !scripted_) {
    s_.dialog.pending = PendingAction::Quit;
    s_.dialog.popup_to_open = "Unsaved changes";
    return;
  }
  s_.quit = true;
}

bool Viewer::save_mesh_to(const std::string& path, bool overwrite) {
  try {
    // The file says how it was made: the iteration and the command that
    // reproduces it, so a saved result can be made again.
    std::vector<std::string> comment = {"made by bmd-studio " BMD_VERSION,
                                        "input: " + s_.doc.path().filename().string(),
                                        std::string("pane ") + (s_.doc.active() == Slot::Before ? "A" : "B") +
                                            ", iteration " + std::to_string(s_.doc.iteration())};
    const auto& steps = s_.doc.steps();
    for (std::size_t i = 0; i < steps.size();) {  // a run of equal steps is one line
      std::size_t j = i + 1;
      while (j < steps.size() && same_step(steps[j], steps[i])) ++j;
      comment.push_back("steps " + std::to_string(i + 1) + "-" + std::to_string(j) + ": " +
                        method_summary(steps[i], s_.doc.mean_edge()));
      i = j;
    }
    if (const std::string cmd = reproduce_command(); !cmd.empty()) comment.push_back("reproduce: " + cmd);
    const std::vector<std::string> notes = s_.doc.save(path, overwrite, std::move(comment));
    s_.dialog.save_dir = s_.doc.saved_path().parent_path();
    std::string status = "Saved " + path + " (iteration " + std::to_string(s_.doc.iteration()) + ")";
    for (const auto& n : notes) status += "; " + n;
    set_status(status);
    return true;
  } catch (const Error& e) {
    s_.dialog.failed_save_path = path;
    set_status(std::string("Save failed: ") + e.what(), true);
    s_.dialog.error_message = std::string("Could not save the mesh.\n\n") + e.what();
    s_.dialog.popup_to_open = "Error";
    return false;
  }
}

// "Save first..." in the unsaved-changes question leaves its Quit or Open
// pending: done once the save succeeded, dropped if it failed or was cancelled
// (the mesh stays open, nothing is lost).
void Viewer::save_dialog_closed(bool saved) {
  const PendingAction action = s_.dialog.pending;
  s_.dialog.pending = PendingAction::None;
  if (!saved || action == PendingAction::None) {
    if (action != PendingAction::None)
      set_status(action == PendingAction::Quit ? "Not saved: quit cancelled" : "Not saved: open cancelled");
    return;
  }
  if (action == PendingAction::Quit) s_.quit = true;
  else if (action == PendingAction::Open) start_load(s_.dialog.pending_path);
}

void Viewer::load_recent() {
  std::ifstream f(recent_file());
  std::string line;
  while (std::getline(f, line) && s_.dialog.recent.size() < 10)
    if (!line.empty()) s_.dialog.recent.push_back(line);
}

void Viewer::store_recent() const {
  std::filesystem::path p = recent_file();
  if (p.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);
  std::string text;
  for (const auto& r : s_.dialog.recent) text += r + "\n";
  std::string err;
  write_file_atomically(p, text, err);  // best effort: recent files are a convenience
}

void Viewer::add_recent(const std::string& path) {
  auto it = std::find(s_.dialog.recent.begin(), s_.dialog.recent.end(), path);
  if (it != s_.dialog.recent.end()) s_.dialog.recent.erase(it);
  s_.dialog.recent.insert(s_.dialog.recent.begin(), path);
  if (s_.dialog.recent.size() > 10) s_.dialog.recent.resize(10);
  if (!scripted_ && !opt_.no_confirm) store_recent();  // tests leave the user's list alone
}

}  // namespace bmd::viewer
