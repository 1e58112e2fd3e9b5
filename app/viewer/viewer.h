// The viewer: the Document it edits, the view and UI state around it, and the
// frame loop
//   poll events -> build UI (changes state) -> upload dirty buffers -> render
//   3D view(s) -> draw ImGui -> swap.
// The member functions are grouped below by the file that defines them.
#pragma once

#include "camera.h"
#include "document.h"
#include "jobs.h"
#include "options.h"
#include "overlay.h"
#include "picking.h"
#include "render_arrays.h"
#include "renderer.h"

#include "core/filter/bilateral.h"
#include "core/filter/estimate.h"
#include "core/mesh.h"
#include "core/eval/stop_rule.h"

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;
struct ImDrawList;
struct ImFont;

namespace bmd::viewer {

struct InputEvent {
  enum class Type { Press, Release, Key, Move } type;  // Move: the cursor, a button held
  int code = 0;  // mouse button or GLFW key
  int mods = 0;
  glm::vec2 pos{0};  // cursor, window coordinates
  double time = 0;
};

enum class DragMode { None, Rotate, Pan, Pick, Paint, Lasso };

struct PickState {
  bool mode = false;      // toolbar toggle (Ctrl+left does the same once)
  bool dragging = false;  // the button is down now
  PaneId pane = PaneId::B;
  std::optional<Hit> centre;
  int nearest_corner = -1;  // of the hit face, for pick_vertex before an estimate exists
  std::optional<glm::dvec3> end;  // point under the cursor (surface or view plane)
  bool end_on_surface = false;
  double radius = 0;
  bool wheel_radius = false;  // the wheel set the radius in this drag (fine adjustment)
  std::optional<EstimatedParams> estimate;  // live while dragging, kept after release
  std::string error;
  bool show_marker = false;  // hidden once a step runs, so results read clean
  bool highlight_on = false;
  std::vector<int> highlighted;  // the pick's vertices, drawn over the selection's tint
};

// The Region panel's brush (the selection itself is the document's).
struct BrushState {
  bool on = false;            // left drag paints (B toggles)
  bool lasso = false;         // left drag draws a lasso instead (L toggles)
  bool through = false;       // the lasso also takes vertices hidden behind the surface
  std::vector<glm::vec2> lasso_points;  // while drawing, framebuffer pixels
  float radius_edges = 3.f;   // mean edges
  bool subtract = false;      // this drag removes (Ctrl held at the press)
  std::string path;           // the region file's name in the panel
};

enum class PendingAction { None, Open, Quit };

// How the document is shown: camera, view toggles, overlay range, layout.
struct ViewSettings {
  Camera camera;    // every view's, or view A's when the cameras are unlinked
  Camera camera_b;  // view B's when unlinked
  bool link_cameras = true;
  bool link_shown = true;  // `link_cameras` as last seen: a change starts B's camera from A's
  bool split = false;
  bool split_shown = false;  // `split` as last laid out: a change refits the camera
  bool flat_shading = false;
  bool wireframe = false;
  bool overlay_before = false, overlay_after = false;  // shown on A, on B
  OverlayKind overlay = OverlayKind::Curvature;
  float error_range_deg = 30.f;        // normal error overlay: 0 .. this
  float displacement_range_edges = 1.f;  // displacement overlay: 0 .. this many mean edges
  float curvature_percentile = 95.f;
  float curvature_range = 1.f;  // |H| mapped to full red/blue; held across steps
  std::size_t next_crossing = 0;  // the face "Show next crossing" looks from
  OverlayRanges ranges() const { return {curvature_range, error_range_deg, displacement_range_edges}; }
  bool show_ui = true;
  bool menu_open = false;  // a menu of the menu bar is open (this frame)
  double camera_moved_at = -1;  // glfw time of the last rotate, pan or zoom: the proxy is drawn ~150 ms after
  float panel_w = 0, menu_h = 0, status_h = 0;  // layout in logical px, measured by the UI each frame
};

// What the renderer shows beyond the document's arrays, and what it must
// re-upload this frame. All arrays in slot order, like the document's.
struct SceneUploads {
  std::vector<std::uint8_t> before_rgb, after_rgb;  // RGBA8 per slot, until uploaded (then empty)
  std::vector<std::uint8_t> highlight;  // 255 where highlighted, per slot (both panes)
  bool dirty_topology = false, dirty_before = false, dirty_after = false;
  bool dirty_colors_before = false, dirty_colors_after = false;  // a step recolours only its own pane
  bool dirty_highlight = false;
  // The self-intersection overlay's marks per pane (crossing_marks), made
  // with the pane's colours.
  std::vector<float> marks[2];
};

// Mouse and keys between GLFW's callbacks and the frame (input.cpp).
struct InputState {
  DragMode drag = DragMode::None;
  int drag_button = -1;
  glm::vec2 drag_last{0};
  Rect drag_rect;  // the view the drag started in
  std::size_t drag_view = 0;  // its index in view_rects
  double last_left_press = -1;
  glm::vec2 last_left_pos{0};
  std::optional<glm::vec2> cursor;  // window coordinates, from the last motion event
  std::vector<InputEvent> events;
  std::vector<std::string> dropped;
  bool key_enter = false, key_escape = false;  // seen by our key queue, for dialogs
  bool key_save = false;  // Ctrl+S over a dialog: "Save first..." in the unsaved-changes question
};

// The screenshot panel and F12.
struct ShotSettings {
  int size_mode = 0;  // 0 window, 1 2x window, 2 3840x2160, 3 custom
  int w = 1920, h = 1080;
  bool with_ui = false;
  bool transparent = false;
  bool caption = false;  // a line with the file, iteration and parameters at the bottom
  bool requested = false;
  std::string last;  // path of the last one written
};

// The open / save / unsaved-changes / error dialogs.
struct DialogState {
  std::string open_path;
  std::string failed_save_path;  // the Save dialog's path when its save failed: offered again
  const MethodInfo* pending_method = nullptr;  // the chooser's pick awaiting "Change method" (null: as loaded)
  bool cursor_to_end = false;  // ... with the cursor at the end of the path
  std::filesystem::path browse_dir;
  std::vector<std::string> recent;
  std::string save_path;
  std::filesystem::path save_browse_dir;  // the Save dialog's browser
  std::filesystem::path save_dir;         // folder of the last successful save
  std::string popup_to_open;  // ImGui popups must be opened from the UI code
  std::string error_message;
  PendingAction pending = PendingAction::None;
  std::string pending_path;
  std::string open_dialog;  // title of the modal on screen, for the dump
  bool confirm_overwrite_save = false;
};

// The worker job and the steps queued behind it (Play, Run N).
struct WorkState {
  std::unique_ptr<Job> job;
  double job_started = 0;
  int run_n = 10;
  int run_remaining = 0;
  bool playing = false;
  bool auto_step = false;  // the running step was started by Play or Run N (the stop rules apply)
  int play_steps = 0;      // steps since Play was pressed (against JudgeState::play_cap)
  // A scripted run (--iterations) stops only by the rule its command line
  // asked for (--stop-when; an empty rule: never), not by the panel's.
  std::optional<StopRule> scripted_rule;
  bool step_geometry_shown = false;  // the running step's geometry is in; its curvature is pending
  bool job_finished = false;         // a job delivered: draw a frame now
};

// The scripted run, the state dump and the frame benchmark (automation.cpp).
struct ScriptState {
  int script_stage = 0;  // 0 waiting for the mesh, 1 stepping, 2 done
  int exit_code = 0;
  bool then_open_done = false;
  int b_steps_pending = 0;
  bool reference_started = false;  // --reference has been asked for  // pane B's scripted steps, run after pane A's
  std::string dump_last;  // the dump as last written: rewritten only on change
  double step_frame_t0 = -1;  // glfw time a finished step was requested, until its frame is drawn (bench)
  double overlay_frame_t0 = -1;  // the same until the frame with its curvature colours is drawn (bench)
  bool overlay_pending = false;  // bench: the curvature colours arrived; report their frame
};

// Judging results: the reference, what is measured after each
// step, and when Play / Run stop by themselves.
struct JudgeState {
  std::shared_ptr<const Evaluator> evaluator;  // null: no reference loaded
  std::filesystem::path reference_path;
  std::vector<std::string> notes;  // other connectivity, other units
  bool self_intersections = true;  // count them after every step (off by default on big meshes)
  // Kept across steps (its face layout is made once per connectivity); the
  // judging jobs share it, one at a time.
  std::shared_ptr<SharedSelfIntersectionFinder> finder = std::make_shared<SharedSelfIntersectionFinder>();
  bool stop_on_self_intersections = false;
  bool stop_on_probe = false;
  float probe_change = 0.05f;  // relative fall below which the probe "stopped falling"
  bool stop_on_theta = true;   // with a reference
  // Without a reference: the estimate (core/reference_free.h) has risen for
  // `estimate_patience` steps; on by default, so Play stops by itself.
  bool stop_on_estimate = true;
  int estimate_patience = 2;
  // Play is never unbounded: it stops after this many steps whatever the rules say.
  int play_cap = 200;
  // Of the mesh as loaded, against its noise level (estimator->sigma()); null
  // above 2M vertices or when the mesh shows no noise level.
  std::shared_ptr<const ReferenceFreeEstimator> estimator;
  // The last Suggest's ranking, shown under the button until the next load.
  std::optional<AutoResult> suggestion;
  // Suggest on a mesh above AutoParams::search_vertices: the sample's best
  // `suggest_confirm` run again on the whole mesh (AutoParams::confirm).
  int suggest_confirm = 0;
  // Suggest on one patch around the pick's vertex (AutoParams::around).
  bool suggest_around_pick = false;
  std::uint64_t evaluating_hash = 0;  // positions an Evaluate job judges
  bool reference_dialog = false;  // the Open dialog is choosing a reference
};

// All the viewer's state, one member per concern; nothing lives in statics.
struct ViewerState {
  Document doc;  // meshes, history, parameters (GL-free)
  WorkState work;
  PickState pick;
  BrushState brush;
  ViewSettings view;
  SceneUploads scene;
  InputState input;
  ShotSettings shot;
  DialogState dialog;
  ScriptState script;
  JudgeState judge;
  std::string status;
  bool status_is_error = false;
  // Panel buttons' last rectangles (x, y, w, h; ImGui's window coordinates), for --dump-state.
  std::map<std::string, std::array<float, 4>> widgets;
  int frame = 0;
  int load_frame = 0;     // `frame` when the current mesh came in
  bool wake = false;      // input arrived: draw a frame
  int quiet_frames = 0;   // frames drawn since the last input
  bool quit = false;
};

class Viewer {
 public:
  explicit Viewer(Options opt);
  ~Viewer();
  // Runs until quit; returns the process exit code.
  int run();

 private:
  friend struct UiAccess;

  // viewer.cpp: the frame loop, layout, uploads, rendering, screenshots
  void frame();
  void set_status(std::string s, bool error = false);
  Rect view_area_fb() const;
  std::vector<Rect> view_rects(const Rect& area) const;
  void fit_view();
  void fit_view(const Rect& area);
  bool upload_dirty();  // true if anything was uploaded
  // `shown` (screenshots): the on-screen view area whose framing the image keeps.
  void render_scene(int w, int h, const Rect& area, float pixel_scale, bool transparent,
                    const Rect* shown = nullptr);
  bool take_screenshot(const std::filesystem::path& path, int w, int h, bool with_ui, bool transparent,
                       std::string& error);
  std::filesystem::path next_screenshot_path() const;

  // window.cpp: GLFW, GL context, ImGui set-up; the callbacks queue events
  bool init_window();
  glm::vec2 cursor_fb() const;  // cursor in framebuffer pixels

  // input.cpp: queued events -> camera, picking, key commands
  void process_input();
  void handle_event(const InputEvent& e);
  void handle_key(int key, int mods);
  void update_drag();
  void drag_to(glm::vec2 c);  // framebuffer pixels
  void update_pick(glm::vec2 cursor_fb);
  void commit_pick();
  void set_pick_radius(double radius);  // and the live estimate at it
  std::optional<Hit> pick_at(glm::vec2 cursor_fb, PaneId* pane_out = nullptr, Rect* rect_out = nullptr);
  std::optional<Hit> pick_ray(PaneId pane, const Ray& ray);  // through the pane's BVH
  PickKey pick_key(PaneId pane) const;
  std::shared_ptr<const std::vector<float>> pick_positions(PaneId pane) const;
  PickScene& picker(PaneId pane);  // the BVH scene for the pane's current positions
  bool pick_key_on_screen(const PickScene& scene) const;  // holds what a view on screen shows
  void prewarm_picking();
  bool camera_moving() const;  // a drag turns or pans the view, or it changed in the last ~150 ms
  void set_highlight(const std::vector<int>& vertices);
  void refresh_highlight();  // the pick's vertices over the selection's tint
  void paint_at(glm::vec2 c);  // one dab of the brush at the cursor
  void commit_lasso();         // selects (or deselects) what the lasso encloses
  void ui_region_section();
  // The chooser's pick: at once on a pane as loaded, else after the
  // "Change method" question (continue from the result or restart).
  void choose_method(const MethodInfo* info);

  // ui_panels.cpp: menu, panel, status bar; ui_dialogs.cpp: the modal dialogs
  void build_ui();
  void ui_menu();
  void ui_panel();
  void ui_pick_section();
  void ui_pane_section();
  void ui_parameters_section();
  void ui_bilateral_parameters();
  void ui_method_options(MethodSettings& settings);  // a registry method's options
  void swap_panes();
  void ui_iterations_section();
  void ui_view_section();
  void ui_screenshot_section();
  void ui_status_bar();
  void ui_dialogs();
  void ui_open_dialog();
  bool ui_file_browser(std::filesystem::path& dir, std::string& path, bool for_save);
  std::filesystem::path save_folder() const;

  // job_flow.cpp (jobs: start, messages, outcomes) and commands.cpp (undo,
  // copy as command, crossings), save_quit.cpp, stop_rules.cpp,
  // overlay_colours.cpp: what the UI and keys ask of the document
  void poll_job();
  // A job that is done or cancelled: joined, its step's mesh back with its
  // pane, its last messages handled as by an idle viewer (it has left
  // s_.work.job first, so a stop rule may go back).
  void retire_job(std::unique_ptr<Job> job);
  void handle_job_message(const Job& job, JobMessage&& message);
  void report_job_failure(Job::Kind kind, const JobFailed& failure);
  void start_load(const std::filesystem::path& path);
  void apply_load(LoadResult&& r);
  bool start_step(bool automatic = false);  // automatic: Play or Run N asked
  // Suggest: the reference-free search (core/auto_choose.h) in the
  // background; its choice goes to pane B, ready to Run.
  void start_suggest();
  // Whether "Suggest around the pick" is offered: a pick, on a mesh above
  // AutoParams::around_vertices.
  bool suggest_around_offered() const;
  // Suggest's search as the panel's boxes set it: around the pick's vertex
  // when offered and ticked; confirming only where the search runs on a
  // sample (where its box shows), so a box ticked on another mesh does not count.
  AutoParams suggest_params() const;
  void remember_widget(const char* name);  // the last ImGui item's rectangle, under `name`
  void apply_suggestion(AutoResult&& r);
  void apply_step_geometry(PaneId pane, StepResult&& r);
  void apply_step_undo(PaneId pane, PackedArray&& before_packed, double pack_ms);
  void apply_step_curvature(PaneId pane, std::vector<float>&& curvature);
  void undo();
  void redo();
  void reset_to_loaded();
  void flip_orientation();  // View > Flip orientation, undoable
  void stop_work();      // cancels the running step, Play and Run N
  void copy_command();   // "Copy as command": the clipboard and the status line
  void show_next_crossing();  // frames the next face of a crossing pair
  std::string reproduce_command() const;
  void sync_document();
  void refit_curvature_range();
  void recolor();
  void recolor_pane(PaneId s);
  std::shared_ptr<const JudgeContext> judge_context() const;  // null when nothing is judged
  void maybe_start_judging();  // an idle pane without its record gets an Evaluate job
  void start_reference(const std::filesystem::path& path);
  void apply_stop_rule(PaneId pane);  // after a judged step of Play / Run
  bool go_to_iteration(int iteration);  // through undo / redo on the active pane
  void ui_judge_tab();
  // What view i of the current layout shows: A | B when split, else the active pane.
  PaneId view_pane(std::size_t i) const;
  // The camera of view i: the shared one unless split with unlinked cameras.
  Camera& view_camera(std::size_t i);
  const Camera& view_camera(std::size_t i) const;
  void request_open(const std::string& path);
  void request_quit();
  bool save_mesh_to(const std::string& path, bool overwrite);  // true when saved
  void save_dialog_closed(bool saved);  // carries out or drops a Quit/Open waiting for the save
  void add_recent(const std::string& path);
  void load_recent();
  void store_recent() const;

  // annotations.cpp: view labels, colour bar, pick readout
  void draw_annotations(int w, int h, const Rect& area_fb, float scale);
  void build_annotations(ImDrawList& dl, const Rect& view_local, int view_index, float scale);
  void draw_caption(int w, int h, float scale);
  std::string caption_text() const;

  // automation.cpp: --screenshot script, --dump-state, --bench-frames
  void run_script();
  void write_dump();
  void bench_report_step();
  void bench_count_frame();
  void benchmark_after_frame();  // --benchmark's stages, after each frame
  // Every buffer the viewer holds, by holder (the document's, GL's, the BVHs', the view's).
  std::vector<BufferBytes> buffers() const;
  void account_memory(const std::string& prefix, std::size_t vertices);  // --benchmark's figures

  Options opt_;
  ViewerState s_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
  ImFont* label_font_ = nullptr;
  float content_scale_ = 1;
  int win_w_ = 0, win_h_ = 0, fb_w_ = 0, fb_h_ = 0;
  bool scripted_ = false;
  bool caption_ = false;  // draw the caption: set while a screenshot that wants one renders
  std::string gl_renderer_;
  int window_samples_ = 0;
  struct Bench {
    int frames = -1;  // counted frames; -1 until the first idle frame
    std::chrono::steady_clock::time_point t0;
    double scene_ms = 0, ui_ms = 0;
  };
  Bench bench_;
  // --benchmark: its stage, when it began, the frames timed in it.
  struct Benchmark {
    int stage = 0;
    std::chrono::steady_clock::time_point start, t0;
    int frames = 0;
    double last_indices_ms = 0;
    // The resident memory each load phase added (from the load job), and the
    // resident set when the last stage was measured.
    std::vector<PhaseMemory> load_memory;
    std::size_t rss_mark = 0;
    std::size_t rss_before_load = 0;  // the process before its first mesh
    double last_step_ms = 0;          // the last step, start to its geometry adopted
    double job_step_ms = 0, job_pack_ms = 0, job_arrays_ms = 0;  // its parts in the job (StepResult)
  };
  Benchmark benchmark_;
  std::array<PickScene, 2> pickers_;  // BVHs by positions (picker()), kept across frames
  std::future<DrawIndices> draw_indices_;  // cache order and proxy of the mesh just loaded
  bool start_draw_indices_ = false;        // a new mesh is uploaded: start them after this frame
  bool draw_proxy_ = false;   // this frame's window draw uses the proxy
  bool drew_proxy_ = false;   // the last one did: draw again until the full mesh is back
};

}  // namespace bmd::viewer
