// bmd: Bilateral Mesh Denoising on the command line.
//
// Exit codes: 0 success; 1 a file or mesh problem (unreadable input, output
// exists, invalid mesh); 2 a usage problem (unknown option, value out of range).
#include "core/bilateral.h"
#include "core/errors.h"
#include "core/estimate.h"
#include "core/io.h"
#include "core/metrics.h"
#include "core/noise.h"
#include "core/volume.h"

#include "huge_pages.h"
#include "signals.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>

namespace fs = std::filesystem;

namespace {

constexpr int kExitFile = 1;
constexpr int kExitUsage = 2;

std::string fmt(double x, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}
std::string exact(double x) { return fmt(x, 17); }

// A progress line on stderr that redraws in place on a terminal and stays quiet
// otherwise (logs get one line per iteration instead).
struct Progress {
  bool tty = isatty(STDERR_FILENO);
  std::string label;
  int last = -1;
  bool operator()(float f) {
    if (!tty) return true;
    int pct = static_cast<int>(f * 100);
    if (pct != last) {
      last = pct;
      std::fprintf(stderr, "\r%s %3d%%", label.c_str(), pct);
      std::fflush(stderr);
    }
    return true;
  }
  void done() {
    if (tty && last >= 0) std::fprintf(stderr, "\r\033[K");
    last = -1;
  }
};

bmd::Mesh load(const std::string& path, bmd::LoadReport* report = nullptr) {
  Progress p{.label = "loading " + path};
  bmd::LoadOptions opt;
  opt.progress = std::ref(p);
  bmd::LoadReport local;
  bmd::Mesh m = bmd::load_mesh(path, report ? report : &local, opt);
  p.done();
  const bmd::LoadReport& r = report ? *report : local;
  if (r.faces_on_split_vertices)
    std::cerr << path << ": " << r.faces_on_split_vertices << " non-manifold faces kept on "
              << r.vertices_added_by_split << " split vertices\n";
  return m;
}

// Refuses before any work is done, so a long run does not end in "file exists".
void check_output(const std::string& out, bool overwrite) {
  bmd::mesh_format_of(out);  // throws for an unknown extension
  if (!overwrite && fs::exists(out))
    throw bmd::IoError(out, "file exists (use --overwrite to replace it)");
}

// Core says "file exists"; the flag that changes that is the CLI's to name
// (a file created after check_output, while the run was busy).
void save(const bmd::Mesh& mesh, const std::string& out, const bmd::SaveOptions& so) {
  try {
    bmd::save_mesh(mesh, out, so);
  } catch (const bmd::IoError& e) {
    if (e.reason() != "file exists") throw;
    throw bmd::IoError(e.path(), e.reason() + " (use --overwrite to replace it)");
  }
}

struct DenoiseArgs {
  std::string in, out;
  std::optional<double> sigma_c, sigma_c_edges, sigma_s, sigma_s_edges, rho, radius, radius_edges;
  std::optional<int> estimate_at;
  bool adaptive = false, preserve_volume = false, include_self = false, overwrite = false, ascii = false;
  int iterations = 3, normal_rings = 1, threads = 0;
  std::string neighbourhood = "connected", normal_weighting = "area";
};

// Values given in mean edge lengths (and the defaults, which are) need an edge
// of non-zero length; without this check a mesh of isolated points or of faces
// collapsed to points was reported as "sigma_c must be a positive number (got
// 0.000000)", a usage error about an option the user never gave.
void check_edge_units(double edge, bool used) {
  if (used && !(edge > 0))
    throw bmd::InvalidMesh(
        "the mesh has no edge of non-zero length, so parameters in mean edge lengths are undefined: "
        "give them in model units (--sigma-c, --sigma-s, --radius)");
}

int run_denoise(const DenoiseArgs& a) {
  check_output(a.out, a.overwrite);
  bmd::LoadReport rep;
  bmd::Mesh mesh = load(a.in, &rep);
  for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";  // as `bmd info` prints them
  const double edge = bmd::mean_edge_length(mesh);
  check_edge_units(edge, a.sigma_c_edges || a.sigma_s_edges || a.radius_edges ||
                             (!a.estimate_at && !a.adaptive && (!a.sigma_c || !a.sigma_s)));
  bmd::BilateralParams p;  // sigmas left at 0 take the core's defaults, relative to the mean edge
  p.adaptive = a.adaptive;
  p.preserve_volume = a.preserve_volume;
  p.include_self = a.include_self;
  p.normal_rings = a.normal_rings;
  p.threads = a.threads;
  p.neighbourhood = a.neighbourhood == "ball" ? bmd::Neighbourhood::Ball : bmd::Neighbourhood::Connected;
  p.normal_weighting = a.normal_weighting == "unit-sum" ? bmd::NormalWeighting::UnitSum : bmd::NormalWeighting::Area;
  std::string how;
  if (a.estimate_at) {
    double r = a.radius ? *a.radius : *a.radius_edges * edge;
    auto e = bmd::estimate_parameters(mesh, *a.estimate_at, r);
    if (e.neighbours == 0)
      throw bmd::InvalidArgument("no vertex lies within radius " + fmt(r) + " of vertex " +
                                 std::to_string(*a.estimate_at) + ": choose a larger radius");
    // A zero estimate must not fall back to the default silently.
    if (!(e.sigma_s > 0) && !a.sigma_s && !a.sigma_s_edges && !a.adaptive)
      throw bmd::InvalidArgument("sigma_s must be a positive number (got " + std::to_string(e.sigma_s) + ")");
    p = e.to_params(p);
    how = "estimated at vertex " + std::to_string(*a.estimate_at) + " from " + std::to_string(e.neighbours) + " neighbours";
  }
  if (a.sigma_c) p.sigma_c = *a.sigma_c;
  if (a.sigma_c_edges) p.sigma_c = *a.sigma_c_edges * edge;
  if (a.sigma_s) p.sigma_s = *a.sigma_s;
  if (a.sigma_s_edges) p.sigma_s = *a.sigma_s_edges * edge;
  if (a.rho) p.rho = *a.rho;
  else if (!a.estimate_at) p.rho = 0;  // 2 sigma_c
  if (a.estimate_at && (a.sigma_c || a.sigma_c_edges)) p.rho = 2 * p.sigma_c;
  if (!p.adaptive) p = bmd::resolve_params(p, edge);  // in model units, to print them

  if (p.adaptive)
    std::cout << "parameters: adaptive (per vertex sigma_c = shortest edge, sigma_s = std of |h|)\n";
  else
    std::cout << "parameters: sigma_c=" << fmt(p.sigma_c) << " sigma_s=" << fmt(p.sigma_s) << " rho=" << fmt(p.rho)
              << " (mean edge " << fmt(edge) << (how.empty() ? "" : "; " + how) << ")\n";
  const double v0 = bmd::signed_volume(mesh).volume;
  Progress prog;
  bmd::BilateralStats s;
  bmd::BilateralFilter filter(mesh);
  for (int i = 0; i < a.iterations; ++i) {
    prog.label = "iteration " + std::to_string(i + 1) + "/" + std::to_string(a.iterations);
    s = filter.step(mesh, p, std::ref(prog), a.iterations > 1);
    prog.done();
    std::cout << "iteration " << i + 1 << ": moved " << s.vertices_moved << ", fixed " << s.vertices_fixed
              << ", mean neighbours " << fmt(s.mean_neighbours, 4) << ", max displacement " << fmt(s.max_displacement)
              << ", mean displacement " << fmt(s.mean_displacement) << "\n";
  }
  auto vi = bmd::signed_volume(mesh);
  std::cout << "volume: " << fmt(v0) << " -> " << fmt(vi.volume) << " (ratio " << fmt(v0 != 0 ? vi.volume / v0 : 0)
            << (vi.loops_closed ? ", " + std::to_string(vi.loops_closed) + " boundary loops closed virtually" : "")
            << (p.preserve_volume ? ", preserved" : "") << ")\n";
  bmd::SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? bmd::Encoding::Ascii : bmd::Encoding::Binary;
  save(mesh, a.out, so);
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

struct NoiseArgs {
  std::string in, out, direction = "normal";
  std::optional<double> sigma_edges, sigma_diagonal;
  double impulsive = 0;
  std::uint64_t seed = 1;
  bool overwrite = false, ascii = false;
};

int run_noise(const NoiseArgs& a) {
  check_output(a.out, a.overwrite);
  bmd::Mesh mesh = load(a.in);
  bmd::NoiseParams p;
  if (a.sigma_diagonal) {
    p.sigma = *a.sigma_diagonal;
    p.scale = bmd::NoiseScale::BBoxDiagonal;
  } else {
    p.sigma = *a.sigma_edges;
  }
  p.direction = a.direction == "random" ? bmd::NoiseDirection::Random : bmd::NoiseDirection::Normal;
  p.impulsive_fraction = a.impulsive;
  p.seed = a.seed;
  auto s = bmd::add_noise(mesh, p);
  std::cout << "noise: sigma=" << fmt(s.sigma_model) << " (model units), " << s.vertices_displaced
            << " vertices displaced, seed " << a.seed << "\n";
  bmd::SaveOptions so;
  so.overwrite = a.overwrite;
  so.encoding = a.ascii ? bmd::Encoding::Ascii : bmd::Encoding::Binary;
  save(mesh, a.out, so);
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

int run_metrics(const std::string& result, const std::string& reference, bool json) {
  bmd::Mesh r = load(result), c = load(reference);
  auto m = bmd::compare_meshes(r, c);
  if (json) {
    std::cout << "{\"theta_deg\": " << exact(m.theta_deg) << ", \"ev\": " << exact(m.ev)
              << ", \"mean_vertex_distance\": " << exact(m.mean_vertex_distance)
              << ", \"volume_ratio\": " << exact(m.volume_ratio) << "}\n";
  } else {
    std::cout << "theta_deg=" << fmt(m.theta_deg) << "\nev=" << fmt(m.ev)
              << "\nmean_vertex_distance=" << fmt(m.mean_vertex_distance) << "\nvolume_ratio=" << fmt(m.volume_ratio)
              << "\n";
  }
  return 0;
}

int run_info(const std::string& in) {
  bmd::LoadReport rep;
  bmd::Mesh m = load(in, &rep);
  auto s = bmd::summarize(m);
  auto v = bmd::signed_volume(m);
  std::cout << "file: " << in << " (" << rep.format << ")\n"
            << "vertices: " << s.vertices << " (" << s.unreferenced_vertices << " unreferenced)\n"
            << "faces: " << s.faces;
  if (rep.polygons_triangulated) std::cout << " (" << rep.polygons_triangulated << " polygons triangulated)";
  std::cout << "\nedges: " << s.edges << "\n"
            << "boundary loops: " << s.boundary_loops << " (" << s.boundary_edges << " boundary edges)\n"
            << "non-manifold: " << rep.faces_on_split_vertices << " faces kept on " << rep.vertices_added_by_split
            << " split vertices\n"
            << "degenerate faces: " << s.degenerate_faces << "\n"
            << "mean edge length: " << fmt(s.mean_edge) << "\n"
            << "bounding box: [" << fmt(s.bbox_min[0]) << ", " << fmt(s.bbox_min[1]) << ", " << fmt(s.bbox_min[2])
            << "] - [" << fmt(s.bbox_max[0]) << ", " << fmt(s.bbox_max[1]) << ", " << fmt(s.bbox_max[2]) << "]\n"
            << "volume: " << fmt(v.volume);
  if (v.loops_closed) std::cout << " (" << v.loops_closed << " boundary loops closed virtually)";
  std::cout << "\n";
  for (const auto& n : rep.notes) std::cout << "note: " << n << "\n";
  return 0;
}

int run_estimate(const std::string& in, int vertex, std::optional<double> radius, std::optional<double> radius_edges) {
  bmd::Mesh m = load(in);
  check_edge_units(bmd::mean_edge_length(m), !radius);
  double r = radius ? *radius : *radius_edges * bmd::mean_edge_length(m);
  auto e = bmd::estimate_parameters(m, vertex, r);
  std::cout << "sigma_c=" << exact(e.sigma_c) << "\nsigma_s=" << exact(e.sigma_s) << "\nrho=" << exact(e.rho)
            << "\nneighbours=" << e.neighbours << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bmd::app::remove_temporaries_on_signals();  // Ctrl+C during a save leaves no temporary file
  bmd::app::use_huge_pages();  // the heap on 2 MiB pages (huge_pages.h says why)
  CLI::App app{"bmd: Bilateral Mesh Denoising (Fleishman, Drori, Cohen-Or 2003) for OBJ, PLY, OFF and STL meshes.\n"
               "Vertex indices are 0-based in file order. Exit codes: 0 ok, 1 file or mesh problem, 2 usage problem."};
  app.set_version_flag("--version", std::string("bmd ") + BMD_VERSION);
  app.require_subcommand(1);
  app.get_formatter()->column_width(40);

  DenoiseArgs d;
  auto* den = app.add_subcommand("denoise", "Denoise a mesh with the bilateral filter");
  den->add_option("IN", d.in, "Input mesh (.obj .ply .off .stl)")->required();
  den->add_option("-o,--output", d.out, "Output mesh; format from the extension")->required();
  auto* sc = den->add_option("--sigma-c", d.sigma_c, "Closeness sigma in model units (default 1 mean edge)")->check(CLI::PositiveNumber);
  auto* sce = den->add_option("--sigma-c-edges", d.sigma_c_edges, "Closeness sigma in mean edge lengths")->check(CLI::PositiveNumber);
  auto* ss = den->add_option("--sigma-s", d.sigma_s, "Similarity sigma in model units (default 0.35 mean edge)")->check(CLI::PositiveNumber);
  auto* sse = den->add_option("--sigma-s-edges", d.sigma_s_edges, "Similarity sigma in mean edge lengths")->check(CLI::PositiveNumber);
  den->add_option("--rho", d.rho, "Neighbourhood radius in model units (default 2 sigma_c)")->check(CLI::PositiveNumber);
  auto* est = den->add_option("--estimate-at", d.estimate_at, "The paper's scheme: sigma_c = radius, rho = 2 radius, "
                              "sigma_s = std of offsets around this vertex")->check(CLI::NonNegativeNumber);
  auto* rad = den->add_option("--radius", d.radius, "Radius for --estimate-at, model units")->check(CLI::PositiveNumber);
  auto* rade = den->add_option("--radius-edges", d.radius_edges, "Radius for --estimate-at, mean edge lengths")->check(CLI::PositiveNumber);
  auto* ada = den->add_flag("--adaptive", d.adaptive, "Per vertex: sigma_c = shortest incident edge, sigma_s = std of |h|");
  den->add_option("--iterations", d.iterations, "Number of iterations (default 3)")->check(CLI::NonNegativeNumber);
  den->add_flag("--preserve-volume", d.preserve_volume, "Rescale about the centroid to keep the volume after each step");
  den->add_option("--normal-rings", d.normal_rings, "Rings of faces averaged for the normal (default 1)")->check(CLI::Range(1, 16));
  den->add_option("--normal-weighting", d.normal_weighting, "area (default, the paper) or unit-sum")
      ->check(CLI::IsMember({"area", "unit-sum"}));
  den->add_option("--neighbourhood,--neighborhood", d.neighbourhood, "connected (default: grown over edges) or ball")
      ->check(CLI::IsMember({"connected", "ball"}));
  den->add_flag("--include-self", d.include_self, "Count the vertex as its own neighbour (off by default)");
  den->add_option("--threads", d.threads, "Threads (default 0 = all cores; the result is the same for any count)")
      ->check(CLI::NonNegativeNumber);
  den->add_flag("--ascii", d.ascii, "Write PLY or STL as text (default binary)");
  den->add_flag("--overwrite", d.overwrite, "Replace the output file if it exists");
  sc->excludes(sce);
  ss->excludes(sse);
  rad->excludes(rade);
  rad->needs(est);
  rade->needs(est);
  ada->excludes(est)->excludes(sc)->excludes(sce)->excludes(ss)->excludes(sse);
  den->callback([&] {
    if (d.estimate_at && !d.radius && !d.radius_edges)
      throw CLI::ValidationError("--estimate-at", "needs --radius or --radius-edges");
  });

  NoiseArgs n;
  auto* noi = app.add_subcommand("noise", "Add seeded synthetic noise");
  noi->add_option("IN", n.in, "Input mesh")->required();
  noi->add_option("-o,--output", n.out, "Output mesh")->required();
  auto* se = noi->add_option("--sigma-edges", n.sigma_edges, "Noise sigma in mean edge lengths")->check(CLI::NonNegativeNumber);
  auto* sd = noi->add_option("--sigma-diagonal", n.sigma_diagonal, "Noise sigma as a fraction of the bounding-box diagonal")
                 ->check(CLI::NonNegativeNumber);
  se->excludes(sd);
  noi->add_option("--direction", n.direction, "normal (default) or random")->check(CLI::IsMember({"normal", "random"}));
  noi->add_option("--impulsive", n.impulsive, "Displace only this fraction of the vertices (0..1)")->check(CLI::Range(0.0, 1.0));
  noi->add_option("--seed", n.seed, "Random seed (default 1)");
  noi->add_flag("--ascii", n.ascii, "Write PLY or STL as text (default binary)");
  noi->add_flag("--overwrite", n.overwrite, "Replace the output file if it exists");
  noi->callback([&] {
    if (!n.sigma_edges && !n.sigma_diagonal) throw CLI::RequiredError("--sigma-edges or --sigma-diagonal");
  });

  std::string result, reference;
  bool json = false;
  auto* met = app.add_subcommand("metrics", "Error of a result against a clean mesh with the same connectivity");
  met->add_option("RESULT", result, "Denoised mesh")->required();
  met->add_option("--reference", reference, "Clean mesh")->required();
  met->add_flag("--json", json, "Print JSON (keys theta_deg, ev, mean_vertex_distance, volume_ratio)");

  std::string info_in;
  auto* inf = app.add_subcommand("info", "Counts, boundary, non-manifold and degenerate elements, size, volume");
  inf->add_option("IN", info_in, "Mesh")->required();

  std::string est_in;
  int est_vertex = 0;
  std::optional<double> est_r, est_re;
  auto* esc = app.add_subcommand("estimate", "The paper's parameter estimate around a vertex");
  esc->add_option("IN", est_in, "Mesh")->required();
  esc->add_option("--vertex", est_vertex, "Centre vertex, 0-based")->required()->check(CLI::NonNegativeNumber);
  auto* er = esc->add_option("--radius", est_r, "Radius in model units")->check(CLI::PositiveNumber);
  auto* ere = esc->add_option("--radius-edges", est_re, "Radius in mean edge lengths")->check(CLI::PositiveNumber);
  er->excludes(ere);
  esc->callback([&] {
    if (!est_r && !est_re) throw CLI::RequiredError("--radius or --radius-edges");
  });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  try {
    if (*den) return run_denoise(d);
    if (*noi) return run_noise(n);
    if (*met) return run_metrics(result, reference, json);
    if (*inf) return run_info(info_in);
    if (*esc) return run_estimate(est_in, est_vertex, est_r, est_re);
  } catch (const bmd::InvalidArgument& e) {
    std::cerr << "bmd: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const bmd::Error& e) {
    std::cerr << "bmd: error: " << e.what() << "\n";
    return kExitFile;
  } catch (const std::exception& e) {
    std::cerr << "bmd: error: " << e.what() << "\n";
    return kExitFile;
  }
  return 0;
}
