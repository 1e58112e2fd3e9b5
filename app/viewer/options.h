// Command-line options of bmd-studio (parsed in main.cpp).
#pragma once

#include <string>

namespace bmd::viewer {

struct Options {
  std::string mesh;              // empty: the bundled default mesh
  std::string reference;         // --reference: a clean mesh to judge against
  std::string screenshot;        // scripted: render this PNG and exit
  int shot_w = 0, shot_h = 0;    // --size; 0: window size
  bool split = false;
  bool flat = false, wireframe = false;
  // none | curvature | error | displacement | self-intersections; empty: the
  // default, the curvature overlay on pane B in a window, none in a screenshot
  std::string overlay;
  std::string tab = "denoise";   // the panel's first tab
  int pick_vertex = -1;          // --pick
  double radius = 0;             // --radius
  std::string region;            // --region: a region file to load; steps are then kept to it
  double region_border = 2.0;    // --region-border (mean edges)
  bool protect = false;          // --protect
  int iterations = 0;             // steps of pane B (the right one)
  std::string stop_when;         // --stop-when: the only rule a scripted run stops by (stop_rule.h's syntax)
  // The A | B panes in scripted runs: method names as `bmd denoise --method`
  // (plus "none" for the mesh as loaded), options "key=value,..." (method.h).
  std::string a_method = "none", b_method = "bilateral", a_options, b_options;
  int a_iterations = 0;
  bool with_ui = false;          // screenshot includes the panels
  bool transparent = false;
  bool caption = false;          // screenshot caption: file, iteration, parameters
  bool overwrite = false;        // --screenshot may replace an existing file
  std::string dump_state;
  bool no_confirm = false;
  bool pick_mode = false;
  std::string then_open;         // test hook: open this path once the first mesh is shown
  int bench_frames = 0;
  bool benchmark = false;        // --benchmark: load, pick, rotate, step; print key=value figures; exit
  int window_w = 1280, window_h = 800;
  int msaa = -1;                 // samples of the window's framebuffer; -1: auto
  std::string screenshot_dir;    // where F12 writes; default: current directory
};

}  // namespace bmd::viewer
