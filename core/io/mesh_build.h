// Internal to core/io: the triangle soup every reader produces and every
// writer consumes, and its conversion to and from a half-edge Mesh.
#pragma once

#include "core/io/attributes.h"
#include "core/io/io.h"
#include "core/io/load_progress.h"
#include "core/mesh.h"

#include <array>
#include <cstddef>
#include <filesystem>
#include <vector>

namespace bmd::io {

// Positions in file order and triangles as indices into them, plus what
// else the file carries (the readers fill `attrs`; soup_of leaves it empty).
struct Soup {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  FileAttributes attrs;
};

// Appends polygon c[0..n) as a fan of triangles around c[0]. The file's
// faces are recorded in attrs.arity / corners from the first polygon on
// (the triangles before it are copied in then): a triangle mesh pays nothing.
inline void fan(Soup& s, const int* c, std::size_t n, LoadReport& rep) {
  auto& a = s.attrs;
  if (n > 3) {
    ++rep.polygons_triangulated;
    if (a.arity.empty() && !s.triangles.empty()) {
      a.arity.assign(s.triangles.size(), 3);
      a.corners.reserve(3 * s.triangles.size() + n);
      for (const auto& t : s.triangles) a.corners.insert(a.corners.end(), t.begin(), t.end());
    }
  }
  if (n > 3 || !a.arity.empty()) {
    a.arity.push_back(static_cast<std::uint32_t>(n));
    a.corners.insert(a.corners.end(), c, c + n);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) s.triangles.push_back({c[0], c[i], c[i + 1]});
}

// Welds vertices at exactly the same position (+0 and -0 alike) for the
// filter: every triangle corner is moved to the first vertex at its
// position, the others stay as unreferenced vertices so that indices keep
// their meaning, and s.attrs records the weld (weld_to, and the faces as
// stored in arity / corners). Only vertices on the boundary of the mesh as
// stored are welded (a soup's, a split seam's): vertices that coincide
// inside a connected surface stay apart. Nothing changes when no such
// position repeats.
// bmd's STL reader welds on its own; this is for the indexed formats.
// Returns the number of vertices welded to an earlier one, and notes it in `rep`.
std::size_t weld_exact(Soup& s, LoadReport& rep);

// Soup -> Mesh, dropping nothing: a face OpenMesh cannot add as it stands
// (non-manifold edge or vertex, repeated corner) is added on fresh copies of
// its corners, appended after the file's vertices; `rep` counts them, and
// `attrs` (when given) receives the soup's attrs with copy_of filled in.
// IoError (naming `path`) for a soup without vertices or too large for int
// indices. Reports progress 0.8..1. Consumes the soup: its positions become
// the mesh's.
Mesh build_mesh(const std::filesystem::path& path, Soup&& s, LoadReport& rep, Progress& progress,
                FileAttributes* attrs = nullptr);

// The two ways build_mesh builds: the direct one computes, in parallel, the
// connectivity that adding the faces one by one with add_face would leave
// (same vertex, edge, halfedge and face order, same links, same outgoing
// halfedges) and returns false, leaving `m` to be cleared, when add_face would
// refuse some face; the face-by-face one adds them in order, refused faces on
// copied corners. Both take the vertices in order, and no other check; both
// report progress in 0.8..1 (and throw Cancelled when told to stop). When the
// direct build succeeds the soup's positions have moved into the mesh
// (s.vertices is left empty); when it fails `s` is as it was.
bool build_connectivity_direct(Soup& s, Mesh& m, Progress& progress);
void build_face_by_face(const Soup& s, Mesh& m, LoadReport& rep, Progress& progress,
                        std::vector<int>* copy_of = nullptr);

// The direct build's verdict without the mesh, for those who need only the
// arrays (bmd tile, bmd merge): true when build_connectivity_direct would
// succeed, so build_mesh keeps exactly s's vertices and triangles in order
// (false may also mean "not sure": then build the mesh). It replays add_face
// per vertex over ranges of vertices in turn, holding the corner lists of
// at most `corners_per_part` corners (12 bytes each; the default is 96 MB)
// at once, never the whole mesh's corner lists or the mesh. With `first_use` (and
// true): per slot 3f+i, whether the halfedge tri[f][i] -> tri[f][i+1]
// creates its edge. The mesh's edges are the slots so marked, in slot
// order, each with that halfedge as halfedge 0.
bool builds_directly(const Soup& s, std::vector<char>* first_use = nullptr, int corners_per_part = 1 << 23);

// build_mesh's refusals (no vertices, too large for int indices), alone.
void check_buildable(const std::filesystem::path& path, const Soup& s);

// Mesh -> Soup for writing: non-deleted vertices in index order and the
// triangles over them. Throws IoError (naming `path`) for a non-finite
// coordinate or a face that is not a triangle, before anything is written.
Soup soup_of(const Mesh& m, const std::filesystem::path& path);

}  // namespace bmd::io
