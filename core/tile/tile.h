// Meshes larger than one machine: the bilateral filter run tile by tile.
//
// cut_tiles splits a mesh into N spatial tiles (recursive median bisection of
// the vertices), each written with the halo its options need, plus a manifest;
// run_tile runs the filter on one tile in a process of its own (memory bounded
// by the tile); merge_tiles keeps every tile's core vertices and rebuilds the
// whole mesh. Any batch engine runs the tiles: nothing here schedules them.
// The cut and merge_tiles_to_file work on flat arrays, never on the whole
// half-edge mesh, so they need a fraction of the whole-mesh filter's memory.
//
// Exactness. One step at a vertex v reads the positions its connected
// neighbourhood search touches (the vertices within rho reached over edges,
// and their 1-rings: within rho + one edge of v) and the faces of its
// normal's k-ring (within k edges). So k steps of a region depend only on
// positions within about k (rho + rings * longest edge) of it, measured at
// the positions of each step. Vertices move between steps, so that width is
// what a halo can never be smaller than (merge refuses it), and the default
// adds 2 sigma_s of motion per step. The tile process then proves its own
// result: before each step it marks every vertex whose search and normal
// touched only vertices still exact and complete (all their faces in the
// tile); a core vertex still marked after k steps is bit-identical to the
// whole-mesh run. A tile whose core is not proven is refused by merge.
//
// Lengths are model units. Volume preservation (one whole-mesh reduction per
// step), adaptive parameters (a radius per vertex and step) and the ball
// neighbourhood (it reads surfaces not connected to the tile's, which the
// proof does not follow) are refused.
#pragma once

#include "../filter/bilateral.h"
#include "../io/io.h"
#include "../mesh.h"
#include "../progress.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bmd {

// What every tile of a run applies.
struct TiledDenoise {
  BilateralParams params;    // resolved (resolve_params): model units, no zeros
  int iterations = 3;        // >= 1
  std::string options_text;  // the user's options, recorded in the manifest
  // A region (region.h): every step kept to these weights, one per vertex of
  // the whole mesh, computed there once (the border is geodesic over the
  // whole mesh) and cut with the tiles, so a tiled run equals bmd denoise
  // --region bit for bit. Empty: the whole mesh. Given to cut_tiles only;
  // the manifest keeps region_hash, the tiles' ids files the weights.
  std::vector<float> weights;
  std::uint64_t region_hash = 0;  // of the weights' bytes; 0 without a region
};

// Throws InvalidArgument with the reason when `params` cannot run tiled.
void check_tileable(const BilateralParams& params);

// Longest edge of the mesh, model units (0 without edges).
double longest_edge_length(const Mesh& mesh);

// The reach of `iterations` steps at fixed positions:
// iterations * (rho + normal_rings * longest_edge). A smaller halo is refused.
double tile_reach(const BilateralParams& resolved, int iterations, double longest_edge);
// The default halo: the reach plus 2 sigma_s of motion per step.
double default_tile_halo(const BilateralParams& resolved, int iterations, double longest_edge);

// What a cut reads: the mesh as flat arrays (about 48 bytes per vertex on a
// closed mesh; loading the Mesh peaks near 340), with the numbers the options
// and the halo are resolved with, each equal to the bit to what the Mesh
// function gives on the loaded mesh.
struct TileSource {
  std::vector<Vec3> positions;                // the Mesh's points, in index order
  std::vector<std::array<int, 3>> triangles;  // its faces' corners (face-vertex order), in face order
  double mean_edge = 0;                       // mean_edge_length
  double longest_edge = 0;                    // longest_edge_length
  std::uint64_t positions_hash = 0;           // positions_hash
};

// The Mesh's arrays and numbers (a copy: for a mesh already in memory).
TileSource tile_source(const Mesh& mesh);

// Reads the file without building the Mesh (IoError as load_mesh). Empty
// when the Mesh that load_mesh builds would not be the file's arrays (the
// loader would put some face on copied corners: non-manifold, repeated
// corners): load the Mesh then and use tile_source(mesh).
std::optional<TileSource> read_tile_source(const std::filesystem::path& path, const ProgressFn& progress = {});

struct TileCutReport {
  double halo = 0, reach = 0, longest_edge = 0;
  std::vector<std::size_t> core, vertices;  // per tile: core vertices, all vertices (core + halo)
};

// Writes into `dir` (created if needed; an existing manifest is replaced only
// with `overwrite`): manifest.json, faces.bin (the whole mesh's faces, for the
// merge) and per tile tile-NNN.ply (binary, exact doubles) with tile-NNN.ids
// (global index and face count of each tile vertex). `halo` 0 means
// default_tile_halo; a halo below tile_reach is InvalidArgument. The manifest
// is written last, so a failed cut leaves no manifest. `source` names the
// mesh's file (recorded with its size and positions hash).
TileCutReport cut_tiles(const TileSource& mesh, const std::filesystem::path& source, int tiles,
                        const TiledDenoise& job, double halo, const std::filesystem::path& dir, bool overwrite = false,
                        const ProgressFn& progress = {});
// The same from a Mesh in memory: cut_tiles(tile_source(mesh), ...).
TileCutReport cut_tiles(const Mesh& mesh, const std::filesystem::path& source, int tiles, const TiledDenoise& job,
                        double halo, const std::filesystem::path& dir, bool overwrite = false,
                        const ProgressFn& progress = {});

struct TileRunReport {
  int index = 0;
  std::size_t core = 0, proven = 0, vertices = 0;
  double max_displacement = 0;  // model units, over the tile's steps
};

// Runs tile `index` of the cut in `dir`: writes tile-NNN.result.bin (its core
// vertices' positions) and tile-NNN.result.json (the proof's counts), the
// JSON last. Throws InvalidMesh (after writing both) when a core vertex is not
// proven exact; IoError for a missing or foreign tile file. `threads` 0 means
// the manifest's (the result is the same for any count).
TileRunReport run_tile(const std::filesystem::path& dir, int index, int threads = 0, const ProgressFn& progress = {});

struct TileMergeReport {
  int tiles = 0;
  std::size_t vertices = 0, faces = 0;
  std::filesystem::path source;
  std::string options_text;
  // merge_tiles_to_file writes the source file's attributes (attributes.h)
  // when the source is still there, unchanged; else this says why not.
  std::string attributes_note;
  std::vector<std::string> notes;  // what the output format could not hold (SaveReport::notes)
};

// The whole mesh from the tiles' results. Throws (before building anything)
// IoError naming the tile for a missing, failed or foreign result (another
// source or other options), InvalidMesh for a halo too small for the options.
Mesh merge_tiles(const std::filesystem::path& dir, TileMergeReport* report = nullptr);

// The same merge saved to `out` (save_mesh's formats and options) without
// building the Mesh: the positions and faces.bin go straight to the writer,
// which gives the bytes save_mesh(merge_tiles(dir), out, options) gives.
// Same errors, and nothing at `out` after one.
TileMergeReport merge_tiles_to_file(const std::filesystem::path& dir, const std::filesystem::path& out,
                                    const SaveOptions& options = {});

}  // namespace bmd
