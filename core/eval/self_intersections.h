// Pairs of triangles of one mesh that cross each other: the filter's failure
// mode (the paper's section 5: both sides of a sharp edge move inwards until
// the surface passes through itself). Candidates come from Embree's collision
// query (rtcCollide) over clusters of faces, then face boxes; each candidate
// pair is decided exactly (double-precision filters, CGAL's predicates).
#pragma once

#include "../mesh.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace bmd {

// What a count did, besides the number of pairs.
struct SelfIntersectionCount {
  std::size_t pairs = 0;            // crossing pairs: all of them when complete, else a lower bound
  // Faces over the same three points as an earlier face: looked for (in the
  // current positions) only when the tests would exceed the budget, else 0.
  std::size_t duplicate_faces = 0;
  // False when the exact tests stopped at their budget (kTestsPerFace tests
  // per face, plus 2^22): then `pairs` counts only the work items before
  // the budget ran out, in a fixed order, so it is the same for any thread
  // count. A mesh folded into itself everywhere (a triangle fan of 20,000
  // thin faces, all over each other) would otherwise take minutes.
  bool complete = true;
  bool listed_all = true;  // the pairs list holds every pair (see count_self_intersections)
  static constexpr std::size_t kTestsPerFace = 64;
};

// Counts pairs of faces (f, g), f < g, whose triangles intersect. Pairs that
// share vertices count only where they meet beyond what they share: two faces
// sharing an edge only when they fold onto each other (coplanar, on the same
// side of the edge); two faces sharing a vertex only when the edge opposite the
// vertex in one meets the other; two faces over the same three points (a
// duplicate, whatever its vertex indices) always. "Share" means the same
// vertex index; faces of zero area (collinear corners) are skipped. A set of
// m duplicates counts its m(m-1)/2 pairs without testing them (the copies of
// one triangle repeated 20,000 times cost no more than the faces), and each
// copy is tested against the other faces as any face is. If `pairs` is given
// it receives the pairs sorted by (f, g); beyond 2^24 pairs, the pairs within
// sets of duplicates are listed only as each copy beside the first of its set
// (every crossing face still appears) and `listed_all` is false. The result
// is the same for any thread count.
std::size_t count_self_intersections(const Mesh& mesh, std::vector<std::pair<int, int>>* pairs = nullptr,
                                     int threads = 0, SelfIntersectionCount* detail = nullptr);

// The same, kept across the steps of a run: the face layout (clusters along
// a Morton curve) is made once per connectivity and reused while the faces
// stay the same, which spares about a third of each count.
class SelfIntersectionFinder {
 public:
  // Up to `stored_geometry_faces` faces the finder makes each face's triangle
  // and plane once per count and keeps them (104 bytes per face); above, each
  // work item makes those it tests, which saves the memory on big meshes and
  // costs about 7 % per count at 1.1M faces. The count is the same either way.
  static constexpr std::size_t kStoredGeometryFaces = std::size_t{1} << 21;
  explicit SelfIntersectionFinder(std::size_t stored_geometry_faces = kStoredGeometryFaces);
  ~SelfIntersectionFinder();
  SelfIntersectionFinder(SelfIntersectionFinder&&) noexcept;
  SelfIntersectionFinder& operator=(SelfIntersectionFinder&&) noexcept;

  // As count_self_intersections.
  std::size_t count(const Mesh& mesh, std::vector<std::pair<int, int>>* pairs = nullptr, int threads = 0,
                    SelfIntersectionCount* detail = nullptr);
  // Frees what a count makes afresh from the positions (the Morton-ordered
  // points, boxes and stored geometry: about 290 bytes per vertex at two
  // faces per vertex) and keeps the face layout (about 36). The next count
  // makes them again, which costs it the fresh pages (up to a third of its
  // time): for a finder that waits between counts, as the viewer's does.
  void release_scratch();
  // What the finder holds now, bytes.
  std::size_t bytes() const;

 private:
  struct Layout;
  std::unique_ptr<Layout> layout_;
  std::size_t stored_geometry_faces_;
};

// 1 for every face that is in one of `pairs`, else 0 (an overlay's flags).
std::vector<std::uint8_t> intersecting_face_flags(std::size_t faces, const std::vector<std::pair<int, int>>& pairs);

}  // namespace bmd
