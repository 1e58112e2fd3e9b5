// The window: GLFW and the GL context, ImGui's style and fonts, and the GLFW
// callbacks, which only queue events for the frame loop (input.cpp reads them).
#include "viewer.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace bmd::viewer {

// Gives the GLFW callbacks (plain functions) access to the event queue.
struct UiAccess {
  static ViewerState& state(Viewer& v) { return v.s_; }
};

namespace {

Viewer* viewer_of(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

// Window coordinates (logical pixels) of the cursor, for queued events: where
// the last motion event put it, not glfwGetCursorPos, which on X11 asks the
// server for the pointer now. A press queued behind a drag's first moves
// (a loaded machine, xdotool) would otherwise start where the drag already is.
glm::vec2 cursor_of(GLFWwindow* w) {
  if (auto c = UiAccess::state(*viewer_of(w)).input.cursor) return *c;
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
  s.input.events.push_back({InputEvent::Type::Key, key, mods, cursor_of(w), glfwGetTime()});
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.wake = true;
  auto t = action == GLFW_PRESS ? InputEvent::Type::Press : InputEvent::Type::Release;
  s.input.events.push_back({t, button, mods, cursor_of(w), glfwGetTime()});
}

void on_wake(GLFWwindow* w) { UiAccess::state(*viewer_of(w)).wake = true; }
// While a button is held, every move is queued too: a frame on a big mesh
// takes 100 ms and more on a software rasteriser, and a lasso or a brush
// stroke drawn meanwhile keeps its path, not one point per frame.
void on_cursor(GLFWwindow* w, double x, double y) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.input.cursor = glm::vec2(float(x), float(y));
  if (glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ||
      glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
      glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS)
    s.input.events.push_back({InputEvent::Type::Move, 0, 0, *s.input.cursor, glfwGetTime()});
  on_wake(w);
}
void on_scroll(GLFWwindow* w, double, double) { on_wake(w); }
// A window that moved, resized or changed focus under a still pointer gets
// no motion event: the last one's position is stale until the next.
void forget_cursor(GLFWwindow* w) {
  UiAccess::state(*viewer_of(w)).input.cursor.reset();
  on_wake(w);
}
void on_size(GLFWwindow* w, int, int) { forget_cursor(w); }
void on_focus(GLFWwindow* w, int) { forget_cursor(w); }
void on_moved(GLFWwindow* w, int, int) { forget_cursor(w); }

void on_drop(GLFWwindow* w, int count, const char** paths) {
  auto& s = UiAccess::state(*viewer_of(w));
  s.wake = true;
  for (int i = 0; i < count; ++i) s.input.dropped.emplace_back(paths[i]);
}


}  // namespace

Viewer::~Viewer() {
  s_.work.job.reset();  // joins the worker before the GL context goes
  if (window_) {
    renderer_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    set_job_wake(nullptr);
    glfwTerminate();
  }
}

bool Viewer::init_window() {
  glfwSetErrorCallback([](int code, const char* msg) { std::fprintf(stderr, "GLFW error %d: %s\n", code, msg); });
  if (!glfwInit()) {
    std::fprintf(stderr, "bmd-studio: cannot initialise GLFW (is DISPLAY set?)\n");
    return false;
  }
  set_job_wake(glfwPostEmptyEvent);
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
  glfwSetWindowPosCallback(window_, on_moved);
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

// As the queued events see it (cursor_of): drags and the wheel's anchor in
// the order the events came, not where the pointer is by the time a frame runs.
glm::vec2 Viewer::cursor_fb() const { return cursor_of(window_) * (float(fb_w_) / float(win_w_)); }

}  // namespace bmd::viewer
