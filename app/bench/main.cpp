// bmd-bench: prints one `key=value` line per case and a summary line last.
//
//   bmd-bench            all cases (bunny, its Loop subdivisions x2 ~557K and x3 ~2.2M)
//   bmd-bench --quick    only the ~557K cases (under a minute on 2 cores)
//   bmd-bench --runs N   timed runs per case (median reported; one warm-up run first)
//   bmd-bench --write-mesh OUT.ply   save the noisy ~557K mesh (for `bmd-studio OUT.ply --bench-frames N`) and exit
//   bmd-bench --eval     only the evaluation cases (metrics against the clean mesh, self-intersections)
//   bmd-bench --huge     only the CLI path at ~8.9M vertices (the bunny Loop-subdivided 4 times):
//                        load, 2 steps, save and peak memory per vertex of a process doing just that
//   bmd-bench --huge --write-mesh OUT.ply   save that ~8.9M mesh and exit
//   bmd-bench --huge --mesh FILE            the same CLI-path case on FILE (no subdividing)
//   bmd-bench --huge --viewer               also the viewer's frame benchmark on that mesh
//                        (`bmd-studio MESH --benchmark` in a child; needs a display, e.g. xvfb-run;
//                        the viewer is found beside this build, or at $BMD_STUDIO)
//
// The reference is OpenMesh's JacobiLaplaceSmootherT (one iteration, one
// thread) on the same mesh in the same run, so ratios hold on a busy machine.
#include "core/filter/bilateral.h"
#include "core/curvature.h"
#include "core/errors.h"
#include "core/eval/evaluate.h"
#include "core/io/io.h"
#include "core/noise.h"
#include "core/eval/self_intersections.h"
#include "core/methods/methods.h"
#include "huge_pages.h"

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <OpenMesh/Tools/Smoother/JacobiLaplaceSmootherT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// Live-heap accounting, to state the filter's extra memory per vertex.
namespace {
std::atomic<long long> g_live{0}, g_peak{0};
void note_alloc(long long n) {
  long long now = g_live.fetch_add(n) + n;
  long long peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
}
}  // namespace

void* operator new(std::size_t n) {
  void* p = std::malloc(n + 16);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  note_alloc(static_cast<long long>(n));
  return static_cast<char*>(p) + 16;
}
void operator delete(void* p) noexcept {
  if (!p) return;
  char* base = static_cast<char*>(p) - 16;
  g_live.fetch_sub(static_cast<long long>(*reinterpret_cast<std::size_t*>(base)));
  std::free(base);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
// The nothrow forms too (std::inplace_merge's temporary buffer, the parallel
// Morton sort): left to the library's, their blocks lacked the size header
// that operator delete above reads, and it freed 16 bytes before them.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new(n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Median of `runs` timed calls after one warm-up call; `setup` runs untimed before each.
double median_ms(int runs, const std::function<void()>& setup, const std::function<void()>& body) {
  std::vector<double> t;
  for (int i = 0; i <= runs; ++i) {
    setup();
    auto t0 = Clock::now();
    body();
    if (i > 0) t.push_back(ms_since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

bmd::Mesh loop_subdivide(const bmd::Mesh& in, int times) {
  bmd::Mesh m = in;
  // Unreferenced vertices carry no faces to subdivide; drop them for this
  // synthetic mesh (deleting needs the flags, which bmd::Mesh does not carry).
  m.request_vertex_status();
  m.request_edge_status();
  m.request_face_status();
  for (auto v : m.vertices())
    if (m.is_isolated(v)) m.delete_vertex(v, false);
  m.garbage_collection();
  m.release_vertex_status();
  m.release_edge_status();
  m.release_face_status();
  OpenMesh::Subdivider::Uniform::LoopT<bmd::Mesh, double> loop;
  loop.attach(m);
  loop(static_cast<std::size_t>(times));
  loop.detach();
  return m;
}

double reference_ms(const bmd::Mesh& mesh, int runs) {
  bmd::Mesh work = mesh;
  work.request_vertex_normals();
  work.request_face_normals();
  std::vector<bmd::Vec3> start = bmd::positions(work);
  // Only the iteration is timed: initialize() (untimed, as our list build is
  // not in later_step_ms) costs OpenMesh several times more than smooth(1).
  OpenMesh::Smoother::JacobiLaplaceSmootherT<bmd::Mesh> s(work);
  s.initialize(OpenMesh::Smoother::SmootherT<bmd::Mesh>::Tangential_and_Normal,
               OpenMesh::Smoother::SmootherT<bmd::Mesh>::C0);
  return median_ms(
      runs, [&] { bmd::set_positions(work, start); }, [&] { s.smooth(1); });
}

struct Summary {
  int cases = 0;
  double best_mvups = 0;
};

void filter_case(const std::string& name, const bmd::Mesh& mesh, double ref_ms, int runs, double sc_edges,
                 bmd::Neighbourhood nb, bool adaptive, int threads, Summary& sum) {
  const double edge = bmd::mean_edge_length(mesh);
  bmd::BilateralParams p;
  p.sigma_c = sc_edges * edge;
  p.sigma_s = 0.35 * edge;
  p.neighbourhood = nb;
  p.adaptive = adaptive;
  p.threads = threads;
  const auto topo = std::make_shared<const bmd::MeshTopology>(bmd::build_topology(mesh));
  bmd::Mesh work = mesh;
  const std::vector<bmd::Vec3> start = bmd::positions(mesh);
  bmd::BilateralStats st;
  long long extra = 0;
  std::size_t workspace = 0;
  // One run = kSteps consecutive steps from the noisy mesh with a fresh
  // workspace, as in the viewer or `bmd denoise`: the first step builds the
  // candidate lists, the later ones reuse them. ms_per_iter is the median of
  // the later steps (one more iteration on a mesh being filtered); the first
  // step and the mean over the run are printed beside it. Ball and adaptive
  // neighbourhoods keep no lists, so for them one step is a run.
  const int kSteps = (nb == bmd::Neighbourhood::Connected && !adaptive) ? 5 : 1;
  std::vector<double> first, later;
  int call = 0;  // median_ms's first call is its warm-up: its steps are not kept either
  const double run_ms = median_ms(
      runs, [&] { bmd::set_positions(work, start); },
      [&] {
        long long before = g_live.load();
        g_peak = before;
        bmd::BilateralFilter filter(topo);
        const bool warm_up = call++ == 0;
        for (int k = 0; k < kSteps; ++k) {
          auto t0 = Clock::now();
          st = filter.step(work, p);
          if (!warm_up) (k == 0 ? first : later).push_back(ms_since(t0));
        }
        workspace = filter.bytes();
        extra = std::max(extra, g_peak.load() - before);
      });
  std::sort(first.begin(), first.end());
  std::sort(later.begin(), later.end());
  if (later.empty()) later = first;
  const double ms = later[later.size() / 2];
  const double v = static_cast<double>(mesh.n_vertices());
  const double mvups = v / (ms * 1e-3) / 1e6;
  // The fair comparison of work: vertex-neighbour pairs per second per
  // thread, against the Laplacian's vertices x mean valence per second.
  const double valence = v > 0 ? 2.0 * static_cast<double>(mesh.n_edges()) / v : 0;
  const double pairs_per_thread = v * st.mean_neighbours / (ms * 1e-3) / threads / 1e6;
  const double ref_pairs = v * valence / (ref_ms * 1e-3) / 1e6;
  std::printf("case=%s V=%zu threads=%d sigma_c_edges=%g neighborhood=%s%s neighbours=%.1f ms_per_iter=%.1f "
              "Mvups=%.2f ref_ms=%.1f ratio=%.2f Mpairs_per_s_per_thread=%.1f ref_Mpairs_per_s=%.1f "
              "first_step_ms=%.1f mean_of_%d_steps_ms=%.1f "
              "extra_bytes_per_vertex=%.0f workspace_bytes_per_vertex=%.0f topology_bytes_per_vertex=%.0f\n",
              name.c_str(), mesh.n_vertices(), threads, adaptive ? 0.0 : sc_edges,
              nb == bmd::Neighbourhood::Ball ? "ball" : "connected", adaptive ? " mode=adaptive" : "", st.mean_neighbours,
              ms, mvups, ref_ms, ms / ref_ms, pairs_per_thread, ref_pairs, first[first.size() / 2], kSteps,
              run_ms / kSteps, extra / v,
              static_cast<double>(workspace) / v,
              static_cast<double>(bmd::topology_bytes(*topo)) / v);
  std::fflush(stdout);
  ++sum.cases;
  if (!adaptive && nb == bmd::Neighbourhood::Connected && sc_edges == 1.0) sum.best_mvups = std::max(sum.best_mvups, mvups);
}

void io_case(const std::string& name, const bmd::Mesh& mesh, int runs) {
  fs::path dir = fs::temp_directory_path() / "bmd-bench";
  fs::create_directories(dir);
  for (std::string ext : {"obj", "ply"}) {
    fs::path f = dir / (name + "." + ext);
    bmd::SaveOptions so;
    so.overwrite = true;
    double save = median_ms(runs, [] {}, [&] { bmd::save_mesh(mesh, f, so); });
    double load = median_ms(runs, [] {}, [&] { bmd::Mesh m = bmd::load_mesh(f); });
    std::printf("case=io-%s-%s V=%zu file_mb=%.1f save_ms=%.0f load_ms=%.0f", name.c_str(), ext.c_str(),
                mesh.n_vertices(), fs::file_size(f) / 1e6, save, load);
    if (ext == "obj") {
      // tinyobjloader's bare parse of the same bytes: the floor for OBJ loading.
      std::ifstream in(f, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      std::string text = ss.str();
      double bare = median_ms(runs, [] {}, [&] {
        std::istringstream is(text);
        tinyobj::attrib_t a;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> mats;
        std::string warn, err;
        tinyobj::LoadObj(&a, &shapes, &mats, &warn, &err, &is, nullptr, false);
      });
      std::printf(" tinyobj_parse_ms=%.0f load_ratio=%.2f", bare, load / bare);
    }
    std::printf("\n");
    std::fflush(stdout);
    fs::remove(f);
  }
}

// The price of keeping a file's attributes (docs/attributes.md): the same
// geometry as a binary PLY with float s t and uchar red green blue per
// vertex, and as an OBJ with vertex colours, a vt per vertex named by every
// corner and a material, loaded and saved back with and without the
// attributes. attr_ratio: load + save with them over without.
void attributes_case(const std::string& name, const bmd::Mesh& mesh, int runs) {
  fs::path dir = fs::temp_directory_path() / "bmd-bench";
  fs::create_directories(dir);
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
  auto colour = [](std::size_t i, int k) { return static_cast<unsigned>((i * (37 + 11 * k)) % 256); };
  for (std::string ext : {"ply", "obj"}) {
    const fs::path f = dir / (name + "-attr." + ext), out = dir / (name + "-attr-out." + ext);
    {
      std::ofstream o(f, std::ios::binary);
      if (ext == "ply") {
        o << "ply\nformat binary_little_endian 1.0\nelement vertex " << nv
          << "\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\n"
             "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face "
          << nf << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (auto v : mesh.vertices()) {
          const auto i = static_cast<std::size_t>(v.idx());
          const bmd::Vec3& p = mesh.point(v);
          const float xyzst[5] = {float(p[0]), float(p[1]), float(p[2]), float(i % 1000) / 1000.f, float(i % 997) / 997.f};
          o.write(reinterpret_cast<const char*>(xyzst), sizeof xyzst);
          for (int k = 0; k < 3; ++k) o.put(static_cast<char>(colour(i, k)));
        }
        for (auto fh : mesh.faces()) {
          o.put(3);
          for (auto v : mesh.fv_range(fh)) {
            const int idx = v.idx();
            o.write(reinterpret_cast<const char*>(&idx), sizeof idx);
          }
        }
      } else {
        o << "mtllib bench.mtl\n";
        for (auto v : mesh.vertices()) {
          const auto i = static_cast<std::size_t>(v.idx());
          const bmd::Vec3& p = mesh.point(v);
          o << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << colour(i, 0) / 255.0 << ' ' << colour(i, 1) / 255.0
            << ' ' << colour(i, 2) / 255.0 << '\n';
        }
        for (std::size_t i = 0; i < nv; ++i) o << "vt " << (i % 1000) / 1000.0 << ' ' << (i % 997) / 997.0 << '\n';
        o << "usemtl skin\n";
        for (auto fh : mesh.faces()) {
          o << 'f';
          for (auto v : mesh.fv_range(fh)) o << ' ' << v.idx() + 1 << '/' << v.idx() + 1;
          o << '\n';
        }
      }
    }
    auto run = [&](bool keep) {
      return median_ms(runs, [] {}, [&] {
        bmd::FileAttributes a;
        bmd::LoadOptions lo;
        if (keep) lo.attributes = &a;
        const bmd::Mesh m = bmd::load_mesh(f, nullptr, lo);
        bmd::SaveOptions so;
        so.overwrite = true;
        if (keep) so.attributes = &a;
        bmd::save_mesh(m, out, so);
      });
    };
    const double plain = run(false), kept = run(true);
    std::printf("case=io-attr-%s-%s V=%zu file_mb=%.1f load_save_ms=%.0f plain_load_save_ms=%.0f attr_ratio=%.2f\n",
                name.c_str(), ext.c_str(), nv, fs::file_size(f) / 1e6, kept, plain, kept / plain);
    std::fflush(stdout);
    fs::remove(f);
    fs::remove(out);
  }
}

// The judging budgets at ~557K vertices on 2 threads (judging after every
// step must not slow stepping down noticeably): the metrics against the
// clean mesh in <= 100 ms, the self-intersection count in <= 300 ms. On the
// noisy mesh and after 3 filter steps (where the filter makes intersections).
void eval_case(const std::string& name, const bmd::Mesh& clean, const bmd::Mesh& noisy, int runs,
               const std::vector<int>& thread_counts) {
  auto t0 = Clock::now();
  bmd::Evaluator eval(clean);
  const double build_ms = ms_since(t0);
  bmd::Mesh filtered = noisy;
  bmd::BilateralParams p;
  bmd::bilateral_denoise(filtered, p, 3);
  for (const auto* which : {"noisy", "filtered3"}) {
    const bmd::Mesh& m = std::string(which) == "noisy" ? noisy : filtered;
    for (int th : thread_counts) {
      bmd::ReferenceMetrics r;
      bmd::EvalOptions o;
      o.threads = th;
      const double ms = median_ms(runs, [] {}, [&] { r = eval.evaluate(m, o); });
      o.surface_distance = bmd::SurfaceDistance::Always;
      bmd::ReferenceMetrics rs;
      const double two_sided_ms = median_ms(runs, [] {}, [&] { rs = eval.evaluate(m, o); });
      const double face_ms = median_ms(runs, [] {}, [&] { auto e = eval.face_normal_error_deg(m, th); });
      std::size_t count = 0;
      const double si_ms = median_ms(runs, [] {}, [&] { count = bmd::count_self_intersections(m, nullptr, th); });
      // After a step, as the viewer and `denoise --report` count: the finder
      // has seen this connectivity already (its layout is kept).
      bmd::SelfIntersectionFinder finder;
      finder.count(noisy, nullptr, th);
      const double step_ms = median_ms(runs, [] {}, [&] { finder.count(m, nullptr, th); });
      std::printf("case=eval-%s-%s V=%zu threads=%d evaluate_ms=%.1f theta_deg=%.4f ev=%.6g "
                  "evaluate_two_sided_ms=%.1f hausdorff=%.6g face_error_ms=%.1f self_intersections=%zu "
                  "self_intersections_ms=%.1f self_intersections_step_ms=%.1f evaluator_build_ms=%.1f\n",
                  name.c_str(), which, m.n_vertices(), th, ms, r.theta_deg, r.ev, two_sided_ms, rs.hausdorff, face_ms,
                  count, si_ms, step_ms, build_ms);
      std::fflush(stdout);
    }
  }
}

// The CLI path at scale, as `bmd denoise IN -o OUT --iterations 2` does it:
// load the binary PLY, build the filter, step, save. Runs in a child process
// (cli_path_child) so that its peak RSS is that of a process doing only
// this, not of the bench that subdivided the mesh.
int cli_path_child(const std::string& file, int iterations) {
  auto t0 = Clock::now();
  bmd::Mesh mesh = bmd::load_mesh(file);
  const double load = ms_since(t0);
  const double v = static_cast<double>(mesh.n_vertices());
  const double heap_loaded = static_cast<double>(g_live.load());
  const double load_peak = static_cast<double>(g_peak.load());  // the load's own peak, before the filter's
  bmd::BilateralParams p;  // the defaults of `bmd denoise`: sigma_c 1 edge, sigma_s 0.35 edge
  double topo = 0, steps_total = 0, filter_bytes = 0, topology_bytes = 0;
  std::string steps;
  {
    // Scoped as in `bmd denoise`: the filter is gone before the mesh is saved.
    t0 = Clock::now();
    bmd::BilateralFilter filter(mesh);
    topo = ms_since(t0);
    for (int i = 0; i < iterations; ++i) {
      t0 = Clock::now();
      filter.step(mesh, p, {}, bmd::lists_pay_off(iterations));
      const double ms = ms_since(t0);
      steps_total += ms;
      if (i) steps.push_back(',');
      steps.append(std::to_string(static_cast<int>(ms)));
    }
    filter_bytes = static_cast<double>(filter.bytes());
    topology_bytes = static_cast<double>(bmd::topology_bytes(filter.topology()));
  }
  const fs::path out = fs::temp_directory_path() / "bmd-bench" / "cli-path-out.ply";
  fs::create_directories(out.parent_path());
  bmd::SaveOptions so;
  so.overwrite = true;
  t0 = Clock::now();
  bmd::save_mesh(mesh, out, so);
  const double save = ms_since(t0);
  fs::remove(out);
  // Bytes per vertex: the loaded mesh (with what loading left on the heap),
  // the filter's topology and workspace, and the heap's peak.
  std::printf("V=%zu load_ms=%.0f topology_ms=%.0f steps_ms=%s steps_total_ms=%.0f save_ms=%.0f "
              "mesh_bytes_per_vertex=%.0f topology_bytes_per_vertex=%.0f workspace_bytes_per_vertex=%.0f "
              "load_heap_peak_bytes_per_vertex=%.0f heap_peak_bytes_per_vertex=%.0f",
              mesh.n_vertices(), load, topo, steps.c_str(), steps_total, save, heap_loaded / v, topology_bytes / v,
              filter_bytes / v, load_peak / v, static_cast<double>(g_peak.load()) / v);
  std::fflush(stdout);
  return 0;
}

// Starts `exe` with `argv` (null-terminated) and its stdout on a pipe, and
// reads that to the end into `text`; the caller reaps `pid`. False when it
// could not start.
bool spawn_and_read(const std::string& exe, std::vector<char*>& argv, std::string& text, pid_t& pid) {
  int out[2];
  if (pipe(out) != 0) return false;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  const int spawned = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  if (spawned != 0) {
    close(out[0]);
    return false;
  }
  char buf[4096];
  for (ssize_t n; (n = read(out[0], buf, sizeof buf)) > 0;) text.append(buf, std::size_t(n));
  close(out[0]);
  return true;
}

// Runs cli_path_child in a fresh process and adds its peak RSS (whole
// process: heap, adjacency, lists, page tables' worth of what it touched).
// `last_step_ms`, when given, gets its last step's time (the viewer case's
// yardstick).
bool cli_path_case(const std::string& name, const std::string& file, std::size_t vertices, int iterations,
                   double* last_step_ms = nullptr) {
  std::printf("case=cli-%s iterations=%d ", name.c_str(), iterations);
  std::fflush(stdout);
  const std::string its = std::to_string(iterations);
  std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<char*> argv = {self.data(), const_cast<char*>("--cli-path"), const_cast<char*>(file.c_str()),
                             const_cast<char*>("--iterations"), const_cast<char*>(its.c_str()), nullptr};
  pid_t pid;
  const auto t0 = Clock::now();
  std::string text;
  if (!spawn_and_read(self, argv, text, pid)) {
    std::printf("error=spawn\n");
    return false;
  }
  while (!text.empty() && text.back() == '\n') text.pop_back();
  std::printf("%s", text.c_str());
  if (const auto at = text.find("steps_ms="); last_step_ms && at != std::string::npos) {
    const std::string list = text.substr(at + 9, text.find(' ', at) - at - 9);  // "145,116"
    const std::size_t comma = list.rfind(',');
    *last_step_ms = std::atof(list.c_str() + (comma == std::string::npos ? 0 : comma + 1));
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  const double wall = ms_since(t0);
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::printf(" process_ms=%.0f peak_rss_mb=%.0f peak_rss_bytes_per_vertex=%.0f%s\n", wall, ru.ru_maxrss / 1024.0,
              ru.ru_maxrss * 1024.0 / static_cast<double>(vertices), ok ? "" : " error=child_failed");
  std::fflush(stdout);
  return ok;
}

// Runs `bmd-studio FILE --benchmark` and prints one line of its figures
// (the viewer's own key=value lines, the headline ones in this order), then
// the unaccounted memory's share of the accounted buffers and, given the
// CLI's step time on the same mesh, the viewer's second step against it.
bool viewer_case(const std::string& name, const std::string& file, double cli_step_ms = 0) {
  std::printf("case=viewer-%s", name.c_str());
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    std::printf(" skipped=no_display (run it under xvfb-run -a -s \"-screen 0 1600x900x24\")\n");
    return true;
  }
  const char* env = std::getenv("BMD_STUDIO");
  const fs::path self = fs::read_symlink("/proc/self/exe");
  std::string studio = env && *env ? env : (self.parent_path().parent_path() / "viewer" / "bmd-studio").string();
  if (!(env && *env) && !fs::exists(studio)) studio = (self.parent_path() / "bmd-studio").string();  // side by side
  std::vector<char*> argv = {studio.data(), const_cast<char*>(file.c_str()), const_cast<char*>("--benchmark"), nullptr};
  pid_t pid;
  std::string text;
  if (!spawn_and_read(studio, argv, text, pid)) {
    std::printf(" error=spawn (%s)\n", studio.c_str());
    return false;
  }
  std::map<std::string, std::string> got;
  int status = 0;
  waitpid(pid, &status, 0);
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) got[line.substr(0, eq)] = line.substr(eq + 1);
  for (const char* key : {"vertices", "load_to_first_frame_ms", "ready_after_first_frame_ms", "picks_per_s",
                          "frame_ms_rotating_proxy", "frame_ms_rotating_full", "frame_ms_still", "step_to_frame_ms",
                          "first_step_ms", "second_step_ms", "second_step_method_ms", "second_step_undo_pack_ms",
                          "second_step_render_arrays_ms", "second_step_to_idle_ms",
                          "peak_rss_first_frame_bytes_per_vertex", "peak_rss_after_step_bytes_per_vertex",
                          "peak_rss_end_bytes_per_vertex", "rss_end_bytes_per_vertex",
                          "mem_after_second_step_buf_sum_bytes_per_vertex",
                          "mem_after_second_step_buf_unaccounted_bytes_per_vertex"})
    if (auto it = got.find(key); it != got.end()) std::printf(" %s=%s", key, it->second.c_str());
  const auto sum = got.find("mem_after_second_step_buf_sum_bytes_per_vertex"),
             rest = got.find("mem_after_second_step_buf_unaccounted_bytes_per_vertex"),
             step = got.find("second_step_ms");
  if (sum != got.end() && rest != got.end() && std::atof(sum->second.c_str()) > 0)
    std::printf(" unaccounted_share=%.3f", std::atof(rest->second.c_str()) / std::atof(sum->second.c_str()));
  if (step != got.end() && cli_step_ms > 0)
    std::printf(" step_ratio_to_cli=%.2f", std::atof(step->second.c_str()) / cli_step_ms);
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::printf("%s\n", ok ? "" : " error=viewer_failed");
  std::fflush(stdout);
  return ok;
}

// Every registry method's default run (its default iterations, default
// settings) on `mesh`, one run each on `threads` threads, beside the paper's
// filter: how the methods compare in speed at this size.
void methods_case(const std::string& name, const bmd::Mesh& mesh, int threads) {
  for (const bmd::MethodInfo& info : bmd::methods()) {
    bmd::Mesh m = mesh;
    const bmd::MethodSettings settings(info);
    const auto t0 = Clock::now();
    auto stepper = info.make(m, settings, {});
    for (int i = 0; i < info.default_iterations; ++i) stepper->step(m, {}, i + 1 < info.default_iterations, threads);
    const double ms = ms_since(t0);
    std::printf("case=method-%s-%s V=%zu threads=%d iterations=%d ms=%.0f ms_per_iteration=%.0f\n", info.name.c_str(),
                name.c_str(), mesh.n_vertices(), threads, info.default_iterations, ms,
                ms / info.default_iterations);
    std::fflush(stdout);
  }
}

// "element vertex N" of a PLY header (0 if there is none).
std::size_t ply_vertex_count(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
    std::istringstream words(line);
    std::string a, b;
    std::size_t n = 0;
    if (words >> a >> b >> n && a == "element" && b == "vertex") return n;
  }
  throw bmd::IoError(file, "no 'element vertex' line in the PLY header");
}

// The ~8.9M-vertex bunny (Loop-subdivided 4 times, noisy as the others).
bmd::Mesh huge_bunny(const bmd::Mesh& bunny) {
  bmd::Mesh m = loop_subdivide(bunny, 4);
  bmd::NoiseParams np;
  np.sigma = 0.2;
  np.seed = 2003;
  bmd::add_noise(m, np);
  return m;
}

int huge_case(const bmd::Mesh& bunny, const std::string& write_mesh, const std::string& mesh_file, bool viewer) {
  std::string file = mesh_file;
  std::size_t vertices = 0;
  try {
    if (file.empty()) {
      auto t0 = Clock::now();
      bmd::Mesh m = huge_bunny(bunny);
      vertices = m.n_vertices();
      std::fprintf(stderr, "bunny-sub4 (%zu vertices) prepared in %.1f s\n", vertices, ms_since(t0) / 1000);
      bmd::SaveOptions so;
      so.overwrite = !write_mesh.empty() ? false : true;
      file = !write_mesh.empty() ? write_mesh : (fs::temp_directory_path() / "bmd-bench" / "bunny-sub4.ply").string();
      fs::create_directories(fs::absolute(file).parent_path());
      bmd::save_mesh(m, file, so);
      if (!write_mesh.empty()) {
        std::printf("wrote %s (%zu vertices)\n", file.c_str(), vertices);
        return 0;
      }
    } else {
      vertices = ply_vertex_count(file);  // from the header: loading it here would double the run
    }
  } catch (const bmd::Error& e) {
    std::fprintf(stderr, "bmd-bench: %s\n", e.what());
    return 1;
  }
  const std::string name = mesh_file.empty() ? "bunny-sub4" : fs::path(file).stem().string();
  double cli_step_ms = 0;
  bool ok = cli_path_case(name, file, vertices, 2, &cli_step_ms);
  if (viewer) ok = viewer_case(name, file, cli_step_ms) && ok;
  if (mesh_file.empty()) fs::remove(file);
  std::printf("summary cases=%d V=%zu malloc_huge_pages=%d\n", viewer ? 2 : 1, vertices,
              bmd::app::heap_info().advised ? 1 : 0);
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  bmd::app::use_huge_pages();  // as the other programs do, so the figures are theirs
  bool quick = false, eval_only = false, methods_only = false;
  int runs = 3;
  std::string write_mesh, mesh_file, cli_path;
  bool huge = false, viewer = false;
  int iterations = 2;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--write-mesh") && i + 1 < argc) write_mesh = argv[++i], quick = true;
    else if (!std::strcmp(argv[i], "--eval")) eval_only = quick = true;

    else if (!std::strcmp(argv[i], "--huge")) huge = true;
    else if (!std::strcmp(argv[i], "--viewer")) viewer = true;
    else if (!std::strcmp(argv[i], "--methods")) methods_only = quick = true;
    else if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) mesh_file = argv[++i];
    else if (!std::strcmp(argv[i], "--cli-path") && i + 1 < argc) cli_path = argv[++i];
    else if (!std::strcmp(argv[i], "--iterations") && i + 1 < argc) iterations = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf(
          "usage: bmd-bench [--quick] [--runs N] [--write-mesh OUT] [--eval] [--methods] [--viewer] [--huge [--mesh FILE] [--viewer]]\n"
          "Times the filter, the evaluation and the CLI on generated and given meshes; prints key=value figures.\n"
          "  --quick        the small cases only\n"
          "  --runs N       repeats per case (median reported, default 3)\n"
          "  --write-mesh   write the generated benchmark mesh to OUT and time the quick cases\n"
          "  --eval         the evaluation cases only\n"
          "  --methods      every registry method's default run on the ~557K mesh, all threads\n"
          "  --viewer       the viewer's benchmark on the ~557K mesh beside the CLI's (needs a display)\n"
          "  --huge         the 8.9M-vertex case (--mesh FILE: that mesh instead; --viewer: the viewer's too)\n");
      return 0;
    } else {
      std::fprintf(stderr,
                   "usage: bmd-bench [--quick] [--runs N] [--write-mesh OUT] [--eval] [--methods] [--viewer] [--huge [--mesh FILE] [--viewer]]\n");
      return 2;
    }
  }
  if (!cli_path.empty()) return cli_path_child(cli_path, iterations);  // the child of cli_path_case
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (viewer && !huge && !mesh_file.empty()) {
    std::fprintf(stderr, "bmd-bench: --mesh goes with --huge\n");
    return 2;
  }
  if (viewer && !huge) quick = true;  // the ~557K mesh is the quick set's
  if (huge && !mesh_file.empty()) return huge_case({}, write_mesh, mesh_file, viewer);
  bmd::Mesh bunny = bmd::load_mesh(fs::path(BMD_BENCH_DATA) / "stanford-bunny.obj");
  if (huge) return huge_case(bunny, write_mesh, mesh_file, viewer);
  struct Named {
    std::string name;
    bmd::Mesh mesh;
  };
  std::vector<Named> meshes;
  auto t0 = Clock::now();
  if (!quick) meshes.push_back({"bunny", bunny});
  meshes.push_back({"bunny-sub2", loop_subdivide(bunny, 2)});
  if (!quick) meshes.push_back({"bunny-sub3", loop_subdivide(meshes.back().mesh, 1)});
  std::vector<bmd::Mesh> clean;
  for (auto& m : meshes) {
    clean.push_back(m.mesh);
    bmd::NoiseParams np;
    np.sigma = 0.2;
    np.seed = 2003;
    bmd::add_noise(m.mesh, np);
  }
  std::fprintf(stderr, "meshes prepared in %.1f s\n", ms_since(t0) / 1000);
  if (viewer && !huge) {
    // The viewer at ~557K vertices (bunny-sub2), against the CLI's step on
    // the same file: each figure of the viewer's memory and step targets.
    const fs::path file = fs::temp_directory_path() / "bmd-bench" / "bunny-sub2.ply";
    double cli_step_ms = 0;
    bool ok = false;
    try {
      fs::create_directories(file.parent_path());
      bmd::SaveOptions so;
      so.overwrite = true;
      bmd::save_mesh(meshes.back().mesh, file, so);
      const std::size_t nv = meshes.back().mesh.n_vertices();
      meshes.clear();
      clean.clear();  // the viewer's memory is measured: this process should not hold a copy meanwhile
      ok = cli_path_case("bunny-sub2", file.string(), nv, 2, &cli_step_ms);
      ok = viewer_case("bunny-sub2", file.string(), cli_step_ms) && ok;
    } catch (const bmd::Error& e) {
      std::fprintf(stderr, "bmd-bench: %s\n", e.what());
    }
    fs::remove(file);
    return ok ? 0 : 1;
  }
  if (!write_mesh.empty()) {
    try {
      bmd::save_mesh(meshes.back().mesh, write_mesh);
    } catch (const bmd::Error& e) {
      std::fprintf(stderr, "bmd-bench: %s\n", e.what());
      return 1;
    }
    std::printf("wrote %s (%zu vertices)\n", write_mesh.c_str(), meshes.back().mesh.n_vertices());
    return 0;
  }

  Summary sum;
  // One thread and all cores (just one case on a single-core machine).
  const std::vector<int> thread_counts = hw > 1 ? std::vector<int>{1, hw} : std::vector<int>{1};
  for (std::size_t i = 0; i < meshes.size(); ++i)
    if (meshes[i].name == "bunny-sub2") eval_case(meshes[i].name, clean[i], meshes[i].mesh, runs, thread_counts);
  if (eval_only) return 0;
  if (methods_only) {
    for (auto& [name, mesh] : meshes)
      if (name == "bunny-sub2") methods_case(name, mesh, hw);
    return 0;
  }
  for (auto& [name, mesh] : meshes) {
    const double ref = reference_ms(mesh, runs);
    for (double sc : {1.0, 2.0}) {
      for (auto nb : {bmd::Neighbourhood::Connected, bmd::Neighbourhood::Ball}) {
        for (int th : thread_counts) filter_case(name, mesh, ref, runs, sc, nb, false, th, sum);
      }
    }
    for (int th : thread_counts) filter_case(name, mesh, ref, runs, 1.0, bmd::Neighbourhood::Connected, true, th, sum);
    bmd::MeshTopology topo;
    double topo_ms = median_ms(runs, [] {}, [&] { topo = bmd::build_topology(mesh); });
    double curv = median_ms(runs, [] {}, [&] { auto h = bmd::mean_curvature(mesh, topo, hw); });
    double curv1 = median_ms(runs, [] {}, [&] { auto h = bmd::mean_curvature(mesh, topo, 1); });
    std::printf("case=curvature-%s V=%zu threads=%d ms=%.1f ms_1thread=%.1f topology_build_ms=%.1f\n", name.c_str(),
                mesh.n_vertices(), hw, curv, curv1, topo_ms);
  }
  io_case(quick ? "bunny-sub2" : "bunny-sub3", meshes.back().mesh, std::min(runs, 2));
  attributes_case(quick ? "bunny-sub2" : "bunny-sub3", meshes.back().mesh, std::min(runs, 2));
  std::printf("summary cases=%d best_Mvups_connected_sigma1=%.2f hardware_threads=%d runs=%d malloc_huge_pages=%d\n",
              sum.cases, sum.best_mvups, hw, runs, bmd::app::heap_info().advised ? 1 : 0);
  return 0;
}
