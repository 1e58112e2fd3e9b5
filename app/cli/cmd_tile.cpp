// `bmd tile`: cuts a mesh into spatial tiles with halos for a tiled
// `bmd denoise` (core/tile.h), and runs one tile's job. The jobs go to
// DIR/jobs.txt, one ready command line per tile, for whatever batch engine
// the user has (GNU parallel, xargs -P, a Slurm array, ...).
#include "common.h"
#include "region_args.h"

#include "core/atomic_file.h"
#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/tile/tile.h"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>

namespace fs = std::filesystem;

namespace bmd::cli {
namespace {

struct TileArgs {
  std::string in, out, for_options;
  int tiles = 0;
  std::optional<int> run;
  std::optional<double> halo, halo_edges;
  int threads = 0;
  bool overwrite = false;
};

// The denoise options a tiled run accepts, parsed from --for as `bmd denoise`
// parses them (before the mesh is read, so a typo costs no load).
struct ForOptions {
  std::string text;
  std::optional<double> sigma_c, sigma_c_edges, sigma_s, sigma_s_edges, rho, radius, radius_edges;
  std::optional<int> estimate_at;
  bool adaptive = false, preserve_volume = false, include_self = false;
  int iterations = 3, normal_rings = 1, threads = 0;
  std::string neighbourhood = "connected", normal_weighting = "area";
  RegionArgs region;  // cut with the tiles: weights computed on the whole mesh
};

ForOptions parse_for(const std::string& text) {
  CLI::App d{"denoise options"};
  d.allow_extras(true);  // said below, by name
  ForOptions o;
  o.text = text;
  auto* sc = d.add_option("--sigma-c", o.sigma_c)->check(bmd::app::positive_number());
  auto* sce = d.add_option("--sigma-c-edges", o.sigma_c_edges)->check(bmd::app::positive_number());
  auto* ss = d.add_option("--sigma-s", o.sigma_s)->check(bmd::app::positive_number());
  auto* sse = d.add_option("--sigma-s-edges", o.sigma_s_edges)->check(bmd::app::positive_number());
  d.add_option("--rho", o.rho)->check(bmd::app::positive_number());
  auto* est = d.add_option("--estimate-at", o.estimate_at)->check(bmd::app::non_negative_number());
  auto* rad = d.add_option("--radius", o.radius)->check(bmd::app::positive_number());
  auto* rade = d.add_option("--radius-edges", o.radius_edges)->check(bmd::app::positive_number());
  d.add_flag("--adaptive", o.adaptive);
  d.add_option("--iterations", o.iterations)->check(bmd::app::positive_number());
  d.add_flag("--preserve-volume", o.preserve_volume);
  d.add_option("--normal-rings", o.normal_rings)->check(CLI::Range(1, 16));
  d.add_option("--normal-weighting", o.normal_weighting)->check(CLI::IsMember({"area", "unit-sum"}));
  d.add_option("--neighbourhood,--neighborhood", o.neighbourhood)->check(CLI::IsMember({"connected", "ball"}));
  d.add_flag("--include-self", o.include_self);
  d.add_option("--threads", o.threads)->check(bmd::app::non_negative_number());
  add_region_options(&d, o.region);
  sc->excludes(sce);
  ss->excludes(sse);
  rad->excludes(rade);
  rad->needs(est);
  rade->needs(est);
  try {
    d.parse(text, false);
  } catch (const CLI::ParseError& e) {
    throw InvalidArgument("--for \"" + text + "\": " + e.what());
  }
  if (!d.remaining().empty()) {
    // An option of `bmd denoise` that tiles do not take, or a typo.
    const std::string first = d.remaining().front();
    for (const char* o : {"--method", "--reference", "--report", "--plot", "--stop-when", "--estimate-at-point",
                          "--auto", "--adaptive-sigma-s"})
      if (first.rfind(o, 0) == 0)
        throw InvalidArgument("--for \"" + text + "\": " + first.substr(0, first.find('=')) +
                              " is an option of bmd denoise that a tiled run does not take (it runs the bilateral "
                              "filter on the whole mesh); run bmd denoise for it");
    throw InvalidArgument("--for \"" + text + "\": " + leftover_message(d));
  }
  if (o.estimate_at && !o.radius && !o.radius_edges)
    throw InvalidArgument("--for: --estimate-at needs --radius or --radius-edges");
  return o;
}

// Resolved to model units on the whole mesh exactly as `bmd denoise`
// resolves them (so both runs use the same bits): `edge` is the whole mesh's
// mean edge; `mesh` is needed only for --estimate-at.
TiledDenoise resolve_for(const ForOptions& o, double edge, const Mesh* mesh, const std::string& path) {
  std::string in_edges;  // the model-unit options replacing what is in mean edges
  const bool defaults = !o.estimate_at && !o.adaptive;
  if (o.sigma_c_edges || (defaults && !o.sigma_c)) in_edges += "--sigma-c";
  if (o.sigma_s_edges || (defaults && !o.sigma_s)) in_edges += std::string(in_edges.empty() ? "" : ", ") + "--sigma-s";
  if (o.radius_edges) in_edges += std::string(in_edges.empty() ? "" : ", ") + "--radius";
  check_edge_units(path, edge, in_edges);
  TiledDenoise job;
  job.iterations = o.iterations;
  job.options_text = o.text;
  BilateralParams& p = job.params;
  p.adaptive = o.adaptive;
  p.preserve_volume = o.preserve_volume;
  p.include_self = o.include_self;
  p.normal_rings = o.normal_rings;
  p.threads = cap_threads(o.threads);
  p.neighbourhood = o.neighbourhood == "ball" ? Neighbourhood::Ball : Neighbourhood::Connected;
  p.normal_weighting = o.normal_weighting == "unit-sum" ? NormalWeighting::UnitSum : NormalWeighting::Area;
  if (o.adaptive || o.preserve_volume || p.neighbourhood == Neighbourhood::Ball) check_tileable(p);  // the reason, first
  if (o.estimate_at) {
    const double r = o.radius ? *o.radius : *o.radius_edges * edge;
    auto e = estimate_parameters(*mesh, *o.estimate_at, r);
    if (e.neighbours == 0)
      throw InvalidArgument("no vertex lies within radius " + fmt(r) + " of vertex " + std::to_string(*o.estimate_at) +
                            ": choose a larger radius");
    if (!(e.sigma_s > 0) && !o.sigma_s && !o.sigma_s_edges)
      throw InvalidArgument("sigma_s must be a positive number (got " + std::to_string(e.sigma_s) + ")");
    p = e.to_params(p);
  }
  if (o.sigma_c) p.sigma_c = *o.sigma_c;
  if (o.sigma_c_edges) p.sigma_c = *o.sigma_c_edges * edge;
  if (o.sigma_s) p.sigma_s = *o.sigma_s;
  if (o.sigma_s_edges) p.sigma_s = *o.sigma_s_edges * edge;
  if (o.rho) p.rho = *o.rho;
  else if (!o.estimate_at) p.rho = 0;
  if (o.estimate_at && (o.sigma_c || o.sigma_c_edges)) p.rho = 2 * p.sigma_c;
  p = resolve_params(p, edge);
  check_tileable(p);
  return job;
}

// The input as the cut reads it. Flat arrays read without the Mesh, unless
// the options need the Mesh itself (--estimate-at fits σs around a vertex)
// or the loader would change the file's faces (non-manifold ones go on
// copied corners): then the Mesh, loaded as `bmd denoise` loads it, is
// converted (and freed before the cut).
TileSource read_source(const std::string& path, const ForOptions& o, TiledDenoise& job) {
  // A region's border is geodesic over the whole mesh: its weights need the
  // Mesh, as bmd denoise --region computes them.
  if (!o.estimate_at && !o.region.active()) {
    Progress p("loading " + path);
    std::optional<TileSource> s = read_tile_source(path, std::ref(p));
    p.done();
    if (s) {
      job = resolve_for(o, s->mean_edge, nullptr, path);
      return std::move(*s);
    }
  }
  const Mesh mesh = load(path);
  TileSource s = tile_source(mesh);
  job = resolve_for(o, s.mean_edge, &mesh, path);
  job.weights = region_weights_for(o.region, mesh);
  return s;
}

// Single quotes for a POSIX shell: GNU parallel, xargs sh -c and Slurm's
// bash all read jobs.txt lines through one.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string self_path() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("bmd") : p.string();
}

int run_cut(const TileArgs& a) {
  const fs::path dir = fs::absolute(a.out);
  if (!a.overwrite && fs::exists(dir / "manifest.json"))
    throw IoError(dir / "manifest.json", "file exists (use --overwrite to replace the cut)");
  const ForOptions fo = parse_for(a.for_options);
  TiledDenoise job;
  const TileSource src = read_source(a.in, fo, job);
  double halo = 0;
  if (a.halo) halo = *a.halo;
  if (a.halo_edges) halo = *a.halo_edges * src.mean_edge;
  Progress prog("writing tiles");
  auto rep = cut_tiles(src, a.in, a.tiles, job, halo, dir, a.overwrite, std::ref(prog));
  prog.done();
  std::string jobs;
  const std::string bmd = quoted(self_path());
  for (int t = 0; t < a.tiles; ++t) jobs += bmd + " tile " + quoted(dir.string()) + " --run " + std::to_string(t) + "\n";
  write_file_atomically(dir / "jobs.txt", jobs, true);
  std::cout << "parameters: sigma_c=" << fmt(job.params.sigma_c) << " sigma_s=" << fmt(job.params.sigma_s)
            << " rho=" << fmt(job.params.rho) << " iterations=" << job.iterations << "\n"
            << "halo: " << fmt(rep.halo) << " (reach " << fmt(rep.reach) << ", longest edge " << fmt(rep.longest_edge)
            << ")\n";
  for (int t = 0; t < a.tiles; ++t)
    std::cout << "tile " << t << ": " << rep.core[static_cast<std::size_t>(t)] << " core vertices, "
              << rep.vertices[static_cast<std::size_t>(t)] << " with the halo\n";
  std::cout << "wrote " << (dir / "manifest.json").string() << " and " << (dir / "jobs.txt").string() << " ("
            << a.tiles << " jobs)\n";
  return 0;
}

int run_job(const TileArgs& a) {
  Progress prog("tile " + std::to_string(*a.run));
  auto r = run_tile(a.in, *a.run, cap_threads(a.threads), std::ref(prog));
  prog.done();
  std::cout << "tile " << r.index << ": " << r.proven << " of " << r.core << " core vertices proven exact ("
            << r.vertices << " vertices with the halo, max displacement " << fmt(r.max_displacement) << ")\n";
  return 0;
}

}  // namespace

Subcommand add_tile(CLI::App& app) {
  auto args = std::make_shared<TileArgs>();
  TileArgs& a = *args;
  auto* t = app.add_subcommand("tile", "Cut a mesh into tiles with halos for a tiled denoise (IN --tiles N --for "
                                       "\"OPTIONS\" -o DIR), or run one tile's job (DIR --run I)");
  t->add_option("IN", a.in, "Input mesh to cut, or the cut's directory with --run")->required();
  auto* tiles = t->add_option("--tiles", a.tiles, "Number of spatial tiles")->check(bmd::app::positive_number());
  auto* fo = t->add_option("--for", a.for_options,
                           "The `bmd denoise` options of the run, as one string (e.g. \"--iterations 5 --sigma-c-edges 1\"; "
                           "a region, --region-sphere X,Y,Z,R or --region FILE, is cut with the tiles)");
  auto* out = t->add_option("-o,--output", a.out, "Directory for the tiles, manifest.json and jobs.txt");
  auto* halo = t->add_option("--halo", a.halo, "Halo width in model units (default: the options' reach + 2 sigma_s per iteration)")
                   ->check(bmd::app::positive_number());
  auto* halo_e = t->add_option("--halo-edges", a.halo_edges, "Halo width in mean edge lengths")->check(bmd::app::positive_number());
  auto* run = t->add_option("--run", a.run, "Run tile I of the cut in directory IN (a line of jobs.txt)")
                  ->check(bmd::app::non_negative_number());
  auto* th = t->add_option("--threads", a.threads, "Threads for --run (default: the options'; same result for any count)")
                 ->check(bmd::app::non_negative_number());
  auto* ow = t->add_flag("--overwrite", a.overwrite, "Replace an earlier cut in DIR");
  halo->excludes(halo_e);
  for (CLI::Option* o : {tiles, fo, out, halo, halo_e, ow}) run->excludes(o);
  th->needs(run);
  return {t, [args, tiles, fo, out] {
            const TileArgs& a = *args;
            if (a.run) return run_job(a);
            if (!tiles->count() || !fo->count() || !out->count())
              throw InvalidArgument("cutting a mesh needs --tiles N, --for \"OPTIONS\" and -o DIR");
            return run_cut(a);
          }};
}

}  // namespace bmd::cli
