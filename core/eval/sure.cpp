// Monte-Carlo SURE (sure.h): the formula of the header, in vertex order.
#include "core/eval/sure.h"

#include "core/filter/bilateral.h"
#include "core/errors.h"
#include "core/random.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace bmd {

double SureEstimate::rms() const { return std::sqrt(std::max(mse, 0.0)); }

SureEstimator::SureEstimator(const Mesh& input, double sigma, int probes, std::uint64_t seed) {
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw InvalidArgument("SURE: the noise level must be a finite number > 0 (got " + std::to_string(sigma) + ")");
  if (probes < 1) throw InvalidArgument("SURE: probes must be >= 1 (got " + std::to_string(probes) + ")");
  sigma_ = sigma;
  eps_ = 0.05 * sigma;
  x0_ = positions(input);
  n0_ = filter_normals(input, 1, NormalWeighting::Area, 1);
  const std::size_t n = x0_.size();
  used_.assign(n, 0);
  for (auto v : input.vertices()) {
    const Vec3& nn = n0_[std::size_t(v.idx())];
    used_[std::size_t(v.idx())] = !input.is_isolated(v) && (nn[0] != 0 || nn[1] != 0 || nn[2] != 0);
  }
  count_ = std::size_t(std::count(used_.begin(), used_.end(), 1));
  detail::Rng rng{seed};
  probe_.assign(std::size_t(probes), std::vector<double>(n, 0.0));
  for (auto& b : probe_)
    for (std::size_t i = 0; i < n; ++i) {
      const double g = rng.gaussian();  // drawn for every vertex: the sequence does not hang on `used`
      if (used_[i]) b[i] = g;
    }
}

void SureEstimator::perturb(Mesh& m, int k) const {
  if (k < 0 || k >= probes()) throw InvalidArgument("SURE: no probe " + std::to_string(k));
  if (m.n_vertices() != x0_.size())
    throw InvalidArgument("SURE: the mesh to perturb has " + std::to_string(m.n_vertices()) + " vertices, the input " +
                          std::to_string(x0_.size()));
  const std::vector<double>& b = probe_[std::size_t(k)];
  for (std::size_t i = 0; i < x0_.size(); ++i)
    m.set_point(Mesh::VertexHandle(int(i)), x0_[i] + n0_[i] * (eps_ * b[i]));
}

std::vector<double> SureEstimator::removed(const Mesh& m) const {
  std::vector<double> d(x0_.size(), 0.0);
  for (std::size_t i = 0; i < x0_.size(); ++i)
    if (used_[i]) d[i] = OpenMesh::dot(x0_[i] - Vec3(m.point(Mesh::VertexHandle(int(i)))), n0_[i]);
  return d;
}

SureEstimate SureEstimator::evaluate(const Mesh& result, std::span<const Mesh* const> perturbed) const {
  const std::size_t n = x0_.size();
  if (int(perturbed.size()) != probes())
    throw InvalidArgument("SURE: " + std::to_string(probes()) + " perturbed results needed, got " +
                          std::to_string(perturbed.size()));
  auto check = [&](const Mesh& m) {
    if (m.n_vertices() != n)
      throw InvalidArgument("SURE needs the input's connectivity (" + std::to_string(n) + " vertices, got " +
                            std::to_string(m.n_vertices()) + ")");
  };
  check(result);
  SureEstimate out;
  if (count_ == 0) {
    out.mse = sigma_ * sigma_;
    return out;
  }
  const std::vector<double> d = removed(result);
  double dd = 0;
  for (std::size_t i = 0; i < n; ++i) dd += d[i] * d[i];
  // The divergence: d of a perturbed run is taken against the perturbed
  // input, i.e. removed() + eps b.
  double div = 0;
  for (int k = 0; k < probes(); ++k) {
    check(*perturbed[std::size_t(k)]);
    const std::vector<double> dp = removed(*perturbed[std::size_t(k)]);
    const std::vector<double>& b = probe_[std::size_t(k)];
    double s = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (used_[i]) s += b[i] * ((dp[i] - d[i]) / eps_ + b[i]);
    div += s;
  }
  div /= probes();
  const double c = double(count_), s2 = sigma_ * sigma_;
  out.mse = (dd - 2 * s2 * div) / c + s2;
  return out;
}

}  // namespace bmd
