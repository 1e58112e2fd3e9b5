// Filtering a region: which vertices a step may move, with a soft border.
//
// A region is named by vertex indices (for the mesh they were picked on:
// its vertex count and positions hash are recorded with them), spheres and
// boxes (model units); its vertices are those listed or inside any shape.
// region_weights turns the selection into per-vertex weights: 1 inside, 0
// beyond a border band of `border_edges` mean edges (geodesic, along edges),
// a smooth ramp in between; `protect` inverts them. apply_region then keeps
// the step's move in proportion: a weight of 0 leaves a vertex bit-identical
// to where it was before the step, whatever the method.
//
// Far inside, a region's steps are the whole mesh's: a vertex whose every
// vertex within a method's reach has weight 1 gets the whole-mesh run's
// position, bit for bit. The reach of one step, in vertex rings (held by
// test_region.cpp): Laplacian 1, Taubin 2, the bilateral filter the rings
// within rho (3 at rho = 2 mean edges), Jones et al. 6 at sigma_f = 1 mean
// edge, the normal filters one ring per normal and per vertex iteration
// (guided filtering 3 per normal iteration); implicit fairing and L0 solve
// over the whole mesh, so their reach is the mesh.
#pragma once

#include "../mesh.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bmd {

struct RegionSpec {
  std::vector<int> vertices;                   // 0-based indices
  std::vector<std::array<double, 4>> spheres;  // x y z radius
  std::vector<std::array<double, 6>> boxes;    // min xyz, max xyz
  // The mesh the vertices are of (its vertex count and positions_hash);
  // set when vertices are listed, checked by select_region.
  std::optional<std::size_t> mesh_vertices;
  std::optional<std::uint64_t> mesh_hash;
  bool empty() const { return vertices.empty() && spheres.empty() && boxes.empty(); }
};

// The sidecar file: "bmd-region 1", then lines "mesh N HASH", "vertices I J ...",
// "sphere X Y Z R", "box X0 Y0 Z0 X1 Y1 Z1"; `#` starts a comment. Throws
// IoError naming the file and line.
RegionSpec read_region(const std::filesystem::path& path);
void write_region(const std::filesystem::path& path, const RegionSpec& region, bool overwrite = false);

// The selected vertices (1 = in the region). Throws InvalidArgument naming
// `name` for a vertex beyond the mesh, a region of another mesh, or a region
// that selects nothing.
std::vector<char> select_region(const Mesh& mesh, const RegionSpec& region, const std::string& name);

struct RegionParams {
  double border_edges = 2.0;  // width of the soft border, mean edges (0: a hard edge)
  bool protect = false;       // filter everything but the region
};

// Per vertex in 0..1 (see the header comment). The ramp is the smoothstep
// 1 - 3t^2 + 2t^3 of t = d / border, d the shortest edge-path distance to
// the selection, so weights and their slope are continuous at both ends.
std::vector<float> region_weights(const Mesh& mesh, const std::vector<char>& selected, const RegionParams& params = {});

// After a step: each vertex at before + w (now - before); w = 0 puts back
// `before` exactly, w = 1 keeps the step's position exactly. Returns the
// step as it stands then (the step's own stats count the whole mesh):
// vertices with a weight above 0, and how far they moved (model units).
struct RegionMoves {
  std::size_t moved = 0;
  double max_displacement = 0, mean_displacement = 0;
  // The same fields of a step's stats struct, restated for the region.
  template <class Stats>
  void restate(Stats& s) const {
    s.vertices_moved = moved;
    s.max_displacement = max_displacement;
    s.mean_displacement = mean_displacement;
  }
};
RegionMoves apply_region(Mesh& mesh, const std::vector<Vec3>& before, const std::vector<float>& weights);

// Vertices with weight 0 (untouched), 1 (fully filtered) and in between.
struct RegionCounts {
  std::size_t outside = 0, inside = 0, border = 0;
};
RegionCounts count_region(const std::vector<float>& weights);

}  // namespace bmd
