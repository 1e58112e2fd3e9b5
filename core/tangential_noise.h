// How far the vertices are jittered within the surface: the noise that
// noise_level.h cannot see. A fit of heights follows a vertex moved along
// its tangent plane (it stays on the surface), yet that vertex still turns
// the normals of its faces, and a scanner's noise lies along its rays, not
// along the surface's normals. The recorrupted score (recorrupted.h) has to
// know which: where the jitter is in every direction and its added noise is
// along the normals only, the jitter sits in both of its copies and the
// score favours the candidates that keep it (measured on
// `bmd noise --direction random`: docs/choosing-without-reference.md).
//
// Model. With u(v) the tangential part of the umbrella (the mean of v's
// neighbours minus v, projected onto v's tangent plane), white jitter of
// standard deviation tau per tangential axis makes the umbrella of u
// (projected again) a white field's double umbrella: its squared length has
// a median of tau^2 times c, where c is that median for a white tangential
// field of unit variance on the same connectivity (drawn with a fixed seed,
// so c holds the mesh's valences): tau = sqrt(median |U(u)|^2 / c). Where a
// mesh's own sampling changes slowly from vertex to vertex (a grading of
// sizes), the second umbrella removes part of it: homer's clean reading falls
// from 0.065 mean edges with one umbrella to 0.021 with two.
// Medians over the interior vertices (a boundary vertex's umbrella points
// inward whatever the noise), so a few slivers do not count; that inward
// umbrella still reaches its interior neighbours' second umbrella, so a mesh
// cut into patches (the search sample) reads slightly high next to the cuts.
//
// Limits: a mesh whose own sampling is irregular from one vertex to the next
// reads as jittered. The benchmark's clean meshes read 0.02 (homer) to 0.05
// mean edges (spot, Fandisk), and 0.12 (the cow) and 0.14 (the rocker arm);
// noise along the normals adds to it where the normals turn (creases) and
// where they are noisy (about 0.2 times the normal level at 0.3 mean edges).
// Random-direction noise, of one level per axis, reads 0.81 to 1.4 times the
// normal level where the mesh's own reading is small beside it (more on the
// rocker arm).
#pragma once

#include "mesh.h"

namespace bmd {

// tau, model units per tangential axis (>= 0); 0 for a mesh without an
// interior vertex. The same for any thread count (it runs on one).
double tangential_noise_level(const Mesh& mesh);

}  // namespace bmd
