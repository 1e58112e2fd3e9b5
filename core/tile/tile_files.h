// Internal to core/tile: the cut's files, the partition and the exactness
// proof, shared by cut, run and merge. Binary files are little-endian (the
// machines this runs on) with an 8-byte magic and the cut's id first, so a
// file of another cut or kind is refused, never misread.
#pragma once

#include "core/tile/tile.h"
#include "core/topology.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bmd::tile {

namespace fs = std::filesystem;

// tile-007.ply, tile-007.ids, tile-007.result.bin, tile-007.result.json
std::string tile_name(int index, const char* suffix);

// What manifest.json holds.
struct Manifest {
  std::uint64_t cut_id = 0;  // hash of the source and the options: ties every file to this cut
  std::string source_path;
  std::uint64_t source_bytes = 0, source_positions_hash = 0;
  std::size_t vertices = 0, faces = 0;
  TiledDenoise job;
  double halo = 0, reach = 0, longest_edge = 0, mean_edge = 0;
  struct Tile {
    std::size_t core = 0, vertices = 0, faces = 0;
    std::array<double, 6> box{};  // min xyz, max xyz of the cell (before the halo; +-inf outside)
  };
  std::vector<Tile> tiles;
};

void write_manifest(const fs::path& dir, const Manifest& m, bool overwrite);
// Throws IoError naming the file for a missing or malformed manifest.
Manifest read_manifest(const fs::path& dir);

// The cut id: FNV-1a over the source's identity and the exact options.
std::uint64_t cut_id_of(const Manifest& m);
std::string hex(std::uint64_t x);

// tile-NNN.ids: per tile vertex (core vertices first) its global index and its
// face count in the whole mesh.
struct TileIds {
  std::uint64_t cut_id = 0;
  int index = -1;  // the tile these ids are of
  std::size_t core = 0;
  std::vector<std::uint32_t> global, degree;
  std::vector<float> weight;  // per vertex, the region's weight (empty: no region)
};
void write_ids(const fs::path& file, const TileIds& ids, bool overwrite);
// TiledDenoise::region_hash of these weights (the checksum's FNV-1a over
// their bytes): 0 for none, never 0 for a region.
std::uint64_t region_hash_of(const std::vector<float>& weights);
TileIds read_ids(const fs::path& file);

// faces.bin: the whole mesh's triangles in face order, corners in halfedge
// order from the face's halfedge (as add_face was given them), as uint32
// (the ints of a Mesh's indices, which are never negative). read_faces
// reads straight into the array: the file is never held twice.
void write_faces(const fs::path& file, std::uint64_t cut_id, std::size_t vertices,
                 const std::vector<std::array<int, 3>>& faces, bool overwrite);
std::vector<std::array<int, 3>> read_faces(const fs::path& file, std::uint64_t cut_id, std::size_t vertices);

// tile-NNN.result.bin: the core vertices' positions after the run. Reading
// refuses a result with a coordinate that is not finite (IoError naming the
// tile and the command that runs it again).
void write_result(const fs::path& file, std::uint64_t cut_id, int index, const std::vector<Vec3>& core,
                  bool overwrite);
std::vector<Vec3> read_result(const fs::path& file, std::uint64_t cut_id, int index, std::size_t core);

// Recursive median bisection: tile_of[v] in [0, n), balanced to one vertex,
// deterministic (ties broken by index). Returns each tile's cell.
std::vector<std::array<double, 6>> partition(const std::vector<Vec3>& points, int n, std::vector<int>& tile_of);

// The proof that a tile's vertices still have the whole-mesh run's bits.
// Call advance() with the positions (slot order) before every step.
class ExactnessProof {
 public:
  // complete[s]: slot s has all its faces of the whole mesh in the tile.
  ExactnessProof(const MeshTopology& topology, std::vector<char> complete, const BilateralParams& resolved,
                 int threads);
  // Marks the vertices whose next step reads only exact, complete data.
  void advance(const std::vector<Vec3>& slot_positions);
  bool exact(std::size_t slot) const { return exact_[slot] != 0; }

 private:
  const MeshTopology& t_;
  std::vector<char> complete_, exact_;
  double rho2_;
  int rings_, threads_;
};

}  // namespace bmd::tile
