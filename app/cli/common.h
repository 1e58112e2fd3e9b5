// What every `bmd` subcommand shares: exit codes, number formatting, the
// progress line, and loading/saving with the CLI's own hints.
#pragma once

#include "core/closest_point.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "core/noise_level.h"

#include "number_checks.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace bmd::cli {

constexpr int kExitFile = 1;   // a file or mesh problem
constexpr int kExitUsage = 2;  // a usage problem

// A registered subcommand: `run` is called when it was the one parsed.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

std::string fmt(double x, int digits = 6);
inline std::string exact(double x) { return fmt(x, 17); }

// Option checks whose messages a user can read ("must be > 0 (got -1)"),
// shared with the viewer (app/common/number_checks.h).
using app::non_negative_number;
using app::positive_number;
// "X,Y,Z": three finite numbers separated by commas (no spaces needed).
CLI::Validator point_triple();
Vec3 parse_point(const std::string& text);  // a text point_triple() accepted

// A progress line on stderr that redraws in place on a terminal and stays quiet
// otherwise (logs get one line per iteration instead).
struct Progress {
  std::string label;
  int last = -1;
  bool tty;
  explicit Progress(std::string l = {});
  bool operator()(float f);
  void done();
};

// "unknown option '--itrations' (did you mean --iterations?)" for the first
// argument `cmd` left over (allow_extras), or "" when none is.
std::string leftover_message(const CLI::App& cmd);

// Loads with a progress line; reports non-manifold repairs on stderr.
// `attrs`: what the file carries besides the mesh, for save() to write back.
Mesh load(const std::string& path, LoadReport* report = nullptr, FileAttributes* attrs = nullptr);

// The filters need faces: a file of points only is refused (IoError naming
// `path`, exit 1) before any work.
void require_surface(const Mesh& mesh, const std::string& path);

// On stderr, when a run without volume preservation kept less than
// kVolumeWarning of the input's volume: a coarse mesh can collapse to
// nearly nothing and still exit 0.
inline constexpr double kVolumeWarning = 0.9;
void warn_if_shrunk(double ratio);

// Refuses before any work is done, so a long run does not end in "file exists".
void check_output(const std::string& out, bool overwrite);

// Core says "file exists"; the flag that changes that is the CLI's to name.
// What the target format could not hold (SaveReport::notes) goes to stderr.
void save(const Mesh& mesh, const std::string& out, const SaveOptions& so);
// The same hint for any save (bmd merge writes without a Mesh).
void with_overwrite_hint(const std::function<void()>& save);

// The first lines of a saved mesh's comment (SaveOptions::comment): "made by
// bmd <version> (bmd <command>)" and "input: <file name>". The name without
// its folder, and no date: the same input and options give the same bytes.
std::vector<std::string> made_by(const std::string& command, const std::string& in);

// Values given in mean edge lengths (and the defaults, which are) need an edge
// of non-zero length. `instead`: the options in model units that replace them
// ("--sigma-c, --sigma-s"); empty if nothing is in mean edges.
void check_edge_units(const std::string& path, double edge, const std::string& instead);
// The same for a --method whose lengths are all in mean edges (`used`).
void check_method_edge_units(const std::string& path, double edge, bool used, const std::string& method);

// The frame the CLI computes in. Coordinates of ~1e80 and more overflow the
// filter's squares (a normal is a cross product of edges, squared to
// normalise: x^4), ~1e-100 and less underflow them, so every vertex was left
// "fixed". A mesh whose largest |coordinate| lies outside [2^-64, 2^64] is
// therefore scaled by a power of two into [0.5, 1) for the computation and
// back before saving: exact, since only exponents change, and the filter is
// the same in both frames (it has no length constant of its own; the one
// exception, the optional GNF floor of sigma_s at 1e-12, applies in the work
// frame). Meshes within that range are not touched at all. Vertices on no
// face are left as they are (never moved, and not worth a lossy underflow).
struct ModelScale {
  int exp2 = 0;    // model = work * 2^exp2
  double largest = 0;  // largest |coordinate| of a vertex on a face, model units
  // When some coordinate does not survive the scaling (it falls below
  // double's normal range in the work frame: 3e-30 beside 1e300), the
  // positions as read, so that vertices the work leaves in place come back
  // with their bits; empty when the scaling is exact.
  std::vector<Vec3> original;
  double to_work(double model) const { return std::ldexp(model, -exp2); }
  double to_model(double work) const { return std::ldexp(work, exp2); }
  // A volume (length^3) of the work frame in model units, which may lie
  // beyond double's range (1e160^3), so formatted directly.
  std::string volume(double work) const;
};
ModelScale to_work_frame(Mesh& mesh);
void to_model_frame(Mesh& mesh, const ModelScale& scale);
// The line `denoise` and `estimate` print when the mesh was scaled; "" if not.
std::string frame_note(const ModelScale& scale);
// The reference and the report are in model units: evaluating a mesh that is
// computed in a scaled frame is refused (InvalidArgument naming `path`).
void refuse_scaled_evaluation(const std::string& path, const ModelScale& scale);

// What `denoise --estimate-at` and `estimate` check of the paper's estimate.
// Fewer than two vertices have no spread of offsets: refused, with the radius
// that would reach two. A sigma_s of 0 is refused when it would be used
// (`sigma_s_used`). Below kSteadyEstimate vertices a warning goes to stderr.
// `centre` names the centre in messages ("vertex 2220"); `is_vertex`: the
// centre is a vertex (counted among the estimate's vertices).
inline constexpr std::size_t kSteadyEstimate = 8;
// `e` is in the work frame of `scale`; messages are in model units.
void check_estimate(const EstimatedParams& e, const std::string& centre, bool is_vertex, bool sigma_s_used,
                    const ModelScale& scale);

// A pick by position (`--estimate-at-point`, `estimate --point`): the surface
// point nearest `query` (model units) on `mesh` (in the work frame of
// `scale`), and the paper's estimate there, checked as check_estimate does.
// Throws InvalidMesh naming `path` if the mesh has no face.
struct PointPick {
  SurfacePoint surface;      // work frame
  EstimatedParams estimate;  // work frame
};
PointPick estimate_at_point(const std::string& path, const Mesh& mesh, const Vec3& query, double radius,
                            bool sigma_s_used, const ModelScale& scale);
// The point in model units with 17 digits (so it can be given again exactly),
// its face, weights, nearest vertex and distance from the query.
std::string describe(const PointPick& pick, const ModelScale& scale);

// "noise level: S (E mean edges, from U of N patches)": what info, denoise
// --report, sweep and --auto print.
std::string noise_level_line(const NoiseLevel& level);

// --threads as the filter should take it: above the machine's hardware
// threads it is capped, with a note on stderr.
int cap_threads(int requested);

// One function per subcommand, each in its own cmd_*.cpp.
Subcommand add_denoise(CLI::App& app);
Subcommand add_noise(CLI::App& app);
Subcommand add_metrics(CLI::App& app);
Subcommand add_info(CLI::App& app);
Subcommand add_estimate(CLI::App& app);
Subcommand add_sweep(CLI::App& app);
Subcommand add_tile(CLI::App& app);
Subcommand add_merge(CLI::App& app);

}  // namespace bmd::cli
