// Stein's unbiased risk estimate (SURE) of a denoised mesh's error, without
// a clean reference: what `bmd denoise --auto` and the viewer's Suggest rank
// their candidates by.
//
// Model (as reference_free.h): the input is x0 = x* + e n0, the clean surface
// moved along the input's normals n0 by white Gaussian noise e of standard
// deviation sigma. A method f gives x = f(x0); it removed d = <x0 - x, n0> per
// vertex, and its error along the normal is r = e - d. Stein's lemma (Stein,
// Ann. Statist. 1981) turns the unknown cross term E<e, d> into sigma^2 times
// the divergence of d, so that
//   E |r|^2 / N = ( |d|^2 - 2 sigma^2 div d ) / N + sigma^2
// is known from x0 and x alone; `mse` is that, in model units squared. The
// divergence of a filter run for some steps has no closed form; it is taken by
// Monte-Carlo (Ramani, Blu & Unser, IEEE Trans. Image Process. 2008): the same
// steps are run from x0 + eps b n0 for a Gaussian probe b ~ N(0, I), and
//   div d ~ b . (d(x0 + eps b n0) - d(x0)) / eps,
// averaged over the probes. eps = 0.05 sigma keeps the probe well inside the
// noise, where the filter is close to linear.
//
// Why it beside reference_free.h: that estimate splits the removed part into
// white and smooth, which finds each method's best iteration well (its
// minimum sits at theta's within a step) but cannot rank methods that remove
// the noise equally well yet disturb the surface differently; SURE is an
// unbiased estimate of the mean squared error itself, so candidates of any
// method compare on one scale. It costs one run per probe.
//
// Assumptions and limits: Gaussian noise along the normals (impulsive noise is
// handled through its RMS, noise_level.h, and is off the model); position
// error, not normal error: two results with the same mean squared distance to
// the clean surface score the same even when one has rounder creases.
#pragma once

#include "../mesh.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace bmd {

struct SureEstimate {
  double mse = 0;  // model units squared; may come out below 0 (it is unbiased, not positive)
  double rms() const;  // sqrt(max(mse, 0)), model units
};

class SureEstimator {
 public:
  // sigma: model units, finite and > 0; probes >= 1. Throws InvalidArgument.
  SureEstimator(const Mesh& input, double sigma, int probes = 2, std::uint64_t seed = 1);
  int probes() const { return int(probe_.size()); }
  double sigma() const { return sigma_; }
  // Moves `input_copy` (a copy of the input) by probe k (0 <= k < probes()):
  // run the same steps on it.
  void perturb(Mesh& input_copy, int k) const;
  // `result`: the steps run from the input; `perturbed[k]`: the same steps
  // run from the input perturbed by probe k. Same connectivity as the input throughout;
  // throws InvalidArgument otherwise.
  SureEstimate evaluate(const Mesh& result, std::span<const Mesh* const> perturbed) const;

 private:
  std::vector<double> removed(const Mesh& m) const;  // d = <x0 - x, n0>, 0 where unused
  double sigma_ = 0, eps_ = 0;
  std::vector<Vec3> x0_, n0_;
  std::vector<char> used_;  // on a face, with a normal
  std::size_t count_ = 0;
  std::vector<std::vector<double>> probe_;  // b_k per vertex
};

}  // namespace bmd
