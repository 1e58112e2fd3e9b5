// An estimate of a denoised mesh's error without a clean reference: what
// the Judge tab, `--report`'s column `estimate`, the stop rules and
// `bmd denoise --auto` minimise when there is no clean twin.
//
// Model. The input is x0 = x* + e n: the clean surface x* moved along its
// normals n by independent noise e of one standard deviation sigma (the
// noise level, noise_level.h). A result x removes d_i = <x0_i - x_i, n0_i>
// at vertex i (n0: the input's area-weighted normal). A perfect result
// removes exactly the noise: d = e, white (independent between vertices)
// with RMS sigma. Two things go wrong, and the estimate adds them up:
//   - noise left in: the white part of d falls short of sigma;
//   - surface taken away: d gains a part that is smooth over the surface
//     (features and detail eroded, shrinking), which white noise never has.
// The smooth part is told from the white part by the 1-ring average
// a_i = mean_{j in N(i)} d_j: for white d, E[a_i^2] = E[d^2] / deg(i); for
// d smooth over the ring, a_i = d_i. So, over vertices on a face,
//   S = (mean a^2 - mean d^2/deg) / (1 - mean 1/deg)   clamped to [0, mean d^2]
//   W = mean d^2 - S                                   (the white part removed)
//   error^2 = max(sigma^2 - W, 0) + S
// and `estimate` = sqrt(error^2), model units: an estimate of the RMS
// distance along the normal between the result and the clean surface. It
// falls while steps remove noise and rises once they remove surface; its
// minimum is the iteration to keep. It is the discrepancy principle
// (Morozov 1966: stop when the removed residual reaches the noise level)
// with the residual split by whiteness, the hint that removed noise is
// uncorrelated between neighbours while removed features are not.
//
// Assumptions and limits: the noise is white and of one level (impulsive
// noise is white too, with heavy tails: its RMS still counts); tangential
// motion is not seen (d is along the input's normals), which suits methods
// that move vertices along normals and undercounts those that also slide
// them; sigma comes from the mesh (noise_level.h) or the paper's pick, and a
// wrong sigma shifts the minimum (too high: later, too low: earlier).
#pragma once

#include "../mesh.h"
#include "../topology.h"

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace bmd {

struct ReferenceFreeEstimate {
  double estimate = 0;     // model units: the estimated RMS error along the normal
  double removed_rms = 0;  // sqrt(mean d^2), model units
  double smooth_rms = 0;   // sqrt(S): the removed part that is smooth over the surface
  double white_rms = 0;    // sqrt(W)
};

// Made once per input mesh (its normals and 1-ring are kept); evaluates any
// result of the same connectivity. Throws InvalidArgument for sigma <= 0 or
// not finite, and from evaluate() for a mesh of another vertex count.
class ReferenceFreeEstimator {
 public:
  ReferenceFreeEstimator(const Mesh& input, double sigma);
  // The same estimate, bit for bit, reading the input's positions from
  // `input` and its 1-ring from `topology` (built for `input`, in any vertex
  // order; both kept, never written): what a caller that holds both anyway
  // (the viewer) saves, 48 of the 77 bytes per vertex. Throws
  // InvalidArgument, as check_connectivity does, when `topology` was built
  // for another mesh.
  ReferenceFreeEstimator(std::shared_ptr<const Mesh> input, std::shared_ptr<const MeshTopology> topology,
                         double sigma);
  ~ReferenceFreeEstimator();
  ReferenceFreeEstimator(ReferenceFreeEstimator&&) noexcept;
  ReferenceFreeEstimator& operator=(ReferenceFreeEstimator&&) noexcept;
  double sigma() const;
  std::size_t vertices() const;  // of the input: evaluate() takes meshes of this count
  ReferenceFreeEstimate evaluate(const Mesh& current) const;
  // The same over the vertices with only[i] != 0 (a region): what was
  // removed is still compared with every neighbour's, inside or not. An
  // empty `only` is every vertex; a mask of another size is InvalidArgument.
  ReferenceFreeEstimate evaluate(const Mesh& current, std::span<const char> only) const;
  // What it keeps, bytes: about 77 per vertex (the input's positions and
  // normals, its 1-ring), 29 with a shared mesh and topology (the normals,
  // a slot per vertex, a flag).
  std::size_t bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bmd
