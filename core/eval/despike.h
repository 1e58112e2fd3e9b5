// Impulses set back onto the surface: the comparison copy of the
// heavy-tailed ranking (recorrupted.h) needs the input without its impulses.
//
// Model: the input is a smooth surface plus a Gaussian bulk of level sigma
// along the normals plus sparse impulses (a few vertices moved far, the
// outliers of a scan). Each vertex is judged against the quadric height field
// fitted to its 2-ring, the vertex itself left out: the 30 % of the ring that
// fits worst is set aside once (a least-squares fit is pulled by every
// impulse in the ring), then the residuals beyond the bar, `clip` times
// max(sigma, the fit's robust spread 1.4826 MAD) and never below 1 % of the
// mean edge (an offset that tilts a face by under 0.6 degrees), are set
// aside and the quadric refitted until none changes side (at most ten
// refits). A vertex further from the fit than the bar is an impulse and
// moves onto the fit along its plane's normal; every other vertex stays where
// it is. At clip = 4 a Gaussian bulk alone leaves about 6e-5 of its vertices
// beyond 4 sigma (a little more here, since the vertex is not in its own
// fit); noise_level.h clips its impulses at the same 4. A 2-ring of fewer
// than 13 vertices (at a boundary, at a coarse corner) keeps under 10 after
// the first trim and is not judged.
// Where the ring crosses a sharp feature the quadric fits badly: the spread
// and so the bar grow, or more than 30 % of the ring is set aside after the
// last fit, and the vertex stays. A vertex moves only when the move makes
// its faces agree better with their neighbours across the link (the edges
// opposite it): an impulse tilts them against those, while at a cube's
// corner, which the quadric cannot follow either, they already lie in the
// same planes.
//
// Units: sigma in model units (>= 0; 0 for a bulk of none, a CAD part with
// outliers only). Each vertex reads only the input: the result does not
// depend on the number of threads.
#pragma once

#include "../mesh.h"

#include <cstddef>
#include <vector>

namespace bmd {

struct DespikeParams {
  double sigma = 0;  // model units: the Gaussian bulk's level (noise_level.h's sigma)
  double clip = 4;   // the bar in units of max(sigma, the ring fit's robust spread); > 0
  int threads = 0;   // 0: all cores
};

struct DespikeResult {
  std::vector<Vec3> positions;  // per mesh vertex: the input with its impulses moved onto the fit
  std::size_t moved = 0;        // vertices taken as impulses
};

// Throws InvalidArgument for a sigma < 0 or not finite, or a clip <= 0.
DespikeResult despike(const Mesh& mesh, const DespikeParams& params = {});

}  // namespace bmd
