// The reference-free error estimate (reference_free.h): the formula of the
// header, over the input's normals and 1-ring.
#include "core/eval/reference_free.h"

#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/smoothing/common.h"

#include <algorithm>
#include <cmath>

namespace bmd {

namespace {

// Before any work: a bad noise level wastes none.
double checked_sigma(double sigma) {
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw InvalidArgument("the noise level must be a finite number > 0 (got " + std::to_string(sigma) + ")");
  return sigma;
}

}  // namespace

struct ReferenceFreeEstimator::Impl {
  double sigma = 0;
  std::vector<Vec3> x0_own;               // the input's positions, unless `input` holds them
  std::shared_ptr<const Mesh> input;
  std::vector<Vec3> n0;                   // by mesh vertex
  std::shared_ptr<const MeshTopology> topo;  // only the 1-ring (vv_off, vv) is read
  std::vector<int> slot_of;               // mesh vertex -> slot of `topo`; empty: the identity
  std::vector<char> used;                 // by mesh vertex: on a face, with a normal and neighbours

  const Vec3* x0() const { return input ? input->points() : x0_own.data(); }
  int slot(std::size_t i) const { return slot_of.empty() ? int(i) : slot_of[i]; }
  int vertex(int s) const { return topo->order.empty() ? s : topo->order[std::size_t(s)]; }

  // The normals and flags, once positions and the 1-ring are in place.
  void init(const Mesh& mesh) {
    n0 = filter_normals(mesh, 1, NormalWeighting::Area, 1);
    const std::size_t n = mesh.n_vertices();
    used.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto s = std::size_t(slot(i));
      const Vec3& nn = n0[i];
      used[i] = topo->vv_off[s + 1] > topo->vv_off[s] && (nn[0] != 0 || nn[1] != 0 || nn[2] != 0);
    }
  }
};

ReferenceFreeEstimator::ReferenceFreeEstimator(const Mesh& input, double sigma) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.sigma = checked_sigma(sigma);
  m.x0_own = positions(input);
  // Only the 1-ring is read: the rest of the topology goes now.
  MeshTopology t = detail::build_adjacency(input);
  std::vector<std::array<int, 3>>().swap(t.faces);
  std::vector<int>().swap(t.order);  // the identity in mesh order
  std::vector<int>().swap(t.vf_off);
  std::vector<int>().swap(t.vf);
  std::vector<char>().swap(t.boundary);
  std::vector<char>().swap(t.isolated);
  m.topo = std::make_shared<const MeshTopology>(std::move(t));
  m.init(input);
}

ReferenceFreeEstimator::ReferenceFreeEstimator(std::shared_ptr<const Mesh> input,
                                               std::shared_ptr<const MeshTopology> topology, double sigma)
    : impl_(std::make_unique<Impl>()) {
  if (!input || !topology) throw InvalidArgument("the reference-free estimate needs the input mesh and its topology");
  Impl& m = *impl_;
  m.sigma = checked_sigma(sigma);
  check_connectivity(*input, *topology, "the reference-free estimate's topology");
  m.input = std::move(input);
  m.topo = std::move(topology);
  const std::vector<int>& order = m.topo->order;
  if (!order.empty()) {
    m.slot_of.assign(order.size(), 0);
    for (std::size_t s = 0; s < order.size(); ++s) m.slot_of[std::size_t(order[s])] = int(s);
  }
  m.init(*m.input);
}

ReferenceFreeEstimator::~ReferenceFreeEstimator() = default;
ReferenceFreeEstimator::ReferenceFreeEstimator(ReferenceFreeEstimator&&) noexcept = default;
ReferenceFreeEstimator& ReferenceFreeEstimator::operator=(ReferenceFreeEstimator&&) noexcept = default;

double ReferenceFreeEstimator::sigma() const { return impl_->sigma; }

std::size_t ReferenceFreeEstimator::vertices() const { return impl_->used.size(); }

ReferenceFreeEstimate ReferenceFreeEstimator::evaluate(const Mesh& current) const { return evaluate(current, {}); }

ReferenceFreeEstimate ReferenceFreeEstimator::evaluate(const Mesh& current, std::span<const char> only) const {
  const Impl& m = *impl_;
  const std::size_t n = m.used.size();
  if (!only.empty() && only.size() != n)
    throw InvalidArgument("the reference-free estimate's region has " + std::to_string(only.size()) +
                          " vertices, the mesh " + std::to_string(n));
  if (current.n_vertices() != n)
    throw InvalidArgument("the reference-free estimate needs the input's connectivity (" + std::to_string(n) +
                          " vertices, got " + std::to_string(current.n_vertices()) + ")");
  const Vec3* x0 = m.x0();
  std::vector<double> d(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.used[i]) continue;
    const auto p = current.point(Mesh::VertexHandle(int(i)));
    const Vec3& a = x0[i];
    const Vec3& nn = m.n0[i];
    d[i] = (a[0] - p[0]) * nn[0] + (a[1] - p[1]) * nn[1] + (a[2] - p[2]) * nn[2];
  }
  // Serial sums in mesh vertex order, each ring in circulation order (any
  // topology's slot order keeps it): the same bits for any thread count.
  const std::vector<int>& vv_off = m.topo->vv_off;
  const std::vector<int>& vv = m.topo->vv;
  double dd = 0, aa = 0, dd_deg = 0, inv_deg = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.used[i] || (!only.empty() && !only[i])) continue;
    double s = 0;
    int deg = 0;
    const auto si = std::size_t(m.slot(i));
    for (int k = vv_off[si]; k < vv_off[si + 1]; ++k) {
      const auto j = std::size_t(m.vertex(vv[std::size_t(k)]));
      if (m.used[j]) {
        s += d[j];
        ++deg;
      }
    }
    if (deg == 0) continue;
    const double avg = s / deg;
    dd += d[i] * d[i];
    aa += avg * avg;
    dd_deg += d[i] * d[i] / deg;
    inv_deg += 1.0 / deg;
    ++count;
  }
  ReferenceFreeEstimate out;
  if (count == 0) {
    out.estimate = m.sigma;
    return out;
  }
  const double c = double(count);
  const double r2 = dd / c;
  const double denom = 1 - inv_deg / c;
  const double smooth = denom > 0 ? std::clamp((aa / c - dd_deg / c) / denom, 0.0, r2) : 0.0;
  const double white = r2 - smooth;
  out.removed_rms = std::sqrt(r2);
  out.smooth_rms = std::sqrt(smooth);
  out.white_rms = std::sqrt(white);
  out.estimate = std::sqrt(std::max(m.sigma * m.sigma - white, 0.0) + smooth);
  return out;
}

std::size_t ReferenceFreeEstimator::bytes() const {
  const Impl& m = *impl_;
  auto vec = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = vec(m.x0_own) + vec(m.n0) + vec(m.slot_of) + vec(m.used);
  if (!m.input) b += vec(m.topo->vv_off) + vec(m.topo->vv);  // its own; a shared one is its owner's
  return b;
}

}  // namespace bmd
