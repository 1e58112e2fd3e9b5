// One tile's job: the filter on the tile (core + halo), the exactness proof
// beside it, and the core vertices' positions written out.
#include "core/tile/tile_files.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/filter/normals.h"
#include "core/io/io.h"
#include "core/parallel.h"
#include "core/region/region.h"

#include <nlohmann/json.hpp>

#include <algorithm>

namespace bmd {

using namespace tile;

TileRunReport run_tile(const fs::path& dir, int index, int threads, const ProgressFn& progress) {
  const Manifest m = read_manifest(dir);
  if (index < 0 || static_cast<std::size_t>(index) >= m.tiles.size())
    throw InvalidArgument("tile " + std::to_string(index) + " does not exist: the cut in " + dir.string() + " has " +
                          std::to_string(m.tiles.size()) + " tiles (0.." + std::to_string(m.tiles.size() - 1) + ")");
  const fs::path ids_file = dir / tile_name(index, ".ids");
  const TileIds ids = read_ids(ids_file);
  if (ids.cut_id != m.cut_id)
    throw IoError(ids_file, "belongs to another cut (id " + hex(ids.cut_id) + ", the manifest's is " + hex(m.cut_id) + ")");
  const Manifest::Tile& mt = m.tiles[static_cast<std::size_t>(index)];
  if (ids.index != index) throw IoError(ids_file, "holds the ids of tile " + std::to_string(ids.index) + ", not of tile " + std::to_string(index));
  if (ids.core != mt.core || ids.global.size() != mt.vertices)
    throw IoError(ids_file, "vertex counts differ from the manifest's");

  if ((m.job.region_hash != 0) != !ids.weight.empty())
    throw IoError(ids_file, m.job.region_hash ? "holds no region weights, but the cut has a region"
                                              : "holds region weights, but the cut has no region");

  const fs::path mesh_file = dir / tile_name(index, ".ply");
  LoadReport lr;
  FileAttributes attrs;  // for the copies the loader makes (copy_of), with a region
  LoadOptions lo;
  if (!ids.weight.empty()) lo.attributes = &attrs;
  Mesh mesh = load_mesh(mesh_file, &lr, lo);
  const std::size_t n_file = ids.global.size();
  if (lr.file_vertices != n_file || mesh.n_faces() != mt.faces)
    throw IoError(mesh_file, "vertex or face count differs from the tile's ids (" + std::to_string(lr.file_vertices) +
                                 " vertices, " + std::to_string(mesh.n_faces()) + " faces)");

  BilateralParams params = m.job.params;
  if (threads > 0) params.threads = threads;
  BilateralFilter filter(mesh);
  const MeshTopology& topo = filter.topology();
  // Complete: every face of the whole mesh around the vertex is in the tile.
  // Copies made by the loader for faces it could not add as they stand are
  // never complete.
  std::vector<std::uint32_t> faces_here(mesh.n_vertices(), 0);
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f)) ++faces_here[static_cast<std::size_t>(v.idx())];
  std::vector<char> complete(topo.n_vertices, 0);
  for (std::size_t s = 0; s < topo.n_vertices; ++s) {
    const auto v = static_cast<std::size_t>(topo.order[s]);
    complete[s] = v < n_file && faces_here[v] == ids.degree[v];
  }
  ExactnessProof proof(topo, std::move(complete), params, params.threads);

  // The region's weight of every tile vertex; a copy the loader made takes
  // its original's.
  std::vector<float> weight;
  if (!ids.weight.empty()) {
    weight.resize(mesh.n_vertices());
    for (std::size_t v = 0; v < weight.size(); ++v)
      weight[v] = ids.weight[v < n_file ? v : std::size_t(attrs.copy_of[v - n_file])];
  }

  TileRunReport rep;
  rep.index = index;
  rep.core = ids.core;
  rep.vertices = mesh.n_vertices();
  std::vector<Vec3> slot_p;
  const int k = m.job.iterations;
  for (int i = 0; i < k; ++i) {
    detail::slot_positions(mesh, topo, detail::resolve_threads(params.threads), slot_p);
    proof.advance(slot_p);
    ProgressFn step_progress;
    if (progress)
      step_progress = [&](float f) { return progress((static_cast<float>(i) + f) / static_cast<float>(k)); };
    std::vector<Vec3> before;
    if (!weight.empty()) before = positions(mesh);
    BilateralStats st = filter.step(mesh, params, step_progress, k > 1);
    // Kept to the region exactly as bmd denoise --region keeps each step.
    if (!weight.empty()) apply_region(mesh, before, weight).restate(st);
    rep.max_displacement = std::max(rep.max_displacement, st.max_displacement);
  }
  std::vector<char> exact_vertex(mesh.n_vertices(), 0);
  for (std::size_t s = 0; s < topo.n_vertices; ++s) exact_vertex[static_cast<std::size_t>(topo.order[s])] = proof.exact(s);
  std::vector<Vec3> core(ids.core);
  for (std::size_t v = 0; v < ids.core; ++v) {
    core[v] = mesh.point(Mesh::VertexHandle(static_cast<int>(v)));
    rep.proven += exact_vertex[v] ? 1 : 0;
  }

  write_result(dir / tile_name(index, ".result.bin"), m.cut_id, index, core, true);
  nlohmann::json j = {{"cut_id", hex(m.cut_id)},
                      {"tile", index},
                      {"source", m.source_path},
                      {"options", m.job.options_text},
                      {"halo", m.halo},
                      {"iterations", k},
                      {"core", rep.core},
                      {"proven", rep.proven},
                      {"vertices", rep.vertices},
                      {"max_displacement", rep.max_displacement}};
  write_file_atomically(dir / tile_name(index, ".result.json"), j.dump(2) + "\n", true);
  if (rep.proven != rep.core)
    throw InvalidMesh("tile " + std::to_string(index) + ": the halo " + std::to_string(m.halo) + " is too small for " +
                      std::to_string(k) + " iterations: " + std::to_string(rep.core - rep.proven) + " of " +
                      std::to_string(rep.core) +
                      " core vertices read vertices outside the tile; cut again with a larger --halo");
  return rep;
}

}  // namespace bmd
