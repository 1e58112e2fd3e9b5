// bmd-studio: command line -> Options -> Viewer.
#include "method.h"
#include "options.h"
#include "huge_pages.h"
#include "number_checks.h"
#include "signals.h"
#include "viewer.h"

#include <CLI/CLI.hpp>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

#include <filesystem>
#include <tuple>

namespace {

bool parse_size(const std::string& s, int& w, int& h) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X')) return false;
  if (a < 16 || b < 16 || a > 16384 || b > 16384) return false;
  w = a;
  h = b;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  bmd::app::remove_temporaries_on_signals();  // Ctrl+C during a save leaves no temporary file
  // 4 KiB pages unless BMD_HUGE_PAGES=1: a long-lived process would keep
  // every peak on large pages (huge_pages.h says why).
  bmd::app::use_huge_pages(false);
  // Every step and every llvmpipe frame allocates and frees tens of MB (step
  // results, the rasteriser's vertex and bin buffers). glibc would hand each
  // block back to the kernel and fault it in again next time; measured on the
  // 557K-vertex mesh that was 40-150 ms of a 250 ms step-to-frame. Where
  // glibc's malloc is the allocator (sanitizer builds), keep blocks below
  // 32 MiB in the heap, and up to 256 MiB free at its top before it is
  // trimmed.
#if defined(__GLIBC__) && !defined(BMD_HAVE_MIMALLOC)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  bmd::viewer::Options o;
  CLI::App app{"bmd-studio " BMD_STUDIO_VERSION
               ": interactive bilateral mesh denoising (Fleishman et al. 2003).\n"
               "Without MESH it opens the bundled noisy fandisk. With --screenshot it renders\n"
               "(after --iterations steps) and exits. Default parameters: sigma_c = mean edge\n"
               "length, rho = 2 sigma_c, sigma_s = 0.35 mean edge lengths (as bmd denoise);\n"
               "--pick V --radius R sets sigma_c = R, rho = 2R, sigma_s = estimate at vertex V."};
  std::string size, window;
  app.add_option("mesh", o.mesh, "Mesh to open (obj, ply, off, stl)");
  app.add_option("--reference", o.reference, "A clean mesh to judge against (Judge tab): theta, Ev, distances");
  app.add_option("--screenshot", o.screenshot, "Render to this PNG and exit (refuses to overwrite; see --overwrite)");
  app.add_option("--size", size, "Screenshot size WxH (default: window size)");
  app.add_flag("--split", o.split, "Split view: before (as loaded) | after (current)");
  app.add_flag("--flat", o.flat, "Flat shading");
  app.add_flag("--wireframe", o.wireframe, "Wireframe overlay");
  app.add_option("--overlay", o.overlay,
                 "Overlay on both panes: curvature | error | displacement | self-intersections | colours (the file's "
                 "vertex colours) | texture (the file's texture, or a checker of its coordinates) | none (default: "
                 "curvature on pane B in a window, none in a screenshot)")
      ->check(CLI::IsMember({"curvature", "error", "displacement", "self-intersections", "colours", "texture", "none"}));
  app.add_option("--tab", o.tab, "Panel tab shown first: denoise | judge | view")
      ->check(CLI::IsMember({"denoise", "judge", "view"}));
  app.add_option("--region", o.region, "Load this region file (bmd denoise --region's format) and keep steps to it")
      ->check(CLI::ExistingFile);
  app.add_option("--region-border", o.region_border, "The region's soft border, mean edges (default 2)")
      ->check(bmd::app::non_negative_number());
  app.add_flag("--protect", o.protect, "With --region: filter everything but the region");
  app.add_option("--pick", o.pick_vertex, "Pick parameters at this vertex (0-based) ...")
      ->check(bmd::app::non_negative_number());
  app.add_option("--radius", o.radius, "... over this radius (model units)")
      ->check(bmd::app::positive_number())
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            // The pick sets rho = 2 radius, which must stay finite.
            return std::isfinite(2 * std::strtod(s.c_str(), nullptr)) ? std::string()
                                                                        : "must be below 8.9e307, as rho = 2 x radius (got " + s + ")";
          },
          ""));
  app.add_option("--iterations", o.iterations, "Run N steps of pane B (the right one) after loading")
      ->check(bmd::app::non_negative_number());
  app.add_option("--stop-when", o.stop_when,
                 "Let --iterations / --a-iterations stop early, as bmd denoise's option: theta, estimate[:STEPS], "
                 "probe:FRACTION, self-intersections (default: run every step asked for)");
  app.add_option("--a-method", o.a_method,
                 "Pane A's method: none (the mesh as loaded, default), " + bmd::method_names_text());
  app.add_option("--b-method", o.b_method, "Pane B's method (default bilateral)");
  app.add_option("--a-options", o.a_options,
                 "Pane A's parameters, key=value,... e.g. lambda=0.5,mu=-0.53 or sigma-f-edges=1.5 (keys as bmd "
                 "denoise's options; lengths in mean edges)");
  app.add_option("--b-options", o.b_options, "Pane B's parameters, as --a-options");
  app.add_option("--a-iterations", o.a_iterations, "Run N steps of pane A after loading")
      ->check(bmd::app::non_negative_number());
  app.add_flag("--with-ui", o.with_ui, "Screenshot includes the panels");
  app.add_flag("--transparent", o.transparent, "Screenshot with a transparent background");
  app.add_flag("--caption", o.caption, "Screenshots carry a caption: file, iteration and parameters");
  app.add_flag("--overwrite", o.overwrite, "--screenshot may replace an existing file");
  app.add_option("--dump-state", o.dump_state,
                 "Keep this JSON file up to date with the viewer state (atomic rewrites)");
  app.add_flag("--no-confirm", o.no_confirm, "Never ask before discarding unsaved changes (tests)");
  app.add_flag("--pick-mode", o.pick_mode, "Start in parameter-picking mode");
  app.add_option("--then-open", o.then_open, "Open this path once the first mesh is shown (tests the error path)");
  app.add_option("--bench-frames", o.bench_frames, "Render N frames once loaded, print ms/frame, exit")
      ->check(bmd::app::positive_number());
  app.add_flag("--benchmark", o.benchmark,
               "Time load to first frame, picks/s, frames while rotating (proxy) and still, one step to its "
               "frame; print key=value lines, exit");
  app.add_option("--msaa", o.msaa,
                 "Multisamples of the window (default: 4 on a GPU, 0 on software GL; screenshots always 4x)")
      ->check(CLI::Range(0, 16));
  app.add_option("--window", window, "Window size WxH (default 1280x800)");
  app.add_option("--screenshot-dir", o.screenshot_dir, "Directory for F12 screenshots (default: current directory)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error 2, as bmd's and the
    // checks below (CLI11's own codes are 100 and up).
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!size.empty() && !parse_size(size, o.shot_w, o.shot_h)) {
    std::fprintf(stderr, "bmd-studio: --size %s: expected WxH, e.g. 1920x1080 (16..16384)\n", size.c_str());
    return 2;
  }
  if (!window.empty() && !parse_size(window, o.window_w, o.window_h)) {
    std::fprintf(stderr, "bmd-studio: --window %s: expected WxH, e.g. 1280x800\n", window.c_str());
    return 2;
  }
  if ((o.pick_vertex >= 0) != (o.radius > 0)) {
    std::fprintf(stderr, "bmd-studio: --pick and --radius go together\n");
    return 2;
  }
  // The panes' methods and options, checked before any loading.
  for (auto [name, opts, flag] : {std::tuple{o.a_method, o.a_options, "--a"}, std::tuple{o.b_method, o.b_options, "--b"}}) {
    bmd::viewer::MethodParams m;
    if (!m.choose(name)) {
      std::fprintf(stderr, "bmd-studio: %s-method %s: unknown method (none, %s)\n", flag, name.c_str(),
                   bmd::method_names_text().c_str());
      return 2;
    }
    try {
      bmd::viewer::apply_method_options(m, opts, 1.0);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bmd-studio: %s-options: %s\n", flag, e.what());
      return 2;
    }
  }
  if (o.overlay == "error" && o.reference.empty()) {
    std::fprintf(stderr, "bmd-studio: --overlay error needs --reference CLEAN (the error is the angle to the clean "
                         "mesh's normals)\n");
    return 2;
  }
  if (!o.stop_when.empty()) {
    try {
      (void)bmd::parse_stop_rule(o.stop_when);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bmd-studio: %s\n", e.what());  // names the option itself
      return 2;
    }
  }
  if (o.a_iterations > 0 && o.a_method == "none") {
    std::fprintf(stderr, "bmd-studio: --a-iterations needs --a-method (pane A shows the mesh as loaded)\n");
    return 2;
  }
  if ((o.pick_vertex >= 0) && o.b_method != "bilateral") {
    std::fprintf(stderr, "bmd-studio: --pick sets the bilateral filter's parameters of pane B: use it with --b-method bilateral\n");
    return 2;
  }
  std::error_code ec;
  if (!o.screenshot.empty() && !o.overwrite && std::filesystem::exists(o.screenshot, ec)) {
    std::fprintf(stderr, "bmd-studio: %s exists; pass --overwrite to replace it\n", o.screenshot.c_str());
    return 2;
  }
  // Said before loading and rendering, which can take a while on a big mesh.
  auto check_folder = [](const std::filesystem::path& dir, const std::string& what) {
    std::error_code e;
    const std::filesystem::path d = dir.empty() ? std::filesystem::path(".") : dir;
    std::string why;
    if (!std::filesystem::exists(d, e)) why = "folder " + d.string() + " does not exist";
    else if (!std::filesystem::is_directory(d, e)) why = d.string() + " is not a folder";
    else if (access(d.c_str(), W_OK | X_OK) != 0) why = "folder " + d.string() + " is not writable";
    if (!why.empty()) std::fprintf(stderr, "bmd-studio: %s: cannot write there: %s\n", what.c_str(), why.c_str());
    return why.empty();
  };
  if (!o.screenshot.empty() &&
      !check_folder(std::filesystem::path(o.screenshot).parent_path(), "--screenshot " + o.screenshot))
    return 1;
  if (!o.screenshot_dir.empty() && !check_folder(o.screenshot_dir, "--screenshot-dir " + o.screenshot_dir)) return 1;
  if (!o.reference.empty() && !std::filesystem::exists(o.reference, ec)) {
    std::fprintf(stderr, "bmd-studio: %s: no such file (--reference)\n", o.reference.c_str());
    return 1;
  }
  if (!o.mesh.empty() && !std::filesystem::exists(o.mesh, ec)) {
    std::fprintf(stderr, "bmd-studio: %s: no such file\n", o.mesh.c_str());
    return 1;
  }
  bmd::viewer::Viewer viewer(std::move(o));
  return viewer.run();
}
