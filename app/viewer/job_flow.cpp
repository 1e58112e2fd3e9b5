// The jobs behind the commands: starting a load, a step, a reference, a
// judgement or a suggestion on a worker, and taking each outcome in when the
// frame loop polls it.
#include "viewer.h"

#include "heap_trim.h"

#include "core/errors.h"
#include "core/noise_level.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>

namespace bmd::viewer {

namespace {

// std::visit over a JobMessage with one lambda per type.
template <class... F>
struct Handlers : F... {
  using F::operator()...;
};
template <class... F>
Handlers(F...) -> Handlers<F...>;

}  // namespace

// Every job outcome is handled here, one case per message type.
void Viewer::handle_job_message(const Job& job, JobMessage&& message) {
  WorkState& w = s_.work;
  std::visit(
      Handlers{
          [&](JobLoaded& m) { apply_load(std::move(m.result)); },
          [&](JobStepGeometry& m) {
            w.step_geometry_shown = true;
            w.job_finished = true;  // draw it now
            apply_step_geometry(m.pane, std::move(m.result));
          },
          [&](JobStepUndo& m) { apply_step_undo(m.pane, std::move(m.before_packed), m.pack_ms); },
          [&](JobStepDone& m) {
            apply_step_curvature(m.pane, std::move(m.curvature));  // its geometry came first
            if (m.judgement) {
              s_.doc.set_judgement(m.pane, m.judged_iteration, s_.doc.pane(m.pane).positions_hash,
                                   std::move(*m.judgement));
              sync_document();
              apply_stop_rule(m.pane);
            }
          },
          [&](JobReferenceLoaded& m) {
            s_.judge.evaluator = std::move(m.evaluator);
            s_.judge.reference_path = m.path;
            s_.judge.notes = std::move(m.notes);
            s_.doc.clear_judgements();  // measured against another reference (or none) until now
            std::string msg = "Reference " + s_.judge.reference_path.filename().string();
            for (const auto& n : s_.judge.notes) msg += "; " + n;
            set_status(msg);
          },
          [&](JobJudged& m) {
            s_.doc.set_judgement(m.pane, m.iteration, s_.judge.evaluating_hash, std::move(m.judgement));
            sync_document();
          },
          [&](JobSuggested& m) { apply_suggestion(std::move(m.result)); },
          [&](JobFailed& m) { report_job_failure(job.kind(), m); },
      },
      message);
}

void Viewer::report_job_failure(Job::Kind kind, const JobFailed& f) {
  WorkState& w = s_.work;
  w.playing = false;
  w.run_remaining = 0;
  auto fail_script = [&] {
    if (scripted_) {
      s_.script.exit_code = 1;
      s_.quit = true;
    }
  };
  switch (kind) {
    case Job::Kind::Reference:
      // A reference that fails to load changes nothing else.
      set_status("Reference not loaded: " + f.error, true);
      if (!f.cancelled) {
        s_.dialog.error_message = "Could not load the reference.\n\n" + f.error;
        s_.dialog.popup_to_open = "Error";
      }
      fail_script();
      break;
    case Job::Kind::Evaluate: set_status("Judging failed: " + f.error, true); break;
    case Job::Kind::Suggest:
      set_status(f.cancelled ? "Suggest cancelled; nothing changed" : "Suggest failed: " + f.error, !f.cancelled);
      break;
    case Job::Kind::Load:
      if (f.cancelled) {
        set_status(s_.doc.has_mesh() ? "Open cancelled; kept the current mesh" : "Open cancelled");
        break;
      }
      set_status("Open failed: " + f.error + (s_.doc.has_mesh() ? " (kept the current mesh)" : ""), true);
      s_.dialog.error_message = "Could not open the mesh.\n\n" + f.error;
      s_.dialog.popup_to_open = "Error";
      fail_script();
      break;
    case Job::Kind::Step:
      if (f.cancelled) {
        set_status("Step cancelled; the mesh is unchanged");
        break;
      }
      set_status("Step failed: " + f.error, true);
      fail_script();
      break;
  }
}

void Viewer::poll_job() {
  WorkState& w = s_.work;
  if (w.job) {
    // done() turns true after the last message is posted.
    if (w.job->done()) {
      retire_job(std::move(w.job));
    } else {
      for (JobMessage& m : w.job->take_messages()) handle_job_message(*w.job, std::move(m));
    }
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
  for (PaneId sl : {s_.doc.active(), s_.doc.active() == PaneId::A ? PaneId::B : PaneId::A}) {
    std::shared_ptr<const Mesh> mesh = s_.doc.shared_mesh(sl);
    if (!mesh || !s_.doc.needs_judgement(sl, overlays)) continue;
    const Pane& p = s_.doc.pane(sl);
    s_.judge.evaluating_hash = p.positions_hash;
    w.job = Job::evaluate(std::move(mesh), ctx, p.iteration, sl);
    w.job_started = glfwGetTime();
    return;
  }
}

void Viewer::start_reference(const std::filesystem::path& path) {
  if (!s_.doc.has_mesh()) return set_status("Open a mesh first, then its reference");
  std::shared_ptr<const Mesh> mesh = s_.doc.shared_mesh(s_.doc.active());
  if (s_.work.job || !mesh) return set_status("Busy: wait for the current job");
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  s_.work.job = Job::reference(path, std::move(mesh));
  s_.work.job_started = glfwGetTime();
  set_status("Loading reference " + path.string() + " ...");
}

void Viewer::retire_job(std::unique_ptr<Job> job) {
  WorkState& w = s_.work;
  w.job_finished = true;
  job->join();  // every message is in
  // A step that failed put its pane's positions back: readable again.
  if (job->kind() == Job::Kind::Step) s_.doc.end_step(job->pane());
  // What the job freed (a load's temporaries, a step's old arrays) back to
  // the OS, from this thread's heap too, where its results were adopted.
  if (job->kind() == Job::Kind::Load || job->kind() == Job::Kind::Step) app::release_freed_memory();
  for (JobMessage& m : job->take_messages()) handle_job_message(*job, std::move(m));
  if (job->kind() == Job::Kind::Step && s_.doc.drop_pending_undo(job->pane()))
    set_status("The step's undo entry was not made: its pane's undo history is cleared", true);
  w.step_geometry_shown = false;
}

void Viewer::start_load(const std::filesystem::path& path) {
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  // A running job is cancelled and retired as a finished one: a step's pane
  // gets its mesh back (with the geometry it may have posted already), so a
  // load that fails leaves a whole document.
  if (s_.work.job) {
    s_.work.job->cancel();
    retire_job(std::move(s_.work.job));
  }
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
  // The reference-free estimate reads the document's mesh as loaded and its
  // topology, and keeps the input's normals, a slot and a flag per vertex
  // (29 bytes): on by default up to 2M vertices.
  s_.judge.estimator.reset();
  s_.judge.suggestion.reset();
  if (s_.doc.original().n_vertices() <= 2000000 && s_.doc.original().n_faces() > 0) {
    // No noise level on this mesh (none measurable): no estimate.
    if (const auto nl = measured_noise_level(s_.doc.original()); nl && nl->rms > 0) {
      s_.judge.estimator =
          std::make_shared<const ReferenceFreeEstimator>(s_.doc.shared_original(), s_.doc.shared_topology(), nl->rms);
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
  std::string msg = "Opened " + s_.doc.path().string() + ": " + std::to_string(s_.doc.n_vertices()) +
                    " vertices, " + std::to_string(s_.doc.n_faces()) + " faces";
  if (rep.polygons_triangulated)
    msg += ", " + std::to_string(rep.polygons_triangulated) + " polygons (filtered as triangles, saved as polygons)";
  if (rep.vertices_added_by_split) msg += ", " + std::to_string(rep.vertices_added_by_split) + " vertices split";
  if (const DrawTexture* t = s_.doc.texture(); t && !t->empty()) {
    const std::size_t decoded = t->decoded();
    msg += t->faces_with_image ? ", textured (" + std::to_string(decoded) + (decoded == 1 ? " image" : " images") +
                                     "; View > overlay: texture)"
                               : std::string(", texture coordinates without an image (View > overlay: texture shows a checker)");
  }
  if (const DrawTexture* t = s_.doc.texture(); t && !t->notes.empty())
    msg += "; " + t->notes.front() + (t->notes.size() > 1 ? " (and " + std::to_string(t->notes.size() - 1) + " more)" : "");
  if (const std::size_t n = s_.doc.selected_count())
    msg += ", " + std::to_string(n) + " vertices selected (the file's 'selected' property)";
  if (had_reference) msg += " (the reference was for the previous mesh: cleared)";
  // Reconstructions are often wound the other way round: say why the mesh
  // shows its back-face tint from outside.
  if (s_.doc.volume0() < 0)
    msg += "; its faces are wound inward (volume < 0), so from outside they are back faces, tinted olive "
           "(View > Flip orientation turns them round)";
  set_status(msg);
  if (!opt_.reference.empty() && !s_.script.reference_started) {
    s_.script.reference_started = true;
    start_reference(opt_.reference);
  }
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
void Viewer::apply_step_geometry(PaneId pane, StepResult&& r) {
  double ms = (glfwGetTime() - s_.work.job_started) * 1000.0;
  benchmark_.last_step_ms = ms;
  benchmark_.job_step_ms = r.step_ms, benchmark_.job_arrays_ms = r.arrays_ms;
  const MethodStepStats stats = r.stats;
  s_.doc.apply_step_geometry(pane, std::move(r));
  sync_document();
  s_.script.step_frame_t0 = s_.script.overlay_frame_t0 = s_.work.job_started;
  s_.pick.show_marker = false;
  if (s_.pick.highlight_on) set_highlight({});
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s iteration %d: %zu vertices moved, max displacement %.3g, %.0f ms",
                pane == PaneId::A ? "A" : "B", s_.doc.iteration(pane), stats.vertices_moved, stats.max_displacement,
                ms);
  std::string msg = buf;
  if (s_.doc.last_step_too_large()) msg += ". Note: a vertex moved more than half of ρ (σs too large?)";
  set_status(msg);
}

void Viewer::apply_step_undo(PaneId pane, PackedArray&& before_packed, double pack_ms) {
  benchmark_.job_pack_ms = pack_ms;
  const std::size_t dropped_before = s_.doc.pane(pane).history_dropped;
  s_.doc.apply_step_undo(pane, std::move(before_packed));
  // The history budget (document.h) says when it drops entries.
  const Pane& p = s_.doc.pane(pane);
  if (p.history_dropped > dropped_before)
    set_status(s_.status + (p.undo.empty() ? ". No undo: one step of this mesh is larger than the history budget (" +
                                                 std::to_string(s_.doc.budget().max_bytes >> 20) + " MB)"
                                           : ". Undo history full: the oldest step was dropped"));
}

void Viewer::apply_step_curvature(PaneId pane, std::vector<float>&& curvature) {
  s_.doc.apply_step_curvature(pane, std::move(curvature));
  sync_document();
  if (s_.script.overlay_frame_t0 >= 0) s_.script.overlay_pending = true;
}

bool Viewer::suggest_around_offered() const {
  return s_.doc.has_mesh() && s_.pick.estimate && s_.pick.estimate->nearest_vertex >= 0 &&
         s_.doc.original().n_vertices() > AutoParams{}.around_vertices;
}

AutoParams Viewer::suggest_params() const {
  AutoParams p;
  if (suggest_around_offered() && s_.judge.suggest_around_pick) p.around = s_.pick.estimate->nearest_vertex;
  if (s_.doc.has_mesh() && s_.doc.original().n_vertices() > sampled_above(p)) p.confirm = s_.judge.suggest_confirm;
  return p;
}

void Viewer::start_suggest() {
  if (!s_.doc.has_mesh()) return set_status("Open a mesh first");
  if (s_.work.job) return set_status("Busy: wait for the current job");
  s_.work.playing = false;
  s_.work.run_remaining = 0;
  const AutoParams p = suggest_params();
  const int around = p.around;
  s_.work.job = Job::suggest(s_.doc.shared_original(), p);
  s_.work.job_started = glfwGetTime();
  set_status(around >= 0 ? "Suggesting around the pick (vertex " + std::to_string(around) +
                               "): every method over its grid, each ranked without a reference (Esc cancels) ..."
                         : std::string("Suggesting: every method over its grid, each ranked without a reference "
                                       "(Esc cancels) ..."));
}

// The choice becomes pane B's method and parameters, pane B goes back to the
// mesh as loaded (undoable), and Run is set to the chosen iterations.
void Viewer::apply_suggestion(AutoResult&& r) {
  const AutoCandidate& best = r.ranked.front();
  s_.doc.set_active(PaneId::B);
  s_.doc.reset();
  MethodParams& m = s_.doc.method(PaneId::B);
  m.choose(best.settings.name());
  s_.doc.default_parameters(PaneId::B);
  apply_method_options(m, options_string(best.settings), s_.doc.mean_edge());
  s_.work.run_n = std::max(1, best.iterations);
  sync_document();
  char buf[240];
  std::snprintf(buf, sizeof buf, "Suggested for pane B: %s, %d iterations (normals score %.4f%s%s); press Run",
                best.label.c_str(), best.iterations, best.score,
                r.ranking == NoiseModel::WithImpulses ? ", impulses repaired in the copy" : "",
                r.isotropic ? ", noise in every direction" : "");
  set_status(buf);
  s_.judge.suggestion = std::move(r);
}

void Viewer::stop_work() {
  if (s_.work.job) s_.work.job->cancel();
  s_.work.playing = false;
  s_.work.run_remaining = 0;
}

}  // namespace bmd::viewer
