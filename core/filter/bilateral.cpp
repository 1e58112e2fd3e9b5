// The public filter API of core/bilateral.h: parameter defaults, the
// one-call bilateral_denoise, BilateralFilter, and the Laplacian baseline.
// Model units; defaults in mean edge lengths. The step itself is step.cpp.
#include "core/filter/bilateral.h"

#include "core/errors.h"
#include "core/filter/step.h"

#include <cmath>
#include <string>

namespace bmd {

using detail::Workspace;

BilateralParams resolve_params(const BilateralParams& params, double mean_edge) {
  auto check = [](double v, const char* name, const char* zero) {
    if (!(v >= 0) || !std::isfinite(v))
      throw InvalidArgument(std::string(name) + " must be >= 0 (0 means " + zero + "; got " + std::to_string(v) + ")");
  };
  check(params.sigma_c, "sigma_c", "one mean edge");
  check(params.sigma_s, "sigma_s", "0.35 mean edges");
  check(params.rho, "rho", "2 sigma_c");
  BilateralParams p = params;
  const bool needs_edge = !p.adaptive && (p.sigma_c == 0 || p.sigma_s == 0);
  if (needs_edge && !(mean_edge > 0 && std::isfinite(mean_edge)))
    throw InvalidMesh("the mesh has no edge of non-zero length, so sigmas relative to the mean edge are "
                      "undefined: give sigma_c and sigma_s in model units");
  if (!p.adaptive) {
    if (p.sigma_c == 0) p.sigma_c = kDefaultSigmaCEdges * mean_edge;
    if (p.sigma_s == 0) p.sigma_s = kDefaultSigmaSEdges * mean_edge;
    if (p.rho == 0) p.rho = 2 * p.sigma_c;
  }
  return p;
}

BilateralParams resolve_params(const BilateralParams& params, const Mesh& mesh) {
  const bool needs_edge = !params.adaptive && (params.sigma_c == 0 || params.sigma_s == 0);
  return resolve_params(params, needs_edge ? mean_edge_length(mesh) : 0.0);
}

BilateralStats bilateral_denoise(Mesh& mesh, const BilateralParams& params, int iterations,
                                 const ProgressFn& progress) {
  if (iterations < 0) throw InvalidArgument("iterations must be >= 0 (got " + std::to_string(iterations) + ")");
  detail::validate(resolve_params(params, mesh));  // bad parameters fail even for 0 iterations
  BilateralFilter filter(mesh);
  BilateralStats last;
  for (int i = 0; i < iterations; ++i) {
    ProgressFn sub;
    if (progress)
      sub = [&](float f) { return progress((static_cast<float>(i) + f) / static_cast<float>(iterations)); };
    last = filter.step(mesh, params, sub, lists_pay_off(iterations));
  }
  return last;
}

struct BilateralFilter::Impl {
  std::shared_ptr<const MeshTopology> topology;
  Workspace ws;
  double mean_edge = -1;  // measured when first needed (zero sigmas), then kept

  BilateralParams resolve(const BilateralParams& params, const Mesh& mesh) {
    detail::check_topology(mesh, *topology);
    const bool needs_edge = !params.adaptive && (params.sigma_c == 0 || params.sigma_s == 0);
    if (needs_edge && mean_edge < 0) mean_edge = mean_edge_length(mesh);
    return resolve_params(params, needs_edge ? mean_edge : 0.0);
  }
};

BilateralFilter::BilateralFilter(const Mesh& mesh)
    : BilateralFilter(std::make_shared<const MeshTopology>(build_topology(mesh))) {}
BilateralFilter::BilateralFilter(std::shared_ptr<const MeshTopology> topology) : impl_(std::make_unique<Impl>()) {
  if (!topology) throw InvalidArgument("BilateralFilter needs a topology");
  impl_->topology = std::move(topology);
}
BilateralFilter::~BilateralFilter() = default;
BilateralFilter::BilateralFilter(BilateralFilter&&) noexcept = default;
BilateralFilter& BilateralFilter::operator=(BilateralFilter&&) noexcept = default;

void BilateralFilter::prepare(const Mesh& mesh, const BilateralParams& params, const ProgressFn& progress) {
  detail::prepare_lists(mesh, impl_->resolve(params, mesh), *impl_->topology, impl_->ws, progress);
}

BilateralStats BilateralFilter::step(Mesh& mesh, const BilateralParams& params, const ProgressFn& progress,
                                     bool more_steps_follow) {
  return detail::step(mesh, impl_->resolve(params, mesh), *impl_->topology, impl_->ws, more_steps_follow, progress);
}

void BilateralFilter::release_workspace() { impl_->ws = detail::Workspace{}; }  // the mean edge stays

const MeshTopology& BilateralFilter::topology() const { return *impl_->topology; }
std::size_t BilateralFilter::bytes() const { return impl_ ? impl_->ws.bytes() : 0; }

}  // namespace bmd
