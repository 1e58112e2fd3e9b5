// The viewer's frame loop: poll events, build the UI (which changes state),
// upload what is dirty, render the 3D views and their annotations, draw ImGui,
// swap. The pieces live beside it: window.cpp, input.cpp, ui_panels.cpp,
// ui_dialogs.cpp, commands.cpp, annotations.cpp, automation.cpp.
#include "viewer.h"

#include "colormap.h"
#include "screenshot.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

namespace bmd::viewer {

namespace {

std::filesystem::path default_mesh_path() {
  // Installed layout first (bin/../share/bmd-studio), then beside the binary,
  // then the source tree this binary was built from.
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const char* name = "fandisk-noisy.obj";
  if (!ec) {
    for (auto p : {exe.parent_path() / ".." / "share" / "bmd-studio" / name, exe.parent_path() / name})
      if (std::filesystem::exists(p, ec)) return p.lexically_normal();
  }
  return BMD_DEFAULT_MESH;
}

}  // namespace

Viewer::Viewer(Options opt) : opt_(std::move(opt)) {
  scripted_ = !opt_.screenshot.empty() || opt_.bench_frames > 0 || opt_.benchmark;
  benchmark_.start = std::chrono::steady_clock::now();
  std::error_code ec;
  s_.dialog.browse_dir = std::filesystem::current_path(ec);
  s_.pick.mode = opt_.pick_mode;
  s_.shot.with_ui = opt_.with_ui;  // also the F12 default
  s_.shot.transparent = opt_.transparent;
  load_recent();
}

int Viewer::run() {
  if (!init_window()) return 1;
  start_load(opt_.mesh.empty() ? default_mesh_path() : std::filesystem::path(opt_.mesh));
  while (!s_.quit) {
    frame();
    // Automation (the --screenshot script, --iterations, --benchmark) drives
    // the same commands from outside the frame, between two of them; the
    // state dump follows both, so it never shows a frame's state without
    // what the script set up for it.
    run_script();
    write_dump();
    if (opt_.bench_frames > 0) bench_report_step();
    if (glfwWindowShouldClose(window_)) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      request_quit();
    }
    if (opt_.bench_frames > 0 && s_.script.script_stage >= 2) bench_count_frame();
    if (opt_.benchmark) benchmark_after_frame();
  }
  return s_.script.exit_code;
}

void Viewer::set_status(std::string s, bool error) {
  s_.status = std::move(s);
  s_.status_is_error = error;
  if (scripted_ || error) std::fprintf(stderr, "bmd-studio: %s\n", s_.status.c_str());
}

void Viewer::frame() {
  const auto input_pending = [&] {
    return s_.input.drag != DragMode::None || !s_.input.events.empty() || !s_.input.dropped.empty();
  };
  bool interacting = input_pending();
  // The proxy drawn last frame is replaced by the full mesh once the camera
  // has been still for ~150 ms, and the optimised index buffers go up when
  // they are ready: both need a frame without input.
  const bool animating = s_.work.job || s_.work.playing || s_.work.run_remaining > 0 || s_.shot.requested ||
                         s_.frame < 3 || (!opt_.then_open.empty() && !s_.script.then_open_done) || drew_proxy_ ||
                         (draw_indices_.valid() &&
                          draw_indices_.wait_for(std::chrono::seconds(0)) == std::future_status::ready);
  // Drags get every event at once; a running job redraws its progress at
  // ~15 Hz so the worker keeps the CPU; idle waits for input (waking now and
  // then so the dump file stays fresh).
  // Scripted runs do not wait either, except while a job runs: the worker
  // wakes the loop when it is done (glfwPostEmptyEvent), and busy frames would
  // only take the CPU from it.
  if (interacting || (scripted_ && !s_.work.job)) glfwPollEvents();
  else if (animating) glfwWaitEventsTimeout(s_.work.job ? 1.0 / 5 : 1.0 / 15);
  else glfwWaitEventsTimeout(0.25);

  // Input that arrived during the wait counts now: with the value from before
  // the wait, a click could be left queued until some later event woke the
  // loop again (a lost wake-up).
  interacting = interacting || input_pending();
  poll_job();
  if (s_.wake) s_.quiet_frames = 0;
  s_.wake = false;
  // A software rasteriser makes every frame expensive: draw only when input
  // came in, something runs, or ImGui may still be settling after input.
  if (!scripted_ && !interacting && !animating && s_.quiet_frames >= 4 && !s_.work.job_finished) return;
  s_.work.job_finished = false;
  ++s_.quiet_frames;

  glfwGetWindowSize(window_, &win_w_, &win_h_);
  glfwGetFramebufferSize(window_, &fb_w_, &fb_h_);
  if (win_w_ <= 0 || win_h_ <= 0 || fb_w_ <= 0 || fb_h_ <= 0) {  // minimised: nothing to draw or aim at
    s_.input.events.clear();
    s_.input.drag = DragMode::None;
    return;
  }

  ImGui_ImplOpenGL3_NewFrame();
  // The font texture is on the GPU now: its CPU copy (16 MB at the two
  // sizes the viewer uses) is rebuilt only if the backend asks again.
  if (ImFontAtlas* fonts = ImGui::GetIO().Fonts; fonts->TexPixelsAlpha8 || fonts->TexPixelsRGBA32) fonts->ClearTexData();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();

  process_input();
  if (s_.view.show_ui) {
    build_ui();
  } else {
    s_.view.panel_w = s_.view.menu_h = s_.view.status_h = 0;
    ui_dialogs();  // confirmations must still appear
  }
  if (s_.input.drag == DragMode::Lasso && s_.brush.lasso_points.size() > 1) {
    // The lasso as it is drawn, closed back to its start (window coordinates).
    const float k = float(win_w_) / float(std::max(fb_w_, 1));
    std::vector<ImVec2> pts;
    for (const glm::vec2& q : s_.brush.lasso_points) pts.emplace_back(q.x * k, q.y * k);
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    const ImU32 colour = s_.brush.subtract ? IM_COL32(255, 120, 90, 255) : IM_COL32(120, 200, 255, 255);
    dl->AddPolyline(pts.data(), int(pts.size()), colour, ImDrawFlags_Closed, 2.f);
  }
  ImGui::Render();
  // Turning split view on halves each view's width: refit so neither half
  // cuts the mesh off (and off again, so the single view is not too small).
  if (s_.view.link_cameras != s_.view.link_shown) {
    s_.view.link_shown = s_.view.link_cameras;
    s_.view.camera_b = s_.view.camera;
  }
  if (s_.view.split != s_.view.split_shown) {
    s_.view.split_shown = s_.view.split;
    if (s_.doc.has_mesh()) fit_view();
  }

  const bool uploaded = upload_dirty();
  prewarm_picking();
  draw_proxy_ = renderer_->has_proxy() && camera_moving();
  Rect area = view_area_fb();
  float px = float(fb_w_) / float(win_w_);
  const bool timing = opt_.bench_frames > 0 && s_.script.script_stage >= 2;
  double t0 = timing ? (glFinish(), glfwGetTime()) : 0;
  // On a software rasteriser the 3D views are most of a frame. While nothing
  // that they show changes (no input for a few frames, nothing uploaded) the
  // last image is reused, so progress redraws during a step cost almost
  // nothing and leave the CPU to the filter. Not with a multisampled window
  // (a GPU: drawing is cheap there) nor in scripted runs, except while the
  // frame benchmark steps.
  const bool cacheable = window_samples_ == 0 && (!scripted_ || (opt_.bench_frames > 0 && s_.script.script_stage == 1));
  if (uploaded || s_.quiet_frames <= 4 || !cacheable || draw_proxy_ != drew_proxy_)
    renderer_->invalidate_scene_cache();
  if (cacheable && renderer_->prepare_scene_cache(fb_w_, fb_h_)) {
    if (!renderer_->scene_cache_valid()) {
      renderer_->begin_scene_cache();
      render_scene(fb_w_, fb_h_, area, px, false);
      draw_annotations(fb_w_, fb_h_, area, px);
      renderer_->end_scene_cache();
    }
    renderer_->blit_scene_cache();
  } else {
    render_scene(fb_w_, fb_h_, area, px, false);
    draw_annotations(fb_w_, fb_h_, area, px);
  }
  drew_proxy_ = std::exchange(draw_proxy_, false);  // screenshots below never use it
  double t1 = timing ? (glFinish(), glfwGetTime()) : 0;
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (timing) {
    glFinish();
    bench_.scene_ms += (t1 - t0) * 1000;
    bench_.ui_ms += (glfwGetTime() - t1) * 1000;
  }

  if (s_.shot.requested) {
    s_.shot.requested = false;
    // "window" without the UI: the 3D area as on screen, so the framing matches.
    const Rect va = view_area_fb();
    int w = s_.shot.with_ui ? fb_w_ : int(va.w), h = s_.shot.with_ui ? fb_h_ : int(va.h);
    if (s_.shot.size_mode == 1) w *= 2, h *= 2;
    if (s_.shot.size_mode == 2) w = 3840, h = 2160;
    if (s_.shot.size_mode == 3) w = s_.shot.w, h = s_.shot.h;
    std::filesystem::path p = next_screenshot_path();
    std::string err;
    if (take_screenshot(p, w, h, s_.shot.with_ui, s_.shot.transparent, err)) {
      s_.shot.last = p.string();
      set_status("Saved screenshot " + p.string() + " (" + std::to_string(w) + "x" + std::to_string(h) + ")");
    } else {
      set_status("Screenshot failed: " + err, true);
    }
  }

  glfwSwapBuffers(window_);
  ++s_.frame;
  if (start_draw_indices_) {
    // After the mesh's first frame, which would otherwise share the two
    // cores with it. The proxy simplifies the mesh as loaded.
    start_draw_indices_ = false;
    draw_indices_ = std::async(std::launch::async, [topo = s_.doc.shared_topology(),
                                                    arrays = s_.doc.shared_arrays(PaneId::A)] {
      return draw_indices(*topo, arrays->positions, kProxyTriangles);
    });
  }
}

void Viewer::fit_view() { fit_view(view_area_fb()); }

void Viewer::fit_view(const Rect& area) {
  s_.view.camera.fit_box(to_glm(s_.doc.bbox_min()), to_glm(s_.doc.bbox_max()), view_rects(area)[0].aspect());
  s_.view.camera_b = s_.view.camera;
}

Rect Viewer::view_area_fb() const {
  float sx = float(fb_w_) / float(std::max(win_w_, 1)), sy = float(fb_h_) / float(std::max(win_h_, 1));
  float x = s_.view.panel_w, y = s_.view.menu_h;
  float w = std::max(float(win_w_) - s_.view.panel_w, 16.f);
  float h = std::max(float(win_h_) - s_.view.menu_h - s_.view.status_h, 16.f);
  return {x * sx, y * sy, w * sx, h * sy};
}

Camera& Viewer::view_camera(std::size_t i) {
  return (s_.view.split && !s_.view.link_cameras && i == 1) ? s_.view.camera_b : s_.view.camera;
}
const Camera& Viewer::view_camera(std::size_t i) const {
  return (s_.view.split && !s_.view.link_cameras && i == 1) ? s_.view.camera_b : s_.view.camera;
}

PaneId Viewer::view_pane(std::size_t i) const {
  if (s_.view.split) return i == 0 ? PaneId::A : PaneId::B;
  return s_.doc.active();
}

std::vector<Rect> Viewer::view_rects(const Rect& a) const {
  if (!s_.view.split) return {a};
  float left = std::floor(a.w / 2);
  return {{a.x, a.y, left, a.h}, {a.x + left, a.y, a.w - left, a.h}};
}

bool Viewer::upload_dirty() {
  if (!s_.doc.has_mesh()) return false;
  Renderer& r = *renderer_;
  SceneUploads& u = s_.scene;
  const bool any = u.dirty_topology || u.dirty_before || u.dirty_after || u.dirty_colors_before ||
                   u.dirty_colors_after || u.dirty_highlight;
  bool indices = false;
  if (draw_indices_.valid() && draw_indices_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    const DrawIndices d = draw_indices_.get();
    // Only for the mesh it was made for (a newer load's job may follow).
    if (!u.dirty_topology && d.full.size() == 3 * s_.doc.topology().faces.size()) {
      r.set_draw_indices(d.full, d.proxy);
      indices = true;
      benchmark_.last_indices_ms = d.ms;
      // A mesh small enough to need no proxy gets none: nothing to report.
      if (scripted_ && !d.proxy.empty())
        std::fprintf(stderr, "bmd-studio: draw order and proxy ready: %zu -> %zu faces (error %.2g of the extent) "
                     "in %.0f ms (cache order %.0f ms)\n", d.full.size() / 3, d.proxy.size() / 3, d.proxy_error, d.ms, d.cache_ms);
    }
  }
  if (u.dirty_topology) {
    r.set_topology(s_.doc.topology());
    r.set_texture(s_.doc.texture());
    // The cache order and the proxy on a thread of their own once the first
    // frame is drawn (frame()); the topology's order is drawn until then.
    start_draw_indices_ = true;
    u.dirty_before = u.dirty_after = u.dirty_colors_before = u.dirty_colors_after = u.dirty_highlight = true;
    u.dirty_topology = false;
  }
  // Panes showing the same arrays (after a load, or both reset) draw from
  // one pair of GL buffers; B gets its own again when the two differ.
  if (s_.doc.shared_arrays(PaneId::A) == s_.doc.shared_arrays(PaneId::B)) {
    if (u.dirty_before || u.dirty_after || !r.shares_geometry(PaneId::B)) {
      r.upload_geometry(PaneId::A, s_.doc.before().positions, s_.doc.before().normals);
      r.share_geometry(PaneId::B, PaneId::A);
    }
  } else {
    if (r.shares_geometry(PaneId::B)) u.dirty_after = true;
    if (u.dirty_before) r.upload_geometry(PaneId::A, s_.doc.before().positions, s_.doc.before().normals);
    if (u.dirty_after) r.upload_geometry(PaneId::B, s_.doc.after().positions, s_.doc.after().normals);
  }
  // Colours are not kept once uploaded (4 bytes per vertex a pane): every
  // change recolours the pane (recolor_pane) before it marks it dirty.
  auto colours = [&](PaneId s, std::vector<std::uint8_t>& rgba) {
    if (rgba.empty() || !r.upload_colors(s, rgba)) return;
    std::vector<std::uint8_t>().swap(rgba);
  };
  if (u.dirty_colors_before) colours(PaneId::A, u.before_rgb);
  if (u.dirty_colors_after) colours(PaneId::B, u.after_rgb);
  if (u.dirty_highlight) r.upload_highlight(u.highlight);
  u.dirty_before = u.dirty_after = u.dirty_colors_before = u.dirty_colors_after = u.dirty_highlight = false;
  return any || indices;
}

void Viewer::render_scene(int w, int h, const Rect& area, float pixel_scale, bool transparent, const Rect* shown) {
  renderer_->clear(w, h);
  auto rects = view_rects(area);
  const float shown_aspect = shown ? view_rects(*shown)[0].aspect() : 0.f;
  DrawSettings ds;
  ds.transparent = transparent;
  ds.flat = s_.view.flat_shading;
  ds.wireframe = s_.view.wireframe;
  ds.pixel_scale = pixel_scale;
  ds.proxy = draw_proxy_;
  ds.clockwise_front = s_.doc.flipped();
  if (s_.pick.centre && s_.pick.show_marker) {
    ds.marker = glm::vec3(s_.pick.centre->point);
    if (s_.pick.dragging && s_.pick.end) ds.marker_end = glm::vec3(*s_.pick.end);
  }
  for (std::size_t i = 0; i < rects.size(); ++i) {
    ViewDraw v;
    v.rect = rects[i];
    const Camera& cam = view_camera(i);
    v.view = cam.view();
    v.proj = shown ? cam.projection_containing(rects[i].aspect(), shown_aspect) : cam.projection(rects[i].aspect());
    v.pane = view_pane(i);
    v.vertex_colors = v.pane == PaneId::A ? s_.view.overlay_before : s_.view.overlay_after;
    v.textured = v.vertex_colors && s_.view.overlay == OverlayKind::FileTexture;
    if (v.vertex_colors && s_.view.overlay == OverlayKind::SelfIntersections) {
      v.marks = s_.scene.marks[int(v.pane)];  // made with the overlay's colours (recolor_pane)
      float rgb[3];
      viridis_color(1.f, rgb);  // the legend's "crossing"
      for (int c = 0; c < 3; ++c) v.mark_rgb[c] = rgb[c];
    }
    renderer_->draw_view(v, ds, h);
  }
}

std::filesystem::path Viewer::next_screenshot_path() const {
  std::error_code ec;
  std::filesystem::path dir = opt_.screenshot_dir.empty() ? std::filesystem::current_path(ec)
                                                          : std::filesystem::path(opt_.screenshot_dir);
  return numbered_screenshot_path(dir);
}

bool Viewer::take_screenshot(const std::filesystem::path& path, int w, int h, bool with_ui, bool transparent,
                             std::string& error) {
  if (!renderer_->begin_offscreen(w, h, error)) return false;
  caption_ = scripted_ ? opt_.caption : s_.shot.caption;
  if (with_ui) {
    // The window as it looks, scaled to the target size.
    float kx = float(w) / float(win_w_), ky = float(h) / float(win_h_);
    Rect a = view_area_fb();
    float fx = float(win_w_) / float(fb_w_), fy = float(win_h_) / float(fb_h_);
    Rect area{a.x * fx * kx, a.y * fy * ky, a.w * fx * kx, a.h * fy * ky};
    render_scene(w, h, area, ky, transparent);
    draw_annotations(w, h, area, ky);
    ImDrawData* dd = ImGui::GetDrawData();
    ImVec2 old = dd->FramebufferScale;
    dd->FramebufferScale = ImVec2(kx, ky);
    ImGui_ImplOpenGL3_RenderDrawData(dd);
    dd->FramebufferScale = old;
  } else {
    // The 3D views alone. F12 keeps at least what is on screen in view; a
    // scripted run has framed the camera for the image already.
    float k = std::max(0.75f, float(h) / float(std::max(win_h_, 1)));
    Rect area{0, 0, float(w), float(h)};
    const Rect shown = view_area_fb();
    render_scene(w, h, area, k, transparent, scripted_ ? nullptr : &shown);
    draw_annotations(w, h, area, k);
  }
  caption_ = false;
  std::vector<std::uint8_t> rgba;
  renderer_->end_offscreen(rgba);
  glViewport(0, 0, fb_w_, fb_h_);
  return write_png(path, w, h, rgba, transparent, error);
}

}  // namespace bmd::viewer
