// What a pane of the A | B view runs: a method of the registry
// (core/methods.h) with its settings, or none (the mesh as loaded). The
// names, labels, options, defaults and steppers all come from the registry;
// this file only keeps the bilateral filter's parameters in model units (the
// paper's pick writes them) and each method's settings while another one is
// chosen. GL-free.
#pragma once

#include "core/filter/bilateral.h"
#include "core/methods/methods.h"
#include "core/region/region.h"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bmd::viewer {

// The region a step is kept to (core/region.h): per-vertex weights, and
// how `bmd denoise` names the same region ("--region FILE ...", empty while
// the selection is not saved to a file).
struct RegionChoice {
  std::vector<float> weights;
  std::string options;
  std::string summary;  // "region of 312 vertices, border 2 e"
  std::uint64_t version = 0;  // of the selection it was made from (Document)
};

struct MethodParams {
  MethodParams();  // the bilateral filter, every method at its defaults
  // The registry's method, or null: the pane shows the mesh as loaded.
  const MethodInfo* method = nullptr;
  // The bilateral filter's parameters, model units (sigmas 0: not yet set).
  BilateralParams bilateral;
  // Every other method's settings, in registry order, kept across a change
  // of method in the chooser.
  std::vector<MethodSettings> others;
  // Set for a step kept to a region (the Region panel); null: the whole mesh.
  std::shared_ptr<const RegionChoice> region;

  bool as_loaded() const { return method == nullptr; }
  bool is(std::string_view name) const { return method && method->name == name; }
  std::string name() const { return method ? method->name : std::string(); }  // "" as loaded
  // Chooses a method by its registry name, "none" or "as-loaded"; false for
  // an unknown name (nothing changes).
  bool choose(std::string_view name);
  // The chosen method's settings for editing (not the bilateral filter's,
  // whose are `bilateral`). Throws InvalidArgument when as loaded.
  MethodSettings& own();
  // The settings a step runs with: the bilateral filter's from `bilateral`.
  MethodSettings settings() const;
};

// The name a command line takes for the pane: "none" when as loaded.
std::string method_cli_name(const MethodParams& m);
const char* method_label(const MethodParams& m);  // for the chooser

// One line for labels and captions: the method and its parameters, lengths
// also in mean edges (`mean_edge` of the mesh as loaded).
std::string method_summary(const MethodParams& m, double mean_edge);

// "key=value,..." through the registry (apply_options): the keys are the
// method's `bmd denoise` options without dashes. For the bilateral filter
// the *-edges keys are taken in mean edges of `mean_edge` and stored in
// model units. Throws InvalidArgument naming the key.
void apply_method_options(MethodParams& m, const std::string& options, double mean_edge);

// Equal method and equal settings (thread counts aside), and the same region.
bool same_step(const MethodParams& a, const MethodParams& b);

// Runs steps of any method on one connectivity, through the registry's
// steppers. A stepper is kept between steps and made afresh when the
// method's settings change, so a run of equal steps is what `bmd denoise
// --method M --iterations N` computes from the same start, bit for bit. The
// bilateral filter (its candidate lists) is kept across changes. One step at
// a time (the viewer's job thread).
class MethodStepper {
 public:
  explicit MethodStepper(std::shared_ptr<const MeshTopology> topology,
                         std::shared_ptr<BilateralFilter> bilateral = nullptr);
  ~MethodStepper();
  BilateralFilter& bilateral() { return *bilateral_; }
  // Heap bytes of the bilateral filter's workspace and lists.
  std::size_t bytes() const;
  void release_workspace();  // BilateralFilter::release_workspace
  // Throws as the method does (Cancelled, InvalidMesh, InvalidArgument);
  // as loaded throws InvalidArgument. `more_steps_follow`: the bilateral
  // filter keeps its candidate lists; the result is the same.
  MethodStepStats step(Mesh& mesh, const MethodParams& p, const ProgressFn& progress, bool more_steps_follow = true);

 private:
  std::shared_ptr<const MeshTopology> topology_;
  std::shared_ptr<BilateralFilter> bilateral_;
  std::unique_ptr<bmd::MethodStepper> current_;
  std::optional<MethodSettings> last_;  // what current_ was made for
};

}  // namespace bmd::viewer
