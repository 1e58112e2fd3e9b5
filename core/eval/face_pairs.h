// The self-intersection count's decision for one candidate pair of faces
// (internal): exposed so that the tests can compare it with CGAL's exact
// tests on generated pairs.
#pragma once

#include "core/mesh.h"

#include <array>

namespace bmd::detail {

// fi, gi: the two faces' vertex indices (a shared corner is an equal index,
// at an equal position); f, g: their corners' positions. Neither face may be
// degenerate (collinear corners), as in the count.

// The count's first, cheap test: true when g touches f's plane only in the
// corners the two share, so that the pair certainly does not cross.
bool face_pair_beside(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g);

// Whether the pair crosses, decided as the count decides it.
bool face_pair_crosses(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g);

}  // namespace bmd::detail
