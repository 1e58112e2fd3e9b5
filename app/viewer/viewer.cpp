#include "viewer.h"

#include "colormap.h"
#include "screenshot.h"
#include "state_dump.h"

#include "core/errors.h"
#include "core/estimate.h"
#include "core/io.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

namespace bmd::viewer {

// Gives the GLFW callbacks (plain functions) access to the event queue.
struct UiAccess {
  static ViewerState& state(Viewer& v) { return v.s_; }
};

namespace {

Viewer* viewer_of(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

glm::vec2 cursor_of(GLFWwindow* w) {
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  return {float(x), float(y)};
}

// Our callbacks only queue events; ImGui's backend (installed after them)
// chains to these. Queuing keeps press+release pairs that arrive within one
// poll (as xdotool sends them) from being lost.
void on_key(GLFWwindow* w, int key, int /*scancode*/, int action, int mods) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.wake = true;
  if (action == GLFW_RELEASE) return;
  s.events.push_back({InputEvent::Type::Key, key, mods, cursor_of(w), glfwGetTime()});
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.wake = true;
  auto t = action == GLFW_PRESS ? InputEvent::Type::Press : InputEvent::Type::Release;
  s.events.push_back({t, button, mods, cursor_of(w), glfwGetTime()});
}

void on_wake(GLFWwindow* w) { UiAccess::state(*viewer_of(w)).wake = true; }
void on_cursor(GLFWwindow* w, double, double) { on_wake(w); }
void on_scroll(GLFWwindow* w, double, double) { on_wake(w); }
void on_size(GLFWwindow* w, int, int) { on_wake(w); }
void on_focus(GLFWwindow* w, int) { on_wake(w); }

void on_drop(GLFWwindow* w, int count, const char** paths) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.wake = true;
  for (int i = 0; i < count; ++i) s.dropped.emplace_back(paths[i]);
}

glm::dvec3 to_glm(const Vec3& v) { return {v[0], v[1], v[2]}; }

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

std::filesystem::path recent_file() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path base = xdg && *xdg ? xdg : (home ? std::filesystem::path(home) / ".config" : "");
  if (base.empty()) return {};
  return base / "bmd-studio" / "recent.txt";
}

}  // namespace

Viewer::Viewer(Options opt) : opt_(std::move(opt)) {
  scripted_ = !opt_.screenshot.empty() || opt_.bench_frames > 0;
  std::error_code ec;
  s_.browse_dir = std::filesystem::current_path(ec);
  s_.pick.mode = opt_.pick_mode;
  s_.shot_with_ui = opt_.with_ui;  // also the F12 default
  s_.shot_transparent = opt_.transparent;
  load_recent();
}

Viewer::~Viewer() {
  s_.job.reset();  // joins the worker before the GL context goes
  if (window_) {
    renderer_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
}

bool Viewer::init_window() {
  glfwSetErrorCallback([](int code, const char* msg) { std::fprintf(stderr, "GLFW error %d: %s\n", code, msg); });
  if (!glfwInit()) {
    std::fprintf(stderr, "bmd-studio: cannot initialise GLFW (is DISPLAY set?)\n");
    return false;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);  // high-DPI: logical window size
  if (!opt_.screenshot.empty()) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);  // scripted: render offscreen only
  // --msaa auto (-1): 4 samples on a GPU, none on a software rasteriser, where
  // they double the cost of a frame. Screenshots always use a 4x FBO.
  for (int attempt = 0; attempt < 2; ++attempt) {
    int samples = opt_.msaa >= 0 ? opt_.msaa : (attempt == 0 ? 4 : 0);
    glfwWindowHint(GLFW_SAMPLES, samples);
    window_ = glfwCreateWindow(opt_.window_w, opt_.window_h, "bmd-studio", nullptr, nullptr);
    if (!window_) break;
    glfwMakeContextCurrent(window_);
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    gl_renderer_ = r ? r : "?";
    window_samples_ = samples;
    bool software = gl_renderer_.find("llvmpipe") != std::string::npos ||
                    gl_renderer_.find("softpipe") != std::string::npos ||
                    gl_renderer_.find("swrast") != std::string::npos;
    if (opt_.msaa >= 0 || !software || samples == 0) break;
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(window_);
    window_ = nullptr;
  }
  if (!window_) {
    std::fprintf(stderr, "bmd-studio: cannot create an OpenGL 3.3 core window\n");
    glfwTerminate();
    return false;
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(opt_.bench_frames > 0 ? 0 : 1);
  glfwSetWindowUserPointer(window_, this);
  glfwSetKeyCallback(window_, on_key);
  glfwSetMouseButtonCallback(window_, on_mouse_button);
  glfwSetDropCallback(window_, on_drop);
  glfwSetCursorPosCallback(window_, on_cursor);
  glfwSetScrollCallback(window_, on_scroll);
  glfwSetFramebufferSizeCallback(window_, on_size);
  glfwSetWindowFocusCallback(window_, on_focus);
  glfwSetWindowRefreshCallback(window_, on_wake);

  float sx = 1, sy = 1;
  glfwGetWindowContentScale(window_, &sx, &sy);
  content_scale_ = std::max(1.f, std::max(sx, sy));

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini littering the working directory
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0;
  style.FrameRounding = 3;
  style.GrabRounding = 3;
  style.FramePadding = ImVec2(6, 4);
  style.ItemSpacing = ImVec2(8, 6);
  style.WindowBorderSize = 0;
  style.Colors[ImGuiCol_WindowBg] = ImVec4(0.11f, 0.115f, 0.125f, 0.97f);
  style.Colors[ImGuiCol_Header] = ImVec4(0.22f, 0.30f, 0.42f, 0.8f);
  style.ScaleAllSizes(content_scale_);

  // DejaVu has the Greek letters the panel uses (sigma, rho); ProggyClean does not.
  static const ImWchar ranges[] = {0x0020, 0x00FF, 0x0370, 0x03FF, 0x2000, 0x206F,
                                   0x2190, 0x21FF, 0x2200, 0x22FF, 0x25A0, 0x25FF, 0};
  const char* font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  std::error_code ec;
  if (std::filesystem::exists(font, ec)) {
    io.Fonts->AddFontFromFileTTF(font, 15.f * content_scale_, nullptr, ranges);
    // A large copy for view labels, so 4K screenshots get crisp text.
    label_font_ = io.Fonts->AddFontFromFileTTF(font, 48.f, nullptr, ranges);
  } else {
    io.Fonts->AddFontDefault();
  }

  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  renderer_ = std::make_unique<Renderer>();
  std::string err;
  if (!renderer_->init(err)) {
    std::fprintf(stderr, "bmd-studio: shader error: %s\n", err.c_str());
    return false;
  }
  return true;
}

int Viewer::run() {
  if (!init_window()) return 1;
  start_load(opt_.mesh.empty() ? default_mesh_path() : std::filesystem::path(opt_.mesh));

  using clock = std::chrono::steady_clock;
  int bench_done = -1;
  clock::time_point bench_t0;
  while (!s_.quit) {
    frame();
    if (opt_.bench_frames > 0 && s_.step_frame_t0 >= 0) {
      // The frame that showed a step's result has been drawn: time from the
      // step's request to that frame on screen.
      glFinish();
      std::printf("case=viewer-step V=%zu iteration=%d ms_step_to_frame=%.1f renderer=\"%s\"\n", s_.doc.current().n_vertices(),
                  s_.doc.iteration(), (glfwGetTime() - s_.step_frame_t0) * 1000.0, gl_renderer_.c_str());
      std::fflush(stdout);
      s_.step_frame_t0 = -1;
    }
    if (opt_.bench_frames > 0 && s_.overlay_pending && s_.overlay_frame_t0 >= 0) {
      glFinish();
      std::printf("case=viewer-overlay V=%zu iteration=%d ms_step_to_overlay=%.1f\n", s_.doc.current().n_vertices(),
                  s_.doc.iteration(), (glfwGetTime() - s_.overlay_frame_t0) * 1000.0);
      std::fflush(stdout);
      s_.overlay_frame_t0 = -1;
      s_.overlay_pending = false;
    }
    if (glfwWindowShouldClose(window_)) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      request_quit();
    }
    if (opt_.bench_frames > 0 && s_.script_stage >= 2) {
      // Frames only count once the mesh is in and idle; glFinish makes the
      // CPU wait for llvmpipe so the time is the real cost of a frame.
      glFinish();
      if (bench_done < 0) {
        bench_done = 0;
        bench_t0 = clock::now();
      } else if (++bench_done >= opt_.bench_frames) {
        double ms = std::chrono::duration<double, std::milli>(clock::now() - bench_t0).count() / bench_done;
        std::printf("bench: %d frames, %.2f ms/frame (%.1f fps; 3D view %.2f ms, ImGui %.2f ms), %zu vertices, "
                    "%zu faces, framebuffer %dx%d, %d samples, %s%s%s\n",
                    bench_done, ms, 1000.0 / ms, bench_scene_ms_ / (bench_done + 1), bench_ui_ms_ / (bench_done + 1),
                    s_.doc.current().n_vertices(), s_.doc.current().n_faces(), fb_w_, fb_h_, window_samples_, gl_renderer_.c_str(),
                    s_.split ? ", split" : "",
                    s_.wireframe ? ", wireframe" : "");
        s_.quit = true;
      }
    }
  }
  return s_.exit_code;
}

void Viewer::set_status(std::string s, bool error) {
  s_.status = std::move(s);
  s_.status_is_error = error;
  if (scripted_ || error) std::fprintf(stderr, "bmd-studio: %s\n", s_.status.c_str());
}

// ---------------------------------------------------------------- the frame

void Viewer::frame() {
  const bool interacting = s_.drag != DragMode::None || !s_.events.empty() || !s_.dropped.empty();
  const bool animating = s_.job || s_.playing || s_.run_remaining > 0 || s_.shot_requested || s_.frame < 3 ||
                         (!opt_.then_open.empty() && !s_.then_open_done);
  // Drags get every event at once; a running job redraws its progress at
  // ~15 Hz so the worker keeps the CPU; idle waits for input (waking now and
  // then so the dump file stays fresh).
  // Scripted runs do not wait either, except while a job runs: the worker
  // wakes the loop when it is done (glfwPostEmptyEvent), and busy frames would
  // only take the CPU from it.
  if (interacting || (scripted_ && !s_.job)) glfwPollEvents();
  else if (animating) glfwWaitEventsTimeout(s_.job ? 1.0 / 5 : 1.0 / 15);
  else glfwWaitEventsTimeout(0.25);

  poll_job();
  if (s_.wake) s_.quiet_frames = 0;
  s_.wake = false;
  // A software rasteriser makes every frame expensive: draw only when input
  // came in, something runs, or ImGui may still be settling after input.
  if (!scripted_ && !interacting && !animating && s_.quiet_frames >= 4 && !s_.job_finished) {
    write_dump();
    return;
  }
  s_.job_finished = false;
  ++s_.quiet_frames;

  glfwGetWindowSize(window_, &win_w_, &win_h_);
  glfwGetFramebufferSize(window_, &fb_w_, &fb_h_);
  if (win_w_ <= 0 || win_h_ <= 0 || fb_w_ <= 0 || fb_h_ <= 0) {  // minimised: nothing to draw or aim at
    if (s_.job && s_.step_geometry_shown) s_.job->geometry_drawn();
    s_.events.clear();
    s_.drag = DragMode::None;
    write_dump();
    return;
  }

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();

  process_input();
  if (s_.show_ui) {
    build_ui();
  } else {
    s_.panel_w = s_.menu_h = s_.status_h = 0;
    ui_dialogs();  // confirmations must still appear
  }
  ImGui::Render();

  const bool uploaded = upload_dirty();
  Rect area = view_area_fb();
  float px = float(fb_w_) / float(win_w_);
  const bool timing = opt_.bench_frames > 0 && s_.script_stage >= 2;
  double t0 = timing ? (glFinish(), glfwGetTime()) : 0;
  // On a software rasteriser the 3D views are most of a frame. While nothing
  // that they show changes (no input for a few frames, nothing uploaded) the
  // last image is reused, so progress redraws during a step cost almost
  // nothing and leave the CPU to the filter. Not with a multisampled window
  // (a GPU: drawing is cheap there) nor in scripted runs, except while the
  // frame benchmark steps.
  const bool cacheable = window_samples_ == 0 && (!scripted_ || (opt_.bench_frames > 0 && s_.script_stage == 1));
  if (uploaded || s_.quiet_frames <= 4 || !cacheable) scene_cache_.valid = false;
  if (cacheable && ensure_scene_cache(fb_w_, fb_h_)) {
    if (!scene_cache_.valid) {
      glBindFramebuffer(GL_FRAMEBUFFER, scene_cache_.fbo);
      render_scene(fb_w_, fb_h_, area, px, false);
      draw_annotations(fb_w_, fb_h_, area, px);
      scene_cache_.valid = true;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, scene_cache_.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, fb_w_, fb_h_, 0, 0, fb_w_, fb_h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  } else {
    render_scene(fb_w_, fb_h_, area, px, false);
    draw_annotations(fb_w_, fb_h_, area, px);
  }
  double t1 = timing ? (glFinish(), glfwGetTime()) : 0;
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (timing) {
    glFinish();
    bench_scene_ms_ += (t1 - t0) * 1000;
    bench_ui_ms_ += (glfwGetTime() - t1) * 1000;
  }

  // After Render(): scripted screenshots may include this frame's UI draw data.
  run_script();
  if (s_.shot_requested) {
    s_.shot_requested = false;
    int w = fb_w_, h = fb_h_;
    if (s_.shot_size_mode == 1) w *= 2, h *= 2;
    if (s_.shot_size_mode == 2) w = 3840, h = 2160;
    if (s_.shot_size_mode == 3) w = s_.shot_w, h = s_.shot_h;
    std::filesystem::path p = next_screenshot_path();
    std::string err;
    if (take_screenshot(p, w, h, s_.shot_with_ui, s_.shot_transparent, err)) {
      s_.last_screenshot = p.string();
      set_status("Saved screenshot " + p.string() + " (" + std::to_string(w) + "x" + std::to_string(h) + ")");
    } else {
      set_status("Screenshot failed: " + err, true);
    }
  }

  glfwSwapBuffers(window_);
  if (s_.job && s_.step_geometry_shown) s_.job->geometry_drawn();
  write_dump();
  ++s_.frame;
}

void Viewer::fit_view() { fit_view(view_area_fb()); }

void Viewer::fit_view(const Rect& area) {
  s_.camera.fit_box(to_glm(s_.doc.bbox_min()), to_glm(s_.doc.bbox_max()), view_rects(area)[0].aspect());
}

Rect Viewer::view_area_fb() const {
  float sx = float(fb_w_) / float(std::max(win_w_, 1)), sy = float(fb_h_) / float(std::max(win_h_, 1));
  float x = s_.panel_w, y = s_.menu_h;
  float w = std::max(float(win_w_) - s_.panel_w, 16.f);
  float h = std::max(float(win_h_) - s_.menu_h - s_.status_h, 16.f);
  return {x * sx, y * sy, w * sx, h * sy};
}

std::vector<Rect> Viewer::view_rects(const Rect& a) const {
  if (!s_.split) return {a};
  float left = std::floor(a.w / 2);
  return {{a.x, a.y, left, a.h}, {a.x + left, a.y, a.w - left, a.h}};
}

bool Viewer::upload_dirty() {
  if (!s_.doc.has_mesh()) return false;
  Renderer& r = *renderer_;
  const bool any = s_.dirty_topology || s_.dirty_before || s_.dirty_after || s_.dirty_colors || s_.dirty_highlight;
  if (s_.dirty_topology) {
    r.set_topology(s_.doc.topology());
    s_.dirty_before = s_.dirty_after = s_.dirty_colors = s_.dirty_highlight = true;
    s_.dirty_colors_after_only = false;
    s_.dirty_topology = false;
  }
  if (s_.dirty_before) r.upload_geometry(Slot::Before, s_.doc.before().positions, s_.doc.before().normals);
  if (s_.dirty_after) r.upload_geometry(Slot::After, s_.doc.after().positions, s_.doc.after().normals);
  if (s_.dirty_colors) {
    if (!s_.dirty_colors_after_only) r.upload_colors(Slot::Before, s_.before_rgb);
    r.upload_colors(Slot::After, s_.after_rgb);
  }
  if (s_.dirty_highlight) {
    r.upload_highlight(Slot::Before, s_.highlight);
    r.upload_highlight(Slot::After, s_.highlight);
  }
  s_.dirty_before = s_.dirty_after = s_.dirty_colors = s_.dirty_highlight = false;
  s_.dirty_colors_after_only = false;
  return any;
}

bool Viewer::ensure_scene_cache(int w, int h) {
  SceneCache& c = scene_cache_;
  if (c.fbo && c.w == w && c.h == h) return true;
  if (c.fbo) {
    glDeleteFramebuffers(1, &c.fbo);
    glDeleteTextures(1, &c.color);
    glDeleteRenderbuffers(1, &c.depth);
    c = SceneCache{};
  }
  glGenFramebuffers(1, &c.fbo);
  glGenTextures(1, &c.color);
  glBindTexture(GL_TEXTURE_2D, c.color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glGenRenderbuffers(1, &c.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, c.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c.color, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, c.depth);
  const bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  c.w = w;
  c.h = h;
  c.valid = false;
  return ok;
}

void Viewer::render_scene(int w, int h, const Rect& area, float pixel_scale, bool transparent) {
  renderer_->clear(w, h);
  auto rects = view_rects(area);
  DrawSettings ds;
  ds.transparent = transparent;
  ds.flat = s_.flat_shading;
  ds.wireframe = s_.wireframe;
  ds.pixel_scale = pixel_scale;
  if (s_.pick.center && s_.pick.show_marker) {
    ds.marker = glm::vec3(s_.pick.center->point);
    if (s_.pick.dragging && s_.pick.end) ds.marker_end = glm::vec3(*s_.pick.end);
  }
  for (std::size_t i = 0; i < rects.size(); ++i) {
    ViewDraw v;
    v.rect = rects[i];
    v.view = s_.camera.view();
    v.proj = s_.camera.projection(rects[i].aspect());
    v.slot = (s_.split && i == 0) ? Slot::Before : Slot::After;
    v.vertex_colors = v.slot == Slot::Before ? s_.overlay_before : s_.overlay_after;
    renderer_->draw_view(v, ds, h);
  }
}

// View labels and the colour bar: drawn with ImGui's font into any target
// (window or screenshot FBO) through stand-alone draw lists. Each view gets its
// own list in view-local coordinates, placed by DisplayPos, so both halves of
// a split view rasterise their text at the same pixel phase.
namespace {
void render_draw_list(ImDrawList& dl, int w, int h, float scale, ImVec2 origin_px) {
  ImDrawList* lists[] = {&dl};
  ImDrawData dd;
  dd.Valid = true;
  dd.CmdLists = lists;
  dd.CmdListsCount = 1;
  dd.TotalVtxCount = dl.VtxBuffer.Size;
  dd.TotalIdxCount = dl.IdxBuffer.Size;
  dd.DisplayPos = ImVec2(-origin_px.x / scale, -origin_px.y / scale);
  dd.DisplaySize = ImVec2(float(w) / scale, float(h) / scale);
  dd.FramebufferScale = ImVec2(scale, scale);
  ImGui_ImplOpenGL3_RenderDrawData(&dd);
}
}  // namespace

void Viewer::draw_annotations(int w, int h, const Rect& area_fb, float scale) {
  if (!s_.doc.has_mesh()) return;
  auto rects = view_rects(area_fb);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    ImDrawList dl(ImGui::GetDrawListSharedData());
    dl._ResetForNewFrame();
    Rect local{0, 0, std::floor(rects[i].w / scale), std::floor(rects[i].h / scale)};
    dl.PushClipRect(ImVec2(0, 0), ImVec2(local.w, local.h));
    dl.PushTextureID(ImGui::GetIO().Fonts->TexID);
    build_annotations(dl, local, int(i));
    render_draw_list(dl, w, h, scale, ImVec2(rects[i].x, rects[i].y));
  }
  if (s_.pick.dragging && s_.pick.center && s_.pick.end && !scripted_) {
    // Live readout beside the cursor while picking (window only).
    ImDrawList dl(ImGui::GetDrawListSharedData());
    dl._ResetForNewFrame();
    dl.PushClipRect(ImVec2(0, 0), ImVec2(float(w) / scale, float(h) / scale));
    dl.PushTextureID(ImGui::GetIO().Fonts->TexID);
    ImFont* font = label_font_ ? label_font_ : ImGui::GetFont();
    char buf[128];
    glm::vec2 c = s_.camera.project(*s_.pick.end, s_.drag_rect) / scale;
    if (s_.pick.estimate)
      std::snprintf(buf, sizeof buf, "σc = %.4g   σs = %.4g   (%zu vertices)", s_.pick.radius,
                    s_.pick.estimate->sigma_s, s_.pick.estimate->neighbours);
    else
      std::snprintf(buf, sizeof buf, "σc = %.4g", s_.pick.radius);
    ImVec2 p(c.x + 14, c.y + 10);
    ImVec2 ts = font->CalcTextSizeA(15.f, 1e9f, 0, buf);
    dl.AddRectFilled(ImVec2(p.x - 5, p.y - 3), ImVec2(p.x + ts.x + 5, p.y + ts.y + 3), IM_COL32(15, 16, 18, 210), 4);
    dl.AddText(font, 15.f, p, IM_COL32(255, 220, 120, 255), buf);
    render_draw_list(dl, w, h, scale, ImVec2(0, 0));
  }
}

void Viewer::build_annotations(ImDrawList& dl, const Rect& r, int view_index) {
  ImFont* font = label_font_ ? label_font_ : ImGui::GetFont();
  const float fs = 17.f;  // logical px
  const float pad = 8.f;
  char buf[128];
  const bool before = s_.split && view_index == 0;
  if (s_.split) {
    if (before) std::snprintf(buf, sizeof buf, "before  ·  as loaded");
    else std::snprintf(buf, sizeof buf, "after  ·  iteration %d", s_.doc.iteration());
    ImVec2 ts = font->CalcTextSizeA(fs, 1e9f, 0, buf);
    ImVec2 p(std::floor(r.x + (r.w - ts.x) / 2), r.y + 12);
    dl.AddRectFilled(ImVec2(p.x - pad, p.y - pad / 2), ImVec2(p.x + ts.x + pad, p.y + ts.y + pad / 2),
                     IM_COL32(15, 16, 18, 190), 6.f);
    dl.AddText(font, fs, p, before ? IM_COL32(200, 205, 215, 255) : IM_COL32(255, 255, 255, 255), buf);
  }
  const bool overlay = before ? s_.overlay_before : s_.overlay_after;
  if (!overlay) return;
  // Colour bar legend at the lower right of this view.
  const float bar_w = 12, bar_h = std::floor(std::min(150.f, r.h * 0.3f));
  const float fs_small = 14.f;
  float x1 = r.x + r.w - 18, x0 = x1 - bar_w;
  float y0 = r.y + r.h - bar_h - 24, y1 = y0 + bar_h;
  const char* title = "mean curvature H";
  ImVec2 tts = font->CalcTextSizeA(fs_small, 1e9f, 0, title);
  float label_w = font->CalcTextSizeA(fs_small, 1e9f, 0, "+0.000").x;
  float box_x0 = std::min(x0 - label_w - 14, x1 - tts.x - 4);
  dl.AddRectFilled(ImVec2(box_x0 - 6, y0 - tts.y - 16), ImVec2(x1 + 8, y1 + 10), IM_COL32(15, 16, 18, 170), 6.f);
  dl.AddText(font, fs_small, ImVec2(x1 - tts.x, y0 - tts.y - 10), IM_COL32(230, 230, 230, 255), title);
  const int segs = 24;
  auto col = [](const float* c) { return IM_COL32(int(c[0] * 255), int(c[1] * 255), int(c[2] * 255), 255); };
  for (int k = 0; k < segs; ++k) {
    float c0[3], c1[3];
    diverging_color(1.f - 2.f * float(k) / segs, c0);
    diverging_color(1.f - 2.f * float(k + 1) / segs, c1);
    float ya = y0 + bar_h * float(k) / segs, yb = y0 + bar_h * float(k + 1) / segs;
    dl.AddRectFilledMultiColor(ImVec2(x0, ya), ImVec2(x1, yb), col(c0), col(c0), col(c1), col(c1));
  }
  dl.AddRect(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(0, 0, 0, 200));
  const float R = s_.curvature_range;
  const float ticks[3] = {R, 0.f, -R};
  for (int k = 0; k < 3; ++k) {
    float y = std::floor(y0 + bar_h * float(k) / 2.f);
    if (k == 1) std::snprintf(buf, sizeof buf, "0");
    else std::snprintf(buf, sizeof buf, "%+.3g", double(ticks[k]));
    ImVec2 ts = font->CalcTextSizeA(fs_small, 1e9f, 0, buf);
    dl.AddLine(ImVec2(x0 - 4, y), ImVec2(x0, y), IM_COL32(230, 230, 230, 255));
    dl.AddText(font, fs_small, ImVec2(x0 - 7 - ts.x, y - ts.y / 2), IM_COL32(230, 230, 230, 255), buf);
  }
}

// ---------------------------------------------------------------- input

void Viewer::process_input() {
  ImGuiIO& io = ImGui::GetIO();
  std::vector<InputEvent> events;
  events.swap(s_.events);
  for (const auto& e : events) handle_event(e);
  update_drag();

  if (s_.doc.has_mesh() && !io.WantCaptureMouse && io.MouseWheel != 0 && s_.drag == DragMode::None) {
    glm::vec2 c = cursor_of(window_) * (float(fb_w_) / float(win_w_));
    for (const Rect& r : view_rects(view_area_fb())) {
      if (!r.contains(c)) continue;
      const Mesh& m = (s_.split && r.x == view_area_fb().x) ? s_.doc.original() : s_.doc.current();
      auto hit = pick(m, s_.doc.triangles(), s_.camera.ray(c, r));
      glm::dvec3 anchor = hit ? hit->point : s_.camera.on_view_plane(c, r, s_.camera.target);
      s_.camera.zoom_toward(anchor, std::pow(0.87, double(io.MouseWheel)));
    }
  }
  if (!s_.dropped.empty()) {
    std::string p = s_.dropped.back();
    s_.dropped.clear();
    request_open(p);
  }
}

std::optional<Hit> Viewer::pick_at(glm::vec2 c, Slot* slot_out, Rect* rect_out) {
  auto rects = view_rects(view_area_fb());
  for (std::size_t i = 0; i < rects.size(); ++i) {
    if (!rects[i].contains(c)) continue;
    Slot slot = (s_.split && i == 0) ? Slot::Before : Slot::After;
    if (slot_out) *slot_out = slot;
    if (rect_out) *rect_out = rects[i];
    const Mesh& m = slot == Slot::Before ? s_.doc.original() : s_.doc.current();
    return pick(m, s_.doc.triangles(), s_.camera.ray(c, rects[i]));
  }
  return std::nullopt;
}

void Viewer::handle_event(const InputEvent& e) {
  ImGuiIO& io = ImGui::GetIO();
  if (e.type == InputEvent::Type::Key) {
    handle_key(e.code, e.mods);
    return;
  }
  glm::vec2 c = e.pos * (float(fb_w_) / float(win_w_));
  if (e.type == InputEvent::Type::Release) {
    if (s_.drag != DragMode::None && e.code == s_.drag_button) {
      if (s_.drag == DragMode::Pick) {
        update_pick(c);
        commit_pick();
      }
      s_.drag = DragMode::None;
      s_.drag_button = -1;
    }
    return;
  }
  // Press: the camera and picking only get what ImGui does not want.
  if (io.WantCaptureMouse || s_.drag != DragMode::None || !s_.doc.has_mesh()) return;
  Rect rect;
  bool inside = false;
  for (const Rect& r : view_rects(view_area_fb()))
    if (r.contains(c)) rect = r, inside = true;
  if (!inside) return;
  s_.drag_rect = rect;
  s_.drag_last = c;
  s_.drag_button = e.code;
  if (e.code == GLFW_MOUSE_BUTTON_LEFT) {
    bool ctrl = (e.mods & GLFW_MOD_CONTROL) != 0;
    if (s_.pick.mode || ctrl) {
      if (s_.job) {
        set_status("Busy: wait for the current step before picking", true);
        s_.drag_button = -1;
        return;
      }
      Slot slot = Slot::After;
      auto hit = pick_at(c, &slot, nullptr);
      if (!hit) {
        set_status("Pick: press on the surface, on a region that should be smooth", true);
        s_.drag_button = -1;
        return;
      }
      s_.pick.center = hit;
      s_.pick.nearest_corner = -1;
      double best = 1e300;
      for (int k = 0; k < 3; ++k) {
        int vi = int(s_.doc.triangles()[3 * std::size_t(hit->face) + std::size_t(k)]);
        const Mesh& m = slot == Slot::Before ? s_.doc.original() : s_.doc.current();
        double d = glm::length(to_glm(m.point(Mesh::VertexHandle(vi))) - hit->point);
        if (d < best) best = d, s_.pick.nearest_corner = vi;
      }
      s_.pick.slot = slot;
      s_.pick.end = hit->point;
      s_.pick.end_on_surface = true;
      s_.pick.radius = 0;
      s_.pick.estimate.reset();
      s_.pick.error.clear();
      s_.pick.dragging = true;
      s_.pick.show_marker = true;
      set_highlight({});
      s_.drag = DragMode::Pick;
      set_status("Picking: drag outward to set the radius, release to commit");
      return;
    }
    bool dbl = e.time - s_.last_left_press < 0.35 && glm::length(e.pos - s_.last_left_pos) < 6;
    s_.last_left_press = e.time;
    s_.last_left_pos = e.pos;
    if (dbl) {
      if (auto hit = pick_at(c)) {
        s_.camera.set_center(hit->point);
        set_status("Rotation centre set");
      }
      s_.last_left_press = -1;
      s_.drag_button = -1;
      return;
    }
    s_.drag = DragMode::Rotate;
  } else if (e.code == GLFW_MOUSE_BUTTON_RIGHT || e.code == GLFW_MOUSE_BUTTON_MIDDLE) {
    s_.drag = DragMode::Pan;
  } else {
    s_.drag_button = -1;
  }
}

void Viewer::update_drag() {
  if (s_.drag == DragMode::None) return;
  glm::vec2 c = cursor_of(window_) * (float(fb_w_) / float(win_w_));
  if (c == s_.drag_last) return;
  switch (s_.drag) {
    case DragMode::Rotate: s_.camera.rotate(s_.drag_last, c, s_.drag_rect); break;
    case DragMode::Pan: s_.camera.pan(c - s_.drag_last, s_.drag_rect); break;
    case DragMode::Pick: update_pick(c); break;
    case DragMode::None: break;
  }
  s_.drag_last = c;
}

void Viewer::update_pick(glm::vec2 c) {
  PickState& p = s_.pick;
  if (!p.center) return;
  const Mesh& m = p.slot == Slot::Before ? s_.doc.original() : s_.doc.current();
  auto hit = pick(m, s_.doc.triangles(), s_.camera.ray(c, s_.drag_rect));
  // On the surface where there is one; where the cursor leaves the mesh, on
  // the view-aligned plane through the centre.
  glm::dvec3 end = hit ? hit->point : s_.camera.on_view_plane(c, s_.drag_rect, p.center->point);
  p.end = end;
  p.end_on_surface = hit.has_value();
  double radius = glm::length(end - p.center->point);
  if (radius == p.radius) return;
  p.radius = radius;
  if (radius <= 0) {
    p.estimate.reset();
    set_highlight({});
    return;
  }
  try {
    const glm::dvec3& b = p.center->bary;
    p.estimate = s_.doc.estimate_on_face(p.slot, p.center->face, Vec3(b.x, b.y, b.z), radius);
    p.error.clear();
    set_highlight(p.estimate->vertices);
  } catch (const Error& e) {
    p.estimate.reset();
    p.error = e.what();
  }
}

void Viewer::commit_pick() {
  PickState& p = s_.pick;
  p.dragging = false;
  if (!p.center) return;
  switch (s_.doc.apply_pick(p.radius, p.estimate ? &*p.estimate : nullptr)) {
    case PickOutcome::NoRadius:
      set_status(p.error.empty() ? "Pick: drag outward from the centre to set a radius; parameters unchanged"
                                 : "Pick: " + p.error, true);
      return;
    case PickOutcome::NoSigmaS:
      set_status("Pick: no vertices within the radius, so no σs; drag further. Parameters unchanged", true);
      return;
    case PickOutcome::Applied: break;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, "Picked: σc = %.5g, σs = %.5g, ρ = 2σc = %.5g (%zu vertices)%s",
                s_.doc.params.sigma_c, s_.doc.params.sigma_s, s_.doc.params.rho, p.estimate->neighbours,
                s_.doc.params.adaptive ? " (adaptive mode is on and ignores them)" : "");
  set_status(buf);
}

void Viewer::set_highlight(const std::vector<int>& vertices) {
  s_.highlight.assign(s_.doc.current().n_vertices(), 0.f);
  for (int v : vertices)
    if (v >= 0 && std::size_t(v) < s_.highlight.size()) s_.highlight[std::size_t(v)] = 1.f;
  s_.pick.highlight_on = !vertices.empty();
  s_.dirty_highlight = true;
}

void Viewer::handle_key(int key, int mods) {
  ImGuiIO& io = ImGui::GetIO();
  const bool ctrl = (mods & GLFW_MOD_CONTROL) != 0, shift = (mods & GLFW_MOD_SHIFT) != 0;
  // Quit works everywhere, even over a dialog.
  if (ctrl && key == GLFW_KEY_Q) {
    request_quit();
    return;
  }
  if (key == GLFW_KEY_ENTER || key == GLFW_KEY_KP_ENTER) s_.key_enter = true;
  if (key == GLFW_KEY_ESCAPE) s_.key_escape = true;
  // Screenshots work over dialogs too (to document them), but not while typing.
  if (key == GLFW_KEY_F12 && !io.WantTextInput) {
    s_.shot_requested = true;
    return;
  }
  if (io.WantCaptureKeyboard || !s_.open_dialog.empty()) return;  // a text field or dialog has the keyboard
  if (ctrl) {
    switch (key) {
      case GLFW_KEY_Z: shift ? redo() : undo(); break;
      case GLFW_KEY_Y: redo(); break;
      case GLFW_KEY_S: s_.popup_to_open = "Save mesh"; break;
      case GLFW_KEY_O: s_.popup_to_open = "Open mesh"; break;
      default: break;
    }
    return;
  }
  switch (key) {
    case GLFW_KEY_SPACE:
      if (s_.job) set_status("Busy: a step is already running");
      else start_step();
      break;
    case GLFW_KEY_F: fit_view(); break;
    case GLFW_KEY_P: s_.pick.mode = !s_.pick.mode; break;
    case GLFW_KEY_TAB: s_.show_ui = !s_.show_ui; break;
    case GLFW_KEY_ESCAPE:
      if (s_.job) s_.job->cancel();
      s_.playing = false;
      s_.run_remaining = 0;
      break;
    default: break;
  }
}

// ---------------------------------------------------------------- jobs

void Viewer::poll_job() {
  if (s_.job && s_.job->kind() == Job::Kind::Step && !s_.step_geometry_shown && s_.job->geometry_ready()) {
    s_.step_geometry_shown = true;
    s_.job_finished = true;  // draw it now
    apply_step_geometry(std::move(*s_.job->step_geometry));
  }
  if (s_.job && s_.job->done()) {
    s_.job_finished = true;
    std::unique_ptr<Job> job = std::move(s_.job);
    job->join();
    if (!job->error.empty()) {
      s_.playing = false;
      s_.run_remaining = 0;
      if (job->kind() == Job::Kind::Load && job->cancelled) {
        set_status(s_.doc.has_mesh() ? "Open cancelled; kept the current mesh" : "Open cancelled");
      } else if (job->kind() == Job::Kind::Load) {
        set_status("Open failed: " + job->error + (s_.doc.has_mesh() ? " (kept the current mesh)" : ""), true);
        s_.error_message = "Could not open the mesh.\n\n" + job->error;
        s_.popup_to_open = "Error";
        if (scripted_) {
          s_.exit_code = 1;
          s_.quit = true;
        }
      } else if (job->cancelled) {
        set_status("Step cancelled; the mesh is unchanged");
      } else {
        set_status("Step failed: " + job->error, true);
        if (scripted_) {
          s_.exit_code = 1;
          s_.quit = true;
        }
      }
    } else if (job->load_result) {
      apply_load(std::move(*job->load_result));
    } else if (job->step_curvature) {
      apply_step_curvature(std::move(*job->step_curvature));  // its geometry came first
    }
    s_.step_geometry_shown = false;
  }
  // The frame benchmark times each step alone: the next one waits until the
  // frame showing this one is drawn (otherwise they overlap, as Run N does).
  // The first one waits until the view is drawn and cached, as it is by the
  // time a person presses Space.
  const bool first_unsettled = s_.doc.iteration() == 0 && !scene_cache_.valid && s_.frame < s_.load_frame + 30;
  const bool bench_hold =
      opt_.bench_frames > 0 && (s_.step_frame_t0 >= 0 || s_.overlay_frame_t0 >= 0 || first_unsettled);
  if (!s_.job && s_.doc.has_mesh() && (s_.playing || s_.run_remaining > 0) && !bench_hold) {
    if (s_.run_remaining > 0) --s_.run_remaining;
    if (!start_step()) {
      s_.playing = false;
      s_.run_remaining = 0;
    }
  }
}

void Viewer::start_load(const std::filesystem::path& path) {
  s_.playing = false;
  s_.run_remaining = 0;
  s_.job.reset();  // a running step is cancelled: its result is for the old mesh
  s_.job = Job::load(path);
  s_.job_started = glfwGetTime();
  set_status("Loading " + path.string() + " ...");
}

void Viewer::apply_load(LoadResult&& r) {
  s_.doc.adopt(std::move(r));
  s_.load_frame = s_.frame;
  s_.pick.center.reset();
  s_.pick.end.reset();
  s_.pick.estimate.reset();
  s_.pick.dragging = false;
  s_.pick.radius = 0;
  s_.drag = DragMode::None;
  sync_document();
  // A three-quarter view from above reads shape better than looking down an axis.
  s_.camera.rotation = glm::angleAxis(glm::radians(-30.0), glm::dvec3(0, 1, 0)) *
                       glm::angleAxis(glm::radians(-20.0), glm::dvec3(1, 0, 0));
  fit_view();
  add_recent(s_.doc.path().string());
  std::string title = "bmd-studio — " + s_.doc.path().filename().string();
  glfwSetWindowTitle(window_, title.c_str());
  const LoadReport& rep = s_.doc.report();
  std::string msg = "Opened " + s_.doc.path().string() + ": " + std::to_string(s_.doc.current().n_vertices()) +
                    " vertices, " + std::to_string(s_.doc.current().n_faces()) + " faces";
  if (rep.polygons_triangulated) msg += ", " + std::to_string(rep.polygons_triangulated) + " polygons triangulated";
  if (rep.vertices_added_by_split) msg += ", " + std::to_string(rep.vertices_added_by_split) + " vertices split";
  set_status(msg);
}

// What the document changed becomes what the view re-uploads and recolours.
void Viewer::sync_document() {
  DocumentChanges c = s_.doc.take_changes();
  if (c.mesh) {
    s_.dirty_topology = true;
    set_highlight({});
    refit_curvature_range();
    return;
  }
  if (c.after_geometry) s_.dirty_after = true;
  if (c.after_curvature) recolor_after();
}

bool Viewer::start_step() {
  if (!s_.doc.has_mesh() || s_.job) return false;
  std::string why;
  if (!s_.doc.can_step(why)) {
    set_status("Cannot step: " + why, true);
    return false;
  }
  s_.job = Job::step(s_.doc.work_mesh(), positions(s_.doc.current()), s_.doc.shared_topology(), s_.doc.workspace(),
                     s_.doc.params, s_.doc.iteration() + 1);
  s_.job_started = glfwGetTime();
  return true;
}

// The step's new shape: positions and normals. Its curvature (and colours)
// follow when the worker has them; until then the previous ones stay.
void Viewer::apply_step_geometry(StepResult&& r) {
  double ms = (glfwGetTime() - s_.job_started) * 1000.0;
  const BilateralStats stats = r.stats;
  s_.doc.apply_step_geometry(std::move(r));
  sync_document();
  s_.step_frame_t0 = s_.overlay_frame_t0 = s_.job_started;
  s_.pick.show_marker = false;
  if (s_.pick.highlight_on) set_highlight({});
  char buf[200];
  std::snprintf(buf, sizeof buf, "Iteration %d: %zu vertices moved, max displacement %.3g, %.0f ms", s_.doc.iteration(),
                stats.vertices_moved, stats.max_displacement, ms);
  set_status(buf);
}

void Viewer::apply_step_curvature(std::vector<float>&& curvature) {
  s_.doc.apply_step_curvature(std::move(curvature));
  sync_document();
  if (s_.overlay_frame_t0 >= 0) s_.overlay_pending = true;
}

void Viewer::undo() {
  if (s_.job) return set_status("Busy: wait for the step to finish");
  if (s_.doc.undo_depth() == 0) return set_status("Nothing to undo");
  s_.playing = false;
  s_.doc.undo();
  sync_document();
  set_status("Undo: back to iteration " + std::to_string(s_.doc.iteration()));
}

void Viewer::redo() {
  if (s_.job) return set_status("Busy: wait for the step to finish");
  if (s_.doc.redo_depth() == 0) return set_status("Nothing to redo");
  s_.doc.redo();
  sync_document();
  set_status("Redo: iteration " + std::to_string(s_.doc.iteration()));
}

void Viewer::reset_to_loaded() {
  if (s_.job) return set_status("Busy: wait for the step to finish");
  if (!s_.doc.reset()) return set_status("Already as loaded");
  s_.playing = false;
  sync_document();
  set_status("Reset to the mesh as loaded (undo brings the result back)");
}

void Viewer::refit_curvature_range() {
  // Fitted to the mesh as loaded, then held fixed so colours compare across steps.
  float r = abs_percentile(s_.doc.before().curvature, s_.curvature_percentile);
  s_.curvature_range = r > 0 ? r : 1.f;
  recolor();
}

void Viewer::recolor() {
  colorize_symmetric(s_.doc.before().curvature, s_.curvature_range, s_.before_rgb);
  colorize_symmetric(s_.doc.after().curvature, s_.curvature_range, s_.after_rgb);
  s_.dirty_colors = true;
  s_.dirty_colors_after_only = false;
}

// After a step only the "after" side changed: its colours alone are redone and uploaded.
void Viewer::recolor_after() {
  colorize_symmetric(s_.doc.after().curvature, s_.curvature_range, s_.after_rgb);
  if (!s_.dirty_colors) s_.dirty_colors_after_only = true;
  s_.dirty_colors = true;
}

void Viewer::request_open(const std::string& path) {
  if (s_.doc.unsaved() && !opt_.no_confirm) {
    s_.pending = PendingAction::Open;
    s_.pending_path = path;
    s_.popup_to_open = "Unsaved changes";
    return;
  }
  start_load(path);
}

void Viewer::request_quit() {
  if (s_.doc.unsaved() && !opt_.no_confirm && !scripted_) {
    s_.pending = PendingAction::Quit;
    s_.popup_to_open = "Unsaved changes";
    return;
  }
  s_.quit = true;
}

void Viewer::save_mesh_to(const std::string& path, bool overwrite) {
  try {
    s_.doc.save(path, overwrite);
    set_status("Saved " + path + " (iteration " + std::to_string(s_.doc.iteration()) + ")");
  } catch (const Error& e) {
    set_status(std::string("Save failed: ") + e.what(), true);
    s_.error_message = std::string("Could not save the mesh.\n\n") + e.what();
    s_.popup_to_open = "Error";
  }
}

void Viewer::load_recent() {
  std::ifstream f(recent_file());
  std::string line;
  while (std::getline(f, line) && s_.recent.size() < 10)
    if (!line.empty()) s_.recent.push_back(line);
}

void Viewer::store_recent() const {
  std::filesystem::path p = recent_file();
  if (p.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);
  std::string text;
  for (const auto& r : s_.recent) text += r + "\n";
  std::string err;
  write_file_atomically(p, text, err);  // best effort: recent files are a convenience
}

void Viewer::add_recent(const std::string& path) {
  auto it = std::find(s_.recent.begin(), s_.recent.end(), path);
  if (it != s_.recent.end()) s_.recent.erase(it);
  s_.recent.insert(s_.recent.begin(), path);
  if (s_.recent.size() > 10) s_.recent.resize(10);
  if (!scripted_ && !opt_.no_confirm) store_recent();  // tests leave the user's list alone
}

// ---------------------------------------------------------------- output

std::filesystem::path Viewer::next_screenshot_path() const {
  std::error_code ec;
  std::filesystem::path dir = opt_.screenshot_dir.empty() ? std::filesystem::current_path(ec)
                                                          : std::filesystem::path(opt_.screenshot_dir);
  return numbered_screenshot_path(dir);
}

bool Viewer::take_screenshot(const std::filesystem::path& path, int w, int h, bool with_ui, bool transparent,
                             std::string& error) {
  if (!renderer_->begin_offscreen(w, h, error)) return false;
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
    float k = std::max(0.75f, float(h) / float(std::max(win_h_, 1)));
    Rect area{0, 0, float(w), float(h)};
    render_scene(w, h, area, k, transparent);
    draw_annotations(w, h, area, k);
  }
  std::vector<std::uint8_t> rgba;
  renderer_->end_offscreen(rgba);
  glViewport(0, 0, fb_w_, fb_h_);
  return write_png(path, w, h, rgba, transparent, error);
}

void Viewer::write_dump() {
  if (opt_.dump_state.empty()) return;
  JsonWriter j;
  j.key("mesh_path").value(s_.doc.path().string());
  j.key("vertices").value(static_cast<long long>(s_.doc.has_mesh() ? s_.doc.current().n_vertices() : 0));
  j.key("faces").value(static_cast<long long>(s_.doc.has_mesh() ? s_.doc.current().n_faces() : 0));
  j.key("mean_edge").value(s_.doc.mean_edge());
  j.key("sigma_c").value(s_.doc.params.sigma_c);
  j.key("sigma_s").value(s_.doc.params.sigma_s);
  j.key("rho").value(s_.doc.params.rho);
  j.key("normal_rings").value(s_.doc.params.normal_rings);
  j.key("preserve_volume").value(s_.doc.params.preserve_volume);
  j.key("adaptive").value(s_.doc.params.adaptive);
  j.key("iteration").value(s_.doc.iteration());
  j.key("undo_depth").value(static_cast<long long>(s_.doc.undo_depth()));
  j.key("redo_depth").value(static_cast<long long>(s_.doc.redo_depth()));
  j.key("positions_hash").value(std::to_string(s_.doc.positions_hash()));
  j.key("unsaved").value(s_.doc.unsaved());
  j.key("busy").value(s_.job != nullptr || s_.run_remaining > 0);
  j.key("playing").value(s_.playing);
  const PickState& p = s_.pick;
  j.key("pick_mode").value(p.mode);
  j.key("picking").value(p.dragging);
  j.key("pick_point");
  if (p.center) j.value(p.center->point); else j.null();
  j.key("pick_face").value(p.center ? p.center->face : -1);
  j.key("pick_barycentric");
  if (p.center) j.value(p.center->bary); else j.null();
  j.key("pick_vertex").value(p.estimate ? p.estimate->nearest_vertex : p.nearest_corner);
  j.key("pick_end").value(p.end);
  j.key("pick_end_on_surface").value(p.end_on_surface);
  j.key("pick_radius").value(p.radius);
  j.key("pick_sigma_s").value(p.estimate ? p.estimate->sigma_s : 0.0);
  j.key("pick_neighbours").value(static_cast<long long>(p.estimate ? p.estimate->neighbours : 0));
  j.key("pick_view").value(p.slot == Slot::Before ? "before" : "after");
  j.key("camera").begin_object();
  j.key("eye").value(s_.camera.eye());
  j.key("target").value(s_.camera.target);
  j.key("up").value(s_.camera.up());
  j.key("fov").value(s_.camera.fov_y_deg);
  j.end_object();
  j.key("window").begin_object();
  j.key("width").value(win_w_).key("height").value(win_h_);
  j.key("fb_width").value(fb_w_).key("fb_height").value(fb_h_);
  j.end_object();
  // View rectangles in window coordinates (what xdotool uses).
  auto rects = view_rects(view_area_fb());
  float k = float(win_w_) / float(std::max(fb_w_, 1));
  for (std::size_t i = 0; i < 2; ++i) {
    j.key(i == 0 ? "view0" : "view1");
    if (i < rects.size()) {
      j.begin_object();
      j.key("x").value(double(rects[i].x * k)).key("y").value(double(rects[i].y * k));
      j.key("w").value(double(rects[i].w * k)).key("h").value(double(rects[i].h * k));
      j.end_object();
    } else {
      j.null();
    }
  }
  j.key("split").value(s_.split);
  j.key("overlay_before").value(s_.overlay_before);
  j.key("overlay_after").value(s_.overlay_after);
  j.key("curvature_range").value(double(s_.curvature_range));
  j.key("last_screenshot").value(s_.last_screenshot);
  j.key("dialog").value(s_.open_dialog);
  j.key("save_confirm_overwrite").value(s_.confirm_overwrite_save);
  j.key("save_path").value(s_.save_path);
  j.key("status").value(s_.status);
  j.key("status_is_error").value(s_.status_is_error);
  j.key("frame_ready").value(s_.doc.has_mesh() && s_.frame > 0);
  std::string text = j.str();
  if (text == s_.dump_last) return;
  std::string err;
  if (write_file_atomically(opt_.dump_state, text, err)) s_.dump_last = std::move(text);
  else if (s_.frame % 100 == 0) std::fprintf(stderr, "bmd-studio: dump: %s\n", err.c_str());
}

void Viewer::run_script() {
  if (s_.script_stage == 0) {
    if (!s_.doc.has_mesh()) return;  // still loading (a load error quits in scripted mode)
    s_.split = opt_.split;
    s_.flat_shading = opt_.flat;
    s_.wireframe = opt_.wireframe;
    s_.overlay_before = s_.overlay_after = opt_.overlay == "curvature";
    if (opt_.pick_vertex >= 0) {
      try {
        EstimatedParams est = s_.doc.pick_vertex(opt_.pick_vertex, opt_.radius);
        Hit h;
        h.point = to_glm(s_.doc.current().point(Mesh::VertexHandle(opt_.pick_vertex)));
        s_.pick.center = h;
        s_.pick.nearest_corner = opt_.pick_vertex;
        s_.pick.radius = opt_.radius;
        s_.pick.estimate = est;
        s_.pick.show_marker = true;
        set_highlight(est.vertices);
        set_status("Picked vertex " + std::to_string(opt_.pick_vertex));
      } catch (const Error& e) {
        set_status(std::string("Pick failed: ") + e.what(), true);
        if (scripted_) {
          s_.exit_code = 2;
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
    s_.run_remaining = opt_.iterations;
    s_.script_stage = 1;
    return;
  }
  if (s_.script_stage == 1) {
    if (s_.job || s_.run_remaining > 0) return;
    s_.script_stage = 2;
    if (!opt_.screenshot.empty()) {
      int w = opt_.shot_w > 0 ? opt_.shot_w : fb_w_, h = opt_.shot_h > 0 ? opt_.shot_h : fb_h_;
      std::string err;
      upload_dirty();
      if (take_screenshot(opt_.screenshot, w, h, opt_.with_ui, opt_.transparent, err)) {
        std::printf("%s\n", opt_.screenshot.c_str());
        s_.exit_code = 0;
      } else {
        std::fprintf(stderr, "bmd-studio: %s\n", err.c_str());
        s_.exit_code = 1;
      }
      s_.quit = true;
    }
    return;
  }
  if (!opt_.then_open.empty() && !s_.then_open_done && s_.frame > 5) {
    s_.then_open_done = true;
    request_open(opt_.then_open);
  }
}

}  // namespace bmd::viewer
