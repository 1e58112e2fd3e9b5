// The methods a pane of the A | B view can run: the bilateral filter and the
// comparison methods of core/smoothing.h, behind one parameter struct and
// one stepper, so the document, the jobs and the panel treat them alike.
// GL-free. Lengths in the methods' own units (the bilateral filter's in model
// units, the others' in mean edges, as on the command line).
#pragma once

#include "core/bilateral.h"
#include "core/smoothing.h"

#include <memory>
#include <optional>
#include <string>

namespace bmd::viewer {

enum class MethodKind { AsLoaded, Bilateral, Laplacian, Taubin, Implicit, Jones, NormalBilateral };
inline constexpr int kMethodCount = 7;

const char* method_label(MethodKind k);     // for the panel: "bilateral (Fleishman 2003)"
const char* method_cli_name(MethodKind k);  // `bmd denoise --method`: "bilateral", "taubin", ...; "" for AsLoaded
std::optional<MethodKind> method_from_name(const std::string& name);  // the CLI names and "none"

struct MethodParams {
  MethodKind kind = MethodKind::Bilateral;
  BilateralParams bilateral;
  LaplacianParams laplacian;
  TaubinParams taubin;
  ImplicitFairingParams implicit;
  JonesParams jones;
  NormalBilateralParams normal;
};

// One line for labels and captions: the method's short name and its
// parameters, lengths also in mean edges (`mean_edge` of the mesh as loaded).
std::string method_summary(const MethodParams& m, double mean_edge);

// Sets one parameter of `m`'s method from "key=value" pairs separated by
// commas, the keys named as `bmd denoise`'s options without dashes:
// bilateral sigma-c-edges, sigma-s-edges, rho-edges, normal-rings,
// preserve-volume; laplacian/taubin lambda, mu; implicit dt, operator
// (umbrella|cotan), rescale (0|1); jones sigma-f-edges, sigma-g-edges;
// normal-bilateral sigma-c-edges, sigma-normal, normal-iterations,
// vertex-iterations. Throws InvalidArgument naming the key for an unknown
// key, a key of another method or a bad value.
void apply_method_options(MethodParams& m, const std::string& options, double mean_edge);

// Equal kind and equal parameters of that kind (thread counts aside).
bool same_step(const MethodParams& a, const MethodParams& b);

// Runs steps of any method on one connectivity. Each method's cached state
// (the bilateral filter's lists, the Laplacian adjacency, the implicit
// factorisation, ...) is kept between steps and started afresh when that
// method's parameters change, so a run of equal steps is what `bmd denoise
// --method M --iterations N` computes from the same start, bit for bit.
// One step at a time (the viewer's job thread).
class MethodStepper {
 public:
  explicit MethodStepper(std::shared_ptr<const MeshTopology> topology,
                         std::shared_ptr<BilateralFilter> bilateral = nullptr);
  ~MethodStepper();
  BilateralFilter& bilateral() { return *bilateral_; }
  // Heap bytes of the bilateral filter's workspace and lists (the other
  // methods' state is not counted).
  std::size_t bytes() const { return bilateral_ ? bilateral_->bytes() : 0; }
  // Frees the bilateral filter's workspace (BilateralFilter::release_workspace).
  void release_workspace() {
    if (bilateral_) bilateral_->release_workspace();
  }
  // The step's stats in the bilateral filter's struct (the fields a method
  // does not have stay 0). Throws as the method does (Cancelled, InvalidMesh,
  // InvalidArgument); AsLoaded throws InvalidArgument.
  // `more_steps_follow`: the bilateral filter keeps its candidate lists
  // (BilateralFilter::step, lists_pay_off); the result is the same.
  BilateralStats step(Mesh& mesh, const MethodParams& p, const ProgressFn& progress, bool more_steps_follow = true);

 private:
  std::shared_ptr<const MeshTopology> topology_;
  std::shared_ptr<BilateralFilter> bilateral_;
  std::unique_ptr<LaplacianSmoother> laplacian_;
  std::unique_ptr<ImplicitFairing> implicit_;
  std::unique_ptr<JonesFilter> jones_;
  std::unique_ptr<NormalBilateralFilter> normal_;
  std::optional<MethodParams> last_;  // the previous step's, to start a method afresh on a change
};

}  // namespace bmd::viewer
