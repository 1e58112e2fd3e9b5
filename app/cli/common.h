// What every `bmd` subcommand shares: exit codes, number formatting, the
// progress line, and loading/saving with the CLI's own hints.
#pragma once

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
// of non-zero length.
void check_edge_units(double edge, bool used);

// One function per subcommand, each in its own cmd_*.cpp.
Subcommand add_denoise(CLI::App& app);
Subcommand add_noise(CLI::App& app);
Subcommand add_metrics(CLI::App& app);
Subcommand add_info(CLI::App& app);
Subcommand add_estimate(CLI::App& app);
Subcommand add_tile(CLI::App& app);
Subcommand add_merge(CLI::App& app);

}  // namespace bmd::cli
