// Automation: the scripted run behind --screenshot / --pick / --iterations,
// the --dump-state file the GUI tests poll, the --bench-frames timings and
// the --benchmark figures.
#include "viewer.h"

#include "heap_trim.h"

#include "memory_use.h"
#include "state_dump.h"

#include "core/errors.h"
#include "core/filter/estimate.h"

#include <epoxy/gl.h>
#include <nlohmann/json.hpp>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <utility>

namespace bmd::viewer {
namespace {

nlohmann::ordered_json vec3_json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

// Compact, one line; bytes of a path that are not UTF-8 become U+FFFD rather
// than throwing (a dump must never stop the viewer).
std::string dump_json(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace

void Viewer::write_dump() {
  if (opt_.dump_state.empty()) return;
  nlohmann::ordered_json j;
  j["mesh_path"] = s_.doc.path().string();
  j["vertices"] = static_cast<long long>(s_.doc.has_mesh() ? s_.doc.n_vertices() : 0);
  j["faces"] = static_cast<long long>(s_.doc.has_mesh() ? s_.doc.n_faces() : 0);
  j["mean_edge"] = s_.doc.mean_edge();
  j["sigma_c"] = s_.doc.params().sigma_c;
  j["sigma_s"] = s_.doc.params().sigma_s;
  j["rho"] = s_.doc.params().rho;
  j["normal_rings"] = s_.doc.params().normal_rings;
  j["preserve_volume"] = s_.doc.params().preserve_volume;
  j["adaptive"] = s_.doc.params().adaptive;
  j["iteration"] = s_.doc.iteration();
  j["active_pane"] = s_.doc.active() == PaneId::A ? "A" : "B";
  for (PaneId sl : {PaneId::A, PaneId::B}) {
    const Pane& pn = s_.doc.pane(sl);
    nlohmann::ordered_json& pj = j[sl == PaneId::A ? "pane_a" : "pane_b"];
    pj["method"] = method_cli_name(pn.method);
    pj["iteration"] = pn.iteration;
    pj["positions_hash"] = std::to_string(pn.positions_hash);
    pj["summary"] = method_summary(pn.method, s_.doc.mean_edge());
  }
  j["link_cameras"] = s_.view.link_cameras;
  j["reference"] = s_.judge.reference_path.string();
  j["reference_loaded"] = s_.judge.evaluator != nullptr;
  j["reference_notes"] = s_.judge.notes.empty() ? std::string() : s_.judge.notes.front();
  {
    // The active pane's record of its current iteration (null fields when not judged).
    const auto recs = s_.doc.records(s_.doc.active());
    const IterationRecord* r =
        (!recs.empty() && recs.back().iteration == s_.doc.iteration()) ? &recs.back() : nullptr;
    j["judged"] = r != nullptr;
    j["theta_deg"] = r ? r->theta_deg : kNotComputed;
    j["ev"] = r ? r->ev : kNotComputed;
    j["mean_vertex_distance"] = r ? r->mean_vertex_distance : kNotComputed;
    j["volume_ratio"] = r ? r->volume_ratio : kNotComputed;
    j["probe_sigma"] = r ? r->probe_sigma : kNotComputed;
    j["self_intersections"] = static_cast<long long>(r ? r->self_intersections : -1);
    j["judged_iterations"] = static_cast<long long>(recs.size());
  }
  j["crossing_marks_b"] = static_cast<long long>(s_.scene.marks[int(PaneId::B)].size() / 3);  // drawn last frame
  j["undo_depth"] = static_cast<long long>(s_.doc.undo_depth());
  j["redo_depth"] = static_cast<long long>(s_.doc.redo_depth());
  j["positions_hash"] = std::to_string(s_.doc.positions_hash());
  j["unsaved"] = s_.doc.unsaved();
  j["flipped"] = s_.doc.flipped();
  if (const DrawTexture* t = s_.doc.texture()) {
    j["texture"] = {{"images", t->images.size()}, {"decoded", t->decoded()}, {"faces_with_image", t->faces_with_image},
                    {"faces_with_checker", t->faces_with_checker}, {"notes", t->notes}};
  } else {
    j["texture"] = nullptr;
  }
  j["oriented_volume"] = s_.doc.has_mesh() ? s_.doc.oriented_volume0() : 0.0;
  j["busy"] = s_.work.job != nullptr || s_.work.run_remaining > 0;
  j["playing"] = s_.work.playing;
  j["brush"] = s_.brush.on;
  j["lasso"] = s_.brush.lasso;
  j["lasso_through"] = s_.brush.through;
  j["selected"] = static_cast<long long>(s_.doc.selected_count());
  j["region_enabled"] = s_.doc.region_settings().enabled;
  j["region_file"] = s_.doc.region_file().string();
  const PickState& p = s_.pick;
  j["pick_mode"] = p.mode;
  j["picking"] = p.dragging;
  j["pick_point"] = p.centre ? vec3_json(p.centre->point) : nlohmann::ordered_json();
  j["pick_face"] = p.centre ? p.centre->face : -1;
  j["pick_barycentric"] = p.centre ? vec3_json(p.centre->bary) : nlohmann::ordered_json();
  j["pick_vertex"] = p.estimate ? p.estimate->nearest_vertex : p.nearest_corner;
  j["pick_end"] = p.end ? vec3_json(*p.end) : nlohmann::ordered_json();
  j["pick_end_on_surface"] = p.end_on_surface;
  j["pick_radius"] = p.radius;
  j["pick_sigma_s"] = p.estimate ? p.estimate->sigma_s : 0.0;
  j["pick_neighbours"] = static_cast<long long>(p.estimate ? p.estimate->neighbours : 0);
  j["pick_view"] = p.pane == PaneId::A ? "before" : "after";
  j["camera"] = {{"eye", vec3_json(s_.view.camera.eye())},
                 {"target", vec3_json(s_.view.camera.target)},
                 {"up", vec3_json(s_.view.camera.up())},
                 {"fov", s_.view.camera.fov_y_deg}};
  j["window"] = {{"width", win_w_}, {"height", win_h_}, {"fb_width", fb_w_}, {"fb_height", fb_h_}};
  // View rectangles in window coordinates (what xdotool uses).
  auto rects = view_rects(view_area_fb());
  float k = float(win_w_) / float(std::max(fb_w_, 1));
  for (std::size_t i = 0; i < 2; ++i) {
    nlohmann::ordered_json& vj = j[i == 0 ? "view0" : "view1"];  // null when there is no such view
    if (i < rects.size())
      vj = {{"x", double(rects[i].x * k)}, {"y", double(rects[i].y * k)},
            {"w", double(rects[i].w * k)}, {"h", double(rects[i].h * k)}};
  }
  j["split"] = s_.view.split;
  j["overlay_before"] = s_.view.overlay_before;
  j["overlay_after"] = s_.view.overlay_after;
  j["curvature_range"] = double(s_.view.curvature_range);
  j["last_screenshot"] = s_.shot.last;
  j["dialog"] = s_.dialog.open_dialog;
  j["menu_open"] = s_.view.menu_open;
  j["save_confirm_overwrite"] = s_.dialog.confirm_overwrite_save;
  j["save_path"] = s_.dialog.save_path;
  j["open_path"] = s_.dialog.open_path;
  j["browse_dir"] = s_.dialog.browse_dir.string();
  j["save_browse_dir"] = s_.dialog.save_browse_dir.string();
  j["status"] = s_.status;
  j["status_is_error"] = s_.status_is_error;
  j["frame_ready"] = s_.doc.has_mesh() && s_.frame > 0;
  j["command"] = reproduce_command();
  j["saved_iteration"] = s_.doc.saved_iteration();
  j["last_step_too_large"] = s_.doc.last_step_too_large();
  j["load_phase"] = s_.work.job ? s_.work.job->phase() : "";
  j["job"] = !s_.work.job ? "" : s_.work.job->kind() == Job::Kind::Suggest ? "suggest" : s_.work.job->label();
  j["run_n"] = s_.work.run_n;
  j["play_steps"] = s_.work.play_steps;
  const auto& pin = s_.doc.pinned(s_.doc.active());
  j["pinned_iteration"] = pin ? pin->state.iteration : -1;
  j["suggested"] = s_.judge.suggestion ? s_.judge.suggestion->ranked.front().label : std::string();
  j["suggest_around_pick"] = s_.judge.suggest_around_pick;
  j["suggested_around"] = s_.judge.suggestion ? s_.judge.suggestion->around : -1;
  j["suggested_sample"] = s_.judge.suggestion ? s_.judge.suggestion->sample_vertices : std::size_t{0};
  j["suggested_isotropic"] = s_.judge.suggestion && s_.judge.suggestion->isotropic;
  // Where the panel last drew its main buttons, window coordinates (for
  // GUI tests that click them as a person does).
  nlohmann::ordered_json& wj = j["widgets"] = nlohmann::ordered_json::object();
  for (const auto& [name, r] : s_.widgets)
    wj[name] = {{"x", double(r[0])}, {"y", double(r[1])}, {"w", double(r[2])}, {"h", double(r[3])}};
  std::string text = dump_json(j);
  if (text == s_.script.dump_last) return;
  // When the state last changed (UTC, ms): a test or a person reading the
  // file can tell a stale dump from a quiet viewer.
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const long ms = long(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm utc{};
  gmtime_r(&secs, &utc);
  char stamp[96];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, ms);
  j["changed_at"] = std::string(stamp);
  std::string err;
  if (write_file_atomically(opt_.dump_state, dump_json(j), err)) s_.script.dump_last = std::move(text);
  else if (s_.frame % 100 == 0) std::fprintf(stderr, "bmd-studio: dump: %s\n", err.c_str());
}

void Viewer::run_script() {
  if (s_.script.script_stage == 0) {
    if (!s_.doc.has_mesh()) return;  // still loading (a load error quits in scripted mode)
    s_.view.split = s_.view.split_shown = opt_.split;  // framed below for the image
    s_.view.flat_shading = opt_.flat;
    s_.view.wireframe = opt_.wireframe;
    // Given: on both panes. By default a window shows the live curvature on
    // pane B (the result); a screenshot stays plain unless asked.
    const bool by_default = opt_.overlay.empty();
    const std::string overlay = by_default ? (scripted_ ? "none" : "curvature") : opt_.overlay;
    s_.view.overlay_before = !by_default && overlay != "none";
    s_.view.overlay_after = overlay != "none";
    s_.view.overlay = overlay == "error"                ? OverlayKind::NormalError
                      : overlay == "displacement"       ? OverlayKind::Displacement
                      : overlay == "self-intersections" ? OverlayKind::SelfIntersections
                      : overlay == "colours"            ? OverlayKind::FileColours
                      : overlay == "texture"            ? OverlayKind::FileTexture
                                                        : OverlayKind::Curvature;
    recolor();
    // The panes' methods and options (checked by main.cpp; mean edges now known).
    for (PaneId sl : {PaneId::A, PaneId::B}) {
      MethodParams& m = s_.doc.method(sl);
      m.choose(sl == PaneId::A ? opt_.a_method : opt_.b_method);
      apply_method_options(m, sl == PaneId::A ? opt_.a_options : opt_.b_options, s_.doc.mean_edge());
    }
    if (!opt_.region.empty()) {
      try {
        s_.doc.load_region(opt_.region);
        Document::RegionSettings& r = s_.doc.region_settings();
        r.enabled = true;
        r.border_edges = opt_.region_border;
        r.protect = opt_.protect;
        s_.brush.path = opt_.region;
        refresh_highlight();
      } catch (const Error& e) {
        set_status(std::string("Region not loaded: ") + e.what(), true);
        if (scripted_) {
          s_.script.exit_code = 2;
          s_.quit = true;
          return;
        }
      }
    }
    if (opt_.pick_vertex >= 0) {
      try {
        EstimatedParams est = s_.doc.pick_vertex(opt_.pick_vertex, opt_.radius);
        Hit h;
        // pick_vertex threw if the pane's mesh were out with a step job.
        h.point = to_glm(s_.doc.mesh(s_.doc.active())->point(Mesh::VertexHandle(opt_.pick_vertex)));
        s_.pick.centre = h;
        s_.pick.nearest_corner = opt_.pick_vertex;
        s_.pick.radius = opt_.radius;
        s_.pick.estimate = est;
        s_.pick.show_marker = true;
        set_highlight(est.vertices);
        set_status("Picked vertex " + std::to_string(opt_.pick_vertex));
      } catch (const Error& e) {
        set_status(std::string("Pick failed: ") + e.what(), true);
        if (scripted_) {
          s_.script.exit_code = 2;
          s_.quit = true;
          return;
        }
      }
    }
    if (scripted_ && !opt_.screenshot.empty()) {
      // Frame for the screenshot's aspect, not the (hidden) window's.
      // With the UI the views sit beside the panel (scaled to the target).
      int w = opt_.shot_w > 0 ? opt_.shot_w : fb_w_, h = opt_.shot_h > 0 ? opt_.shot_h : fb_h_;
      Rect a = view_area_fb();
      float kx = float(w) / float(fb_w_), ky = float(h) / float(fb_h_);
      Rect area = opt_.with_ui ? Rect{a.x * kx, a.y * ky, a.w * kx, a.h * ky} : Rect{0, 0, float(w), float(h)};
      fit_view(area);
    }
    // A's steps first, then B's (Run N acts on the active pane). They stop
    // early only by the rule the command line asked for.
    s_.work.scripted_rule = opt_.stop_when.empty() ? StopRule{} : parse_stop_rule(opt_.stop_when);
    s_.script.b_steps_pending = opt_.iterations;
    if (opt_.a_iterations > 0) {
      s_.doc.set_active(PaneId::A);
      s_.work.run_remaining = opt_.a_iterations;
    } else {
      s_.work.run_remaining = std::exchange(s_.script.b_steps_pending, 0);
    }
    s_.script.script_stage = 1;
    return;
  }
  if (s_.script.script_stage == 1) {
    if (s_.work.job || s_.work.run_remaining > 0) return;
    if (s_.script.b_steps_pending > 0) {
      s_.doc.set_active(PaneId::B);
      s_.work.run_remaining = std::exchange(s_.script.b_steps_pending, 0);
      return;
    }
    s_.script.script_stage = 2;
    s_.work.scripted_rule.reset();  // from now on the panel's rules
    if (!opt_.screenshot.empty()) {
      int w = opt_.shot_w > 0 ? opt_.shot_w : fb_w_, h = opt_.shot_h > 0 ? opt_.shot_h : fb_h_;
      std::string err;
      upload_dirty();
      if (take_screenshot(opt_.screenshot, w, h, opt_.with_ui, opt_.transparent, err)) {
        std::printf("%s\n", opt_.screenshot.c_str());
        s_.script.exit_code = 0;
      } else {
        std::fprintf(stderr, "bmd-studio: %s\n", err.c_str());
        s_.script.exit_code = 1;
      }
      s_.quit = true;
    }
    return;
  }
  if (!opt_.then_open.empty() && !s_.script.then_open_done && s_.frame > 5) {
    s_.script.then_open_done = true;
    request_open(opt_.then_open);
  }
}

// The frame that showed a step's result has been drawn: time from the step's
// request to that frame on screen (and to the one with its curvature colours).
void Viewer::bench_report_step() {
  if (s_.script.step_frame_t0 >= 0) {
    glFinish();
    std::printf("case=viewer-step V=%zu iteration=%d ms_step_to_frame=%.1f renderer=\"%s\"\n",
                s_.doc.n_vertices(), s_.doc.iteration(), (glfwGetTime() - s_.script.step_frame_t0) * 1000.0,
                gl_renderer_.c_str());
    std::fflush(stdout);
    s_.script.step_frame_t0 = -1;
  }
  if (s_.script.overlay_pending && s_.script.overlay_frame_t0 >= 0) {
    glFinish();
    std::printf("case=viewer-overlay V=%zu iteration=%d ms_step_to_overlay=%.1f\n", s_.doc.n_vertices(),
                s_.doc.iteration(), (glfwGetTime() - s_.script.overlay_frame_t0) * 1000.0);
    std::fflush(stdout);
    s_.script.overlay_frame_t0 = -1;
    s_.script.overlay_pending = false;
  }
}

// Frames only count once the mesh is in and idle; glFinish makes the CPU wait
// for llvmpipe so the time is the real cost of a frame.
void Viewer::bench_count_frame() {
  using clock = std::chrono::steady_clock;
  glFinish();
  if (bench_.frames < 0) {
    bench_.frames = 0;
    bench_.t0 = clock::now();
    return;
  }
  if (++bench_.frames < opt_.bench_frames) return;
  const int n = bench_.frames;
  double ms = std::chrono::duration<double, std::milli>(clock::now() - bench_.t0).count() / n;
  std::printf("bench: %d frames, %.2f ms/frame (%.1f fps; 3D view %.2f ms, ImGui %.2f ms), %zu vertices, "
              "%zu faces, framebuffer %dx%d, %d samples, %s%s%s\n",
              n, ms, 1000.0 / ms, bench_.scene_ms / (n + 1), bench_.ui_ms / (n + 1), s_.doc.n_vertices(),
              s_.doc.n_faces(), fb_w_, fb_h_, window_samples_, gl_renderer_.c_str(),
              s_.view.split ? ", split" : "", s_.view.wireframe ? ", wireframe" : "");
  s_.quit = true;
}

}  // namespace bmd::viewer

namespace bmd::viewer {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void figure(const char* key, double value) {
  std::printf("%s=%.1f\n", key, value);
  std::fflush(stdout);
}

// mem_<phase>_bytes_per_vertex: what a phase left allocated, per vertex.
void memory_figure(const std::string& phase, long long bytes, std::size_t vertices) {
  std::printf("mem_%s_bytes_per_vertex=%.1f\n", phase.c_str(), double(bytes) / double(std::max<std::size_t>(vertices, 1)));
}

// The resident memory added since `mark` (which is then moved on), per vertex.
void memory_since(const char* phase, std::size_t& mark, std::size_t vertices) {
  const std::size_t now = sample_memory().rss;
  memory_figure(phase, (long long)now - (long long)mark, vertices);
  mark = now;
}

// The whole process: resident set and its peak, per vertex.
void process_memory(const char* when, std::size_t vertices) {
  const MemorySample m = sample_memory();
  const double v = double(std::max<std::size_t>(vertices, 1));
  std::printf("rss_%s_bytes_per_vertex=%.1f\npeak_rss_%s_bytes_per_vertex=%.1f\npeak_rss_%s_mb=%.1f\n", when,
              double(m.rss) / v, when, double(m.peak_rss) / v, when, double(m.peak_rss) / (1 << 20));
  std::fflush(stdout);
}

}  // namespace

// --benchmark, one stage after another, each after a drawn frame (glFinish:
// llvmpipe's work is done when the clock is read):
//   0 load to the first frame with the mesh
//   1 the cache order, proxy and picking BVH ready (their build times)
//   2 synthetic picks through the real path (pick_at) over a grid of the view
//   3 frames while the camera turns (the proxy), 4 the same without the proxy,
//   5 frames with the camera still (the full mesh)
//   6 one filter step to the frame that shows it, then picks on the rebuilt BVH
//   7 a second step, and the memory after it
std::vector<BufferBytes> Viewer::buffers() const {
  std::vector<BufferBytes> out = s_.doc.buffers();
  for (BufferBytes& b : renderer_->buffers()) out.push_back(std::move(b));
  // The BVHs by scene, not by pane: panes showing the same positions share one.
  for (std::size_t i = 0; i < pickers_.size(); ++i)
    out.push_back({"pick_bvh_" + std::to_string(i + 1), pickers_[i].bytes()});
  {
    std::lock_guard<std::mutex> lock(s_.judge.finder->mutex);  // a judging job may be counting
    out.push_back({"self_intersection_finder", s_.judge.finder->finder.bytes()});
  }
  out.push_back({"reference_free_estimator", s_.judge.estimator ? s_.judge.estimator->bytes() : 0});
  auto vec = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  out.push_back({"view_colours_a", vec(s_.scene.before_rgb)});
  out.push_back({"view_colours_b", vec(s_.scene.after_rgb)});
  out.push_back({"view_highlight", vec(s_.scene.highlight)});
  return out;
}

// Every buffer the viewer holds (Viewer::buffers), their sum, what the
// process held before the load (libraries, GL context, fonts), what the
// allocator kept of freed memory (what a collection now gives back) and the
// rest of the resident set, unaccounted.
void Viewer::account_memory(const std::string& prefix, std::size_t nv) {
  long long sum = 0;
  for (const BufferBytes& buf : buffers()) {
    memory_figure(prefix + buf.name, (long long)buf.bytes, nv);
    sum += (long long)buf.bytes;
  }
  memory_figure(prefix + "sum", sum, nv);
  memory_figure(prefix + "process_before_load", (long long)benchmark_.rss_before_load, nv);
  const std::size_t before = sample_memory().rss;
  app::release_freed_memory();
  const std::size_t after = sample_memory().rss;
  memory_figure(prefix + "allocator_retained", (long long)before - (long long)after, nv);
  memory_figure(prefix + "unaccounted", (long long)after - sum - (long long)benchmark_.rss_before_load, nv);
}

void Viewer::benchmark_after_frame() {
  using clock = std::chrono::steady_clock;
  constexpr int kFrames = 12, kPicks = 400;
  Benchmark& b = benchmark_;
  if (s_.quit) return;
  glFinish();
  const PaneId slot = view_pane(0);
  const Rect rect = view_rects(view_area_fb())[0];
  // Starts a step with the clock; a step that cannot start ends the run.
  auto timed_step = [&](const char* which) {
    b.t0 = clock::now();
    if (start_step()) return true;
    std::fprintf(stderr, "bmd-studio: benchmark: %s could not start\n", which);
    s_.script.exit_code = 1;
    s_.quit = true;
    return false;
  };
  auto run_picks = [&](const char* rate_key) {
    const auto t0 = clock::now();
    int hits = 0;
    const int side = 20;  // kPicks = side^2 cursor positions over the middle of the view
    for (int k = 0; k < kPicks; ++k) {
      glm::vec2 c(rect.x + rect.w * (0.2f + 0.6f * float(k % side) / side),
                  rect.y + rect.h * (0.2f + 0.6f * float(k / side) / side));
      if (pick_at(c)) ++hits;
    }
    const double ms = ms_since(t0);
    figure(rate_key, kPicks / (ms / 1000));
    std::printf("pick_hits=%d/%d\n", hits, kPicks);
  };
  switch (b.stage) {
    case 0:
      if (!s_.doc.has_mesh() || s_.frame <= s_.load_frame) return;
      std::printf("mesh=%s\nvertices=%zu\nfaces=%zu\nrenderer=%s\nframebuffer=%dx%d\n", s_.doc.path().c_str(),
                  s_.doc.n_vertices(), s_.doc.n_faces(), gl_renderer_.c_str(), fb_w_, fb_h_);
      figure("load_to_first_frame_ms", ms_since(b.start));
      {
        const std::size_t nv = s_.doc.n_vertices();
        for (const PhaseMemory& m : b.load_memory) {
          memory_figure("load_" + m.phase, m.rss_delta, nv);
          figure(("load_" + m.phase + "_ms").c_str(), m.ms);
        }
        account_memory("buf_", nv);
        process_memory("first_frame", nv);
        b.rss_mark = sample_memory().rss;
      }
      b.stage = 1;
      b.t0 = clock::now();
      return;
    case 1: {
      if (draw_indices_.valid() || !picker(slot).ready(pick_key(slot))) return;
      figure("draw_order_and_proxy_ms", b.last_indices_ms);
      figure("pick_bvh_build_ms", picker(slot).last_update_ms());
      figure("ready_after_first_frame_ms", ms_since(b.t0));
      // The draw order, the proxy and the BVH (and whatever the GL driver
      // keeps for the uploads): all that came after the first frame.
      memory_since("draw_order_proxy_bvh", b.rss_mark, s_.doc.n_vertices());
      run_picks("picks_per_s");
      b.stage = 2;
      b.frames = -1;
      return;
    }
    case 2: case 3: case 4: {
      // Turning: 6 px of trackball per frame, the camera marked as moving;
      // stage 3 without the proxy, stage 4 still.
      if (b.frames >= 0 && ++b.frames == kFrames) {
        const double ms = ms_since(b.t0) / kFrames;
        if (b.stage == 2) {
          figure("frame_ms_rotating_proxy", ms);
          std::printf("proxy_faces=%s\n", renderer_->has_proxy() ? "yes" : "none (mesh is small)");
        }
        if (b.stage == 3) figure("frame_ms_rotating_full", ms);
        if (b.stage == 4) figure("frame_ms_still", ms);
        ++b.stage;
        b.frames = -1;
        if (b.stage == 5) {
          s_.view.camera_moved_at = -1;
          timed_step("the step");
          return;
        }
      }
      if (b.frames < 0) {
        b.frames = 0;
        b.t0 = clock::now();
      }
      if (b.stage == 4) {
        s_.view.camera_moved_at = -1;
      } else {
        const glm::vec2 mid(rect.x + rect.w / 2, rect.y + rect.h / 2);
        view_camera(0).rotate(mid, mid + glm::vec2(6, 0), rect);
        // Stage 3 is the same motion drawn in full.
        s_.view.camera_moved_at = b.stage == 2 ? glfwGetTime() : -1;
      }
      return;
    }
    case 5:
      // The frame that drew the step's geometry (the curvature follows).
      if (!s_.work.step_geometry_shown && s_.work.job) return;
      figure("first_step_ms", b.last_step_ms);
      figure("step_to_frame_ms", ms_since(b.t0));
      b.stage = 6;
      return;
    case 6: {
      if (s_.work.job) return;  // the step's curvature and judging
      const auto t0 = clock::now();
      const glm::vec2 mid(rect.x + rect.w / 2, rect.y + rect.h / 2);
      pick_at(mid);  // brings the BVH to the new positions first
      figure("first_pick_after_step_ms", ms_since(t0));
      std::printf("pick_update=%s %.1f ms\n", picker(slot).last_update_positions_only() ? "positions" : "new geometry",
                  picker(slot).last_update_ms());
      run_picks("picks_per_s_after_step");
      // The step's own meshes, neighbour lists, history entry and the BVH's new positions.
      memory_since("first_step", b.rss_mark, s_.doc.n_vertices());
      account_memory("after_step_buf_", s_.doc.n_vertices());
      std::printf("history_bytes_per_vertex=%.1f\n",
                  double(s_.doc.history_bytes()) / double(std::max<std::size_t>(s_.doc.n_vertices(), 1)));
      process_memory("after_step", s_.doc.n_vertices());
      // A second step: what a pane holds from then on (every later step is alike).
      if (!timed_step("the second step")) return;
      b.stage = 7;
      return;
    }
    case 7: {
      if (s_.work.job) return;
      figure("second_step_ms", b.last_step_ms);
      figure("second_step_method_ms", b.job_step_ms);
      figure("second_step_undo_pack_ms", b.job_pack_ms);
      figure("second_step_render_arrays_ms", b.job_arrays_ms);
      figure("second_step_to_idle_ms", ms_since(b.t0));
      pick_at(glm::vec2(rect.x + rect.w / 2, rect.y + rect.h / 2));  // the BVH on the new positions
      memory_since("second_step", b.rss_mark, s_.doc.n_vertices());
      account_memory("after_second_step_buf_", s_.doc.n_vertices());
      process_memory("end", s_.doc.n_vertices());
      s_.script.exit_code = 0;
      s_.quit = true;
      return;
    }
    default: return;
  }
}

}  // namespace bmd::viewer
