// What every `bmd` subcommand shares: exit codes, number formatting, the
// progress line, and loading/saving with the CLI's own hints.
#pragma once

#include "core/estimate.h"
#include "core/io.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>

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

// Option checks whose messages a user can read ("must be > 0 (got -1)"), where
// CLI11's ranges print the largest double in 309 digits. Both refuse
// non-numbers, NaN and infinities.
CLI::Validator positive_number();      // > 0
CLI::Validator non_negative_number();  // >= 0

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

// Loads with a progress line; reports non-manifold repairs on stderr.
Mesh load(const std::string& path, LoadReport* report = nullptr);

// Refuses before any work is done, so a long run does not end in "file exists".
void check_output(const std::string& out, bool overwrite);

// Core says "file exists"; the flag that changes that is the CLI's to name.
void save(const Mesh& mesh, const std::string& out, const SaveOptions& so);

// Values given in mean edge lengths (and the defaults, which are) need an edge
// of non-zero length. `instead`: the options in model units that replace them
// ("--sigma-c, --sigma-s"); empty if nothing is in mean edges.
void check_edge_units(const std::string& path, double edge, const std::string& instead);

// What `denoise --estimate-at` and `estimate` check of the paper's estimate.
// Fewer than two vertices have no spread of offsets: refused, with the radius
// that would reach two. A sigma_s of 0 is refused when it would be used
// (`sigma_s_used`). Below kSteadyEstimate vertices a warning goes to stderr.
// `centre` names the centre in messages ("vertex 2220"); `is_vertex`: the
// centre is a vertex (counted among the estimate's vertices).
inline constexpr std::size_t kSteadyEstimate = 8;
void check_estimate(const EstimatedParams& e, const std::string& centre, bool is_vertex, bool sigma_s_used);

// --threads as the filter should take it: above the machine's hardware
// threads it is capped, with a note on stderr.
int cap_threads(int requested);

// One function per subcommand, each in its own cmd_*.cpp.
Subcommand add_denoise(CLI::App& app);
Subcommand add_noise(CLI::App& app);
Subcommand add_metrics(CLI::App& app);
Subcommand add_info(CLI::App& app);
Subcommand add_estimate(CLI::App& app);

}  // namespace bmd::cli
