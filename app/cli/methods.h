// `bmd denoise --method ...`: the comparison methods of core/smoothing.h on
// the command line. Registers each method's options (one help group per
// method), refuses an option of another method than the chosen one, and runs
// the chosen method when it is not the bilateral filter (cmd_denoise.cpp runs
// that one, as before).
#pragma once

#include "evaluate_loop.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace bmd::cli {

// Values of the method options as parsed; unset = the method's default.
struct MethodArgs {
  std::string method = "bilateral";
  std::optional<double> lambda, mu, dt, cg_tolerance, sigma_f_edges, sigma_g_edges, sigma_normal;
  std::optional<int> cg_max_iterations, normal_iterations, vertex_iterations;
  std::string op = "cotan", solver = "ldlt";
  bool no_rescale = false;
};

// What the methods share with the bilateral filter's command line.
struct DenoiseCommon {
  std::string in, out;
  std::optional<int> iterations;         // unset: the method's default
  std::optional<double> sigma_c_edges;   // --sigma-c-edges, also normal-bilateral's spatial sigma
  int threads = 0;
  bool overwrite = false, ascii = false;
  EvalArgs eval;  // --reference --report --plot --stop-when
  // The probe of the evaluation (for these methods it sets no parameter):
  // --estimate-at or --estimate-at-point, radius in model units or mean edges.
  std::optional<int> estimate_at;
  std::optional<std::string> estimate_at_point;
  std::optional<double> radius, radius_edges;
};

// The message refusing `option` (owned by `methods`) under --method `method`.
std::string not_an_option_of(const std::string& option, const std::vector<std::string>& methods,
                             const std::string& method);

// Throws InvalidArgument for values out of range that depend on each other
// (--mu against --lambda) and for --cg-tolerance outside (0, 1).
void check_method_values(const MethodArgs& args);

// A fresh stepper of the (non-bilateral) method in `args` over `mesh`, one
// step per call; sigma_c_edges is normal-bilateral's spatial sigma (unset:
// its default).
StepFn method_stepper(const MethodArgs& args, const Mesh& mesh, std::optional<double> sigma_c_edges);

// Whether the method measures lengths in mean edges (for the units check).
bool method_uses_edges(const MethodArgs& args, bool sigma_c_edges_given);

// The method's parameters as one line, e.g. "taubin lambda=0.5 mu=-0.53".
std::string describe_method(const MethodArgs& args, std::optional<double> sigma_c_edges);

class MethodOptions {
 public:
  // Adds --method and every method's own options to `denoise`.
  explicit MethodOptions(CLI::App* denoise);

  // Marks an option of the denoise command as belonging to `methods` only
  // (the bilateral filter's own options, registered by cmd_denoise.cpp), and
  // files it under that method's help group.
  void belongs_to(CLI::Option* option, const std::vector<std::string>& methods);

  // Throws InvalidArgument (exit 2) naming the first option given that the
  // chosen method does not take, and for values out of range that depend on
  // each other (--mu against --lambda).
  void check() const;

  const MethodArgs& args() const { return *args_; }
  bool bilateral() const { return args_->method == "bilateral"; }

  // Loads, runs the chosen (non-bilateral) method, prints its parameters,
  // one line per step and the volume, and saves. Returns the exit code.
  int run(const DenoiseCommon& common) const;

 private:
  struct Owned {
    CLI::Option* option;
    std::vector<std::string> methods;
  };
  std::shared_ptr<MethodArgs> args_;
  std::vector<Owned> owned_;
};

// The names --method takes, in help order.
const std::vector<std::string>& method_names();

}  // namespace bmd::cli
