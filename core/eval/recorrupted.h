// The recorrupted-to-recorrupted score of a method's face normals, without a
// clean reference: what `bmd denoise --auto` and the viewer's Suggest rank
// their candidates by (auto_choose.h).
//
// Model: the input is x0 = x* + e n0, the clean surface moved along the
// input's normals n0 by white Gaussian noise e of standard deviation sigma.
// With z ~ N(0, I) drawn once,
//   y1 = x0 + alpha sigma z n0,   y2 = x0 - (sigma / alpha) z n0
// carry the noise e1 = e + alpha sigma z and e2 = e - sigma z / alpha, whose
// covariance is sigma^2 - sigma^2 = 0: for Gaussian e they are independent
// (Pang, Zheng, Quan and Ji, "Recorrupted-to-Recorrupted: Unsupervised Deep
// Learning for Image Denoising", CVPR 2021, who apply it to pixels). A method
// run on y1 and compared with y2 is then compared with a noisy copy whose
// noise it never saw. y2's noise is large (sqrt(1 + 1/alpha^2) = 2.2 times the
// input's at alpha = 0.5), and a unit normal is not linear in it: n(y2) is the
// clean normal shrunk by averaging and, where the vertex normals splay, tilted
// by a bias of second order in that noise, which the systematic error of a
// smoothing method follows (on the spot model at 0.3 mean edges it ranked a
// guided filter, theta 10.27 degrees, above the three Laplacian steps it now
// chooses, 7.70; docs/choosing-without-reference.md). So the target is y2's
// face normal to first order in its added noise:
//   t = n(b) + (I - n n^T) dN / |N(b)|,
// b = y2's base (x0, or the repaired x0 with impulses, below) and dN the
// linear part of the change in its edges' cross product N (on a sliver that
// part is unbounded: its length is capped at 10, which keeps its mean 0).
// E_z t = n(b), with no shrinking and no tilt from the added noise; what
// remains is the input's own noise in n(b), first order e - sigma z / alpha
// as in y2. Per face, with n1 = n(f(y1)) independent of it (to first order:
// t's coefficients depend on b, which carries e),
//   E |n1 - t|^2 = kappa0 E |n1 - n*|^2 + (the same for every method),
// kappa0 = E n(x0).n* near 1: an increasing affine function of the method's
// face-normal error at the noise level sigma sqrt(1 + alpha^2), with a slope
// and an offset that are the same for every method. So the score ranks
// methods by the error theta measures (face normals), and an error in sigma
// moves every candidate's score alike instead of through a term that differs
// between them (as SURE's -2 sigma^2 div does).
//
// Heavy-tailed noise (NoiseModel::WithImpulses): a Gaussian bulk of level
// sigma plus sparse impulses. An impulse would sit in both copies, which are
// then no longer independent, and a candidate that kept it would match y2
// there. So y2 is built from the input with its impulses set back onto the
// surface (despike.h): y2 = despike(x0) - (sigma / alpha) z n0, while y1 =
// x0 + alpha sigma z n0 keeps them, so a candidate is scored on removing
// them. sigma is then the bulk's level (noise_level.h's sigma, not the RMS),
// and may be 0 (a CAD part with outliers only: y2 is the repaired input).
//
// Noise in every direction (`tangential` > 0): a scanner's noise lies along
// its rays, and a vertex moved within its tangent plane still turns its
// faces' normals. Jitter along the surface in x0 that the added noise does
// not model sits in both copies, as an impulse would, and rewards the
// candidates that keep it (on `bmd noise --direction random`, one or two
// steps of a normal filter ranked above Taubin's twelve that halve theta).
// So z is then drawn along the normal and along a frame of the tangent plane,
// at sigma and at `tangential`, and the target's first order takes in all
// three (it is linear in any displacement of the corners); with both levels
// the same, y1 and y2 carry independent isotropic Gaussian noise.
//
// Assumptions and limits: noise along the normals, or in every direction when
// `tangential` is given (tangential_noise.h measures it); the repair's own error at
// the impulses is in y2 for every candidate alike. The method is measured at a
// noise level sqrt(1 + alpha^2) times the input's (1.12 times at alpha = 0.5),
// and on one draw of z (a mesh of thousands of faces averages it well).
#pragma once

#include "../mesh.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace bmd {

enum class NoiseModel { Gaussian, WithImpulses };

class RecorruptedPair {
 public:
  // sigma: model units, finite and > 0 (>= 0 WithImpulses: the bulk's level);
  // alpha: finite and > 0; tangential: the added noise per tangential axis,
  // model units, finite and >= 0 (0: along the normals only, the same draws
  // as before it existed). Throws InvalidArgument.
  RecorruptedPair(const Mesh& input, double sigma, double alpha = 0.5, std::uint64_t seed = 1,
                  NoiseModel model = NoiseModel::Gaussian, double tangential = 0);
  double sigma() const { return sigma_; }
  double alpha() const { return alpha_; }
  // The vertices taken as impulses and repaired in y2 (0 for Gaussian noise).
  std::size_t impulses() const { return impulses_; }
  // Moves `input_copy` (a copy of the input) to y1: run the steps on it.
  void corrupt(Mesh& input_copy) const;
  // The mean squared difference between the unit face normals of `result`
  // (the steps run on y1) and the targets t, >= 0 (dimensionless; faces of no
  // area in y2's base are left out, a face of no area in the result counts as
  // a right angle to t, 1 + |t|^2).
  // `faces`: per face, which to count (empty: all; a search sample's cores).
  // Throws InvalidArgument for another connectivity or a mask of another size.
  double score(const Mesh& result, std::span<const char> faces = {}) const;

 private:
  double sigma_ = 0, alpha_ = 0;
  std::size_t impulses_ = 0;
  std::vector<Vec3> y1_;      // the positions corrupt() sets
  std::vector<Vec3> target_;  // y2's face normals to first order (zero: no area)
};

}  // namespace bmd
