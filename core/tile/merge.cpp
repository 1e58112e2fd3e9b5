// The merge: every check first (manifest, halo, each tile's result and proof),
// then the whole mesh in the source's vertex and face order from faces.bin
// and the tiles' core positions. merge_tiles rebuilds it by the same add_face
// calls the loader made, so saving it gives the bytes `bmd denoise` writes;
// merge_tiles_to_file writes those arrays as they are, which are that Mesh's
// once io::builds_directly says add_face takes every face as it stands.
#include "core/tile/tile_files.h"

#include "core/errors.h"
#include "core/io/mesh_build.h"
#include "core/io/readers.h"
#include "core/io/writers.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace bmd {

using namespace tile;

namespace {

std::string describe(const std::string& source, const std::string& options) {
  return "source " + source + ", options \"" + options + "\"";
}

// The checked arrays: positions of every vertex and faces.bin's faces.
io::Soup merged_arrays(const fs::path& dir, TileMergeReport& report) {
  const Manifest m = read_manifest(dir);
  const double reach = tile_reach(m.job.params, m.job.iterations, m.longest_edge);
  if (m.halo < reach)
    throw InvalidMesh(dir.string() + ": the halo " + std::to_string(m.halo) + " is too small for these options (" +
                      std::to_string(m.job.iterations) + " iterations reach " + std::to_string(reach) +
                      "): cut again with a larger --halo");
  const int n_tiles = static_cast<int>(m.tiles.size());
  // Every result is checked before any is read in full.
  for (int t = 0; t < n_tiles; ++t) {
    const fs::path jf = dir / tile_name(t, ".result.json");
    if (!fs::exists(jf))
      throw IoError(jf, "tile " + std::to_string(t) + " has no result: its job has not run or failed (run `bmd tile " +
                            dir.string() + " --run " + std::to_string(t) + "`)");
    nlohmann::json j;
    try {
      std::ifstream in(jf);
      j = nlohmann::json::parse(in);
      if (j.at("cut_id").get<std::string>() != hex(m.cut_id))
        throw IoError(jf, "tile " + std::to_string(t) + " is of another cut (" +
                              describe(j.at("source").get<std::string>(), j.at("options").get<std::string>()) +
                              "), not this manifest's (" + describe(m.source_path, m.job.options_text) +
                              "): tiles of different sources or options never merge");
      const auto core = j.at("core").get<std::size_t>(), proven = j.at("proven").get<std::size_t>();
      if (j.at("tile").get<int>() != t || core != m.tiles[static_cast<std::size_t>(t)].core)
        throw IoError(jf, "is not the result of tile " + std::to_string(t) + " of this cut");
      if (proven != core)
        throw InvalidMesh(jf.string() + ": tile " + std::to_string(t) + " failed: its halo " + std::to_string(m.halo) +
                          " is too small for these options (" + std::to_string(core - proven) + " of " +
                          std::to_string(core) + " core vertices read vertices outside it): cut again with a larger --halo");
    } catch (const nlohmann::json::exception& e) {
      throw IoError(jf, std::string("malformed tile result: ") + e.what());
    }
  }

  io::Soup s;
  s.triangles = read_faces(dir / "faces.bin", m.cut_id, m.vertices);
  if (s.triangles.size() != m.faces) throw IoError(dir / "faces.bin", "face count differs from the manifest's");
  std::vector<Vec3>& p = s.vertices;
  p.resize(m.vertices);
  std::vector<char> seen(m.vertices, 0);
  for (int t = 0; t < n_tiles; ++t) {
    const fs::path idf = dir / tile_name(t, ".ids");
    const TileIds ids = read_ids(idf);
    if (ids.cut_id != m.cut_id) throw IoError(idf, "belongs to another cut");
    // A file renamed or swapped with another tile's would scramble the merge.
    if (ids.index != t)
      throw IoError(idf, "holds the ids of tile " + std::to_string(ids.index) + ", not of tile " + std::to_string(t));
    const Manifest::Tile& mt = m.tiles[static_cast<std::size_t>(t)];
    if (ids.core != mt.core || ids.global.size() != mt.vertices)
      throw IoError(idf, "vertex counts differ from the manifest's (" + std::to_string(ids.core) + " core of " +
                             std::to_string(ids.global.size()) + ", the manifest says " + std::to_string(mt.core) +
                             " of " + std::to_string(mt.vertices) + ")");
    const auto core = read_result(dir / tile_name(t, ".result.bin"), m.cut_id, t, ids.core);
    for (std::size_t i = 0; i < ids.core; ++i) {
      const std::uint32_t g = ids.global[i];
      if (g >= m.vertices || seen[g]) throw IoError(idf, "core vertex " + std::to_string(g) + " is out of range or in two tiles");
      seen[g] = 1;
      p[g] = core[i];
    }
  }
  for (std::size_t v = 0; v < m.vertices; ++v)
    if (!seen[v]) throw IoError(dir / "manifest.json", "vertex " + std::to_string(v) + " is in no tile's core");
  report.tiles = n_tiles;
  report.vertices = m.vertices;
  report.faces = m.faces;
  report.source = m.source_path;
  report.options_text = m.job.options_text;
  return s;
}

// The source file's attributes (attributes.h) when it is where the manifest
// says and still the file that was cut (its size and positions hash): the
// merge then writes the file as `bmd denoise` would. Empty, with the reason
// in `why`, otherwise.
FileAttributes source_attributes(const Manifest& m, std::string& why) {
  const fs::path src = m.source_path;
  std::error_code ec;
  if (!fs::is_regular_file(src, ec) || fs::file_size(src, ec) != m.source_bytes) {
    why = "the source " + src.string() + " is not there or has changed since the cut";
    return {};
  }
  try {
    LoadReport rep;
    io::Soup soup = io::load_soup(src, rep);
    FileAttributes a;
    std::uint64_t hash = 0;
    if (io::builds_directly(soup)) {
      hash = positions_hash(soup.vertices);
      a = std::move(soup.attrs);
      a.file_vertices = soup.vertices.size();
    } else {
      const LoadOptions none;
      io::Progress quiet(none);
      hash = positions_hash(io::build_mesh(src, std::move(soup), rep, quiet, &a));
    }
    if (hash != m.source_positions_hash || a.mesh_vertices() != m.vertices) {
      why = "the source " + src.string() + " has changed since the cut";
      return {};
    }
    return a;
  } catch (const Error& e) {
    why = e.what();
    return {};
  }
}

// The Mesh, by add_face in faces.bin's order (as the loader made it).
Mesh rebuild(const fs::path& dir, const io::Soup& s) {
  Mesh mesh;
  mesh.reserve(s.vertices.size(), s.triangles.size() * 3 / 2 + 3, s.triangles.size());
  for (const auto& q : s.vertices) mesh.add_vertex(q);
  for (const auto& f : s.triangles) {
    auto h = mesh.add_face(Mesh::VertexHandle(f[0]), Mesh::VertexHandle(f[1]), Mesh::VertexHandle(f[2]));
    if (!h.is_valid())
      throw IoError(dir / "faces.bin", "face " + std::to_string(mesh.n_faces()) + " cannot be rebuilt");
  }
  return mesh;
}

}  // namespace

Mesh merge_tiles(const fs::path& dir, TileMergeReport* report) {
  TileMergeReport local;
  const io::Soup s = merged_arrays(dir, report ? *report : local);
  return rebuild(dir, s);
}

TileMergeReport merge_tiles_to_file(const fs::path& dir, const fs::path& out, const SaveOptions& options) {
  mesh_format_of(out);  // an unknown extension before any work
  TileMergeReport report;
  const io::Soup s = merged_arrays(dir, report);
  // With the source's attributes, the file `bmd denoise` writes.
  const FileAttributes a = source_attributes(read_manifest(dir), report.attributes_note);
  if (!a.empty()) {
    report.notes = io::save_with_attributes(s.vertices, s.triangles, a, out, options).notes;
    return report;
  }
  report.attributes_note = "written without the source's attributes (colours, texture coordinates, polygons, "
                           "groups, vertex order of split vertices): " + report.attributes_note;
  // faces.bin is a loaded Mesh's faces, so add_face takes them all; should
  // the replay not confirm it (a file damaged past its checks), the Mesh
  // path gives today's answer, its error included.
  if (io::builds_directly(s))
    io::save_soup(s, out, options);
  else
    save_mesh(rebuild(dir, s), out, options);
  return report;
}

}  // namespace bmd
