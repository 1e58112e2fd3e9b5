// Writing a cut: each tile holds its core (the vertices of its cell), every
// vertex within the halo of the cell's box, and every face touching one of
// those, so each of them keeps all its faces. Faces keep the whole mesh's
// order and corner order, so a tile vertex whose faces are all there gets the
// same ring, in the same circulation order, as in the whole mesh.
#include "core/tile/tile_files.h"

#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/writers.h"

#include <algorithm>
#include <cmath>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace bmd {

using namespace tile;

namespace {

fs::path staging_dir(const fs::path& dir);
void publish(const fs::path& staging, const fs::path& dir, int tiles);
TileCutReport write_cut(const TileSource& src, Manifest& m, const std::vector<float>& weights, int tiles,
                        const fs::path& dir, const ProgressFn& progress);

}  // namespace

TileCutReport cut_tiles(const Mesh& mesh, const fs::path& source, int tiles, const TiledDenoise& job, double halo,
                        const fs::path& dir, bool overwrite, const ProgressFn& progress) {
  return cut_tiles(tile_source(mesh), source, tiles, job, halo, dir, overwrite, progress);
}

TileCutReport cut_tiles(const TileSource& src, const fs::path& source, int tiles, const TiledDenoise& job,
                        double halo, const fs::path& dir, bool overwrite, const ProgressFn& progress) {
  check_tileable(job.params);
  if (job.iterations < 1) throw InvalidArgument("a tiled run needs --iterations >= 1");
  if (!job.weights.empty() && job.weights.size() != src.positions.size())
    throw InvalidArgument("the region's weights are for " + std::to_string(job.weights.size()) +
                          " vertices, the mesh has " + std::to_string(src.positions.size()));
  const std::vector<Vec3>& p = src.positions;
  // Faces as add_face was given them (fv from the face's halfedge).
  const std::vector<std::array<int, 3>>& faces = src.triangles;
  if (p.size() >= (std::size_t{1} << 32) || faces.size() >= (std::size_t{1} << 32))
    throw InvalidMesh("bmd tile handles up to 2^32 - 1 vertices and faces");
  Manifest m;
  std::error_code ec;
  m.source_path = fs::absolute(source).lexically_normal().string();
  m.source_bytes = fs::exists(source, ec) ? fs::file_size(source) : 0;
  m.source_positions_hash = src.positions_hash;
  m.vertices = p.size();
  m.faces = faces.size();
  // The job without its weights: they go to the tiles' ids files.
  m.job.params = job.params;
  m.job.iterations = job.iterations;
  m.job.options_text = job.options_text;
  m.job.region_hash = region_hash_of(job.weights);
  m.longest_edge = src.longest_edge;
  m.mean_edge = src.mean_edge;
  m.reach = tile_reach(job.params, job.iterations, m.longest_edge);
  m.halo = halo > 0 ? halo : default_tile_halo(job.params, job.iterations, m.longest_edge);
  if (m.halo < m.reach)
    throw InvalidArgument("halo " + std::to_string(m.halo) + " is smaller than the " + std::to_string(m.reach) +
                          " these options reach (iterations * (rho + normal_rings * longest edge))");
  if (!overwrite && fs::exists(dir / "manifest.json"))
    throw IoError(dir / "manifest.json", "file exists (use --overwrite to replace the cut)");
  if (!overwrite && fs::exists(dir / tile_name(0, ".ply")))
    throw IoError(dir / tile_name(0, ".ply"),
                  "file exists, without a manifest.json beside it (an unfinished cut?): remove the tile files or "
                  "use --overwrite");
  // The cut is written into a fresh directory beside `dir` and moved into
  // place only once complete, so a cut that fails part-way (a full disk, a
  // cancel) leaves nothing behind in `dir` and a retry starts clean.
  const fs::path staging = staging_dir(dir);
  try {
    TileCutReport rep = write_cut(src, m, job.weights, tiles, staging, progress);
    publish(staging, dir, tiles);
    return rep;
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
}

namespace {

fs::path staging_dir(const fs::path& dir) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  const fs::path parent = abs.has_filename() ? abs.parent_path() : abs.parent_path().parent_path();
  const std::string name = (abs.has_filename() ? abs.filename() : abs.parent_path().filename()).string();
  fs::create_directories(parent);
  for (unsigned k = 0;; ++k) {
    const fs::path p = parent / ("." + name + ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(k));
    std::error_code ec;
    if (fs::create_directory(p, ec)) return p;
    if (ec) throw IoError(p, "cannot create the directory for the cut: " + ec.message());
  }
}

// Moves the finished cut from `staging` into `dir`: the directory itself when
// `dir` does not exist or is empty, else file by file (each rename replaces
// one file at once), dropping the results of an earlier cut.
void publish(const fs::path& staging, const fs::path& dir, int tiles) {
  std::error_code ec;
  if (fs::exists(dir, ec) && fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
  if (!fs::exists(dir, ec)) {
    fs::rename(staging, dir, ec);
    if (ec) throw IoError(dir, "cannot move the finished cut into place: " + ec.message());
    return;
  }
  for (int t = 0; t < tiles; ++t) {
    fs::remove(dir / tile_name(t, ".result.json"), ec);
    fs::remove(dir / tile_name(t, ".result.bin"), ec);
  }
  // The manifest last: until it is there, the directory holds no cut to merge.
  fs::remove(dir / "manifest.json", ec);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(staging)) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return (a == "manifest.json") < (b == "manifest.json") || ((a == "manifest.json") == (b == "manifest.json") && a < b);
  });
  for (const fs::path& f : files) {
    fs::rename(staging / f, dir / f, ec);
    if (ec) throw IoError(dir / f, "cannot move the finished cut into place: " + ec.message());
  }
  fs::remove(staging, ec);
}

TileCutReport write_cut(const TileSource& src, Manifest& m, const std::vector<float>& weights, int tiles,
                        const fs::path& dir, const ProgressFn& progress) {
  const std::vector<Vec3>& p = src.positions;
  const std::vector<std::array<int, 3>>& faces = src.triangles;
  const bool overwrite = false;  // a fresh directory
  std::error_code ec;

  std::vector<int> tile_of;
  const auto cells = partition(p, tiles, tile_of);
  m.tiles.resize(static_cast<std::size_t>(tiles));
  for (int t = 0; t < tiles; ++t) m.tiles[static_cast<std::size_t>(t)].box = cells[static_cast<std::size_t>(t)];
  m.cut_id = cut_id_of(m);

  // Each vertex's face count, which a tile vertex must match to count as complete.
  const std::size_t n = p.size();
  std::vector<std::uint32_t> degree(n, 0);
  for (const auto& f : faces)
    for (int v : f) ++degree[static_cast<std::size_t>(v)];

  TileCutReport rep;
  rep.halo = m.halo;
  rep.reach = m.reach;
  rep.longest_edge = m.longest_edge;
  std::vector<char> region(n), used(n);
  std::vector<int> local(n, -1);
  for (int t = 0; t < tiles; ++t) {
    const auto& b = cells[static_cast<std::size_t>(t)];
    for (std::size_t v = 0; v < n; ++v) {
      bool in = true;
      for (int k = 0; k < 3 && in; ++k) in = p[v][k] >= b[k] - m.halo && p[v][k] <= b[3 + k] + m.halo;
      region[v] = in || tile_of[v] == t;
      used[v] = region[v];
    }
    io::Soup soup;
    std::vector<std::array<int, 3>> tf;
    for (const auto& f : faces)
      if (region[f[0]] || region[f[1]] || region[f[2]]) {
        tf.push_back(f);
        for (auto v : f) used[v] = 1;
      }
    TileIds ids;
    ids.cut_id = m.cut_id;
    ids.index = t;
    for (int pass = 0; pass < 2; ++pass)  // core first, then the halo, each in mesh order
      for (std::size_t v = 0; v < n; ++v)
        if (used[v] && (tile_of[v] == t) == (pass == 0)) {
          local[v] = static_cast<int>(ids.global.size());
          ids.global.push_back(static_cast<std::uint32_t>(v));
          ids.degree.push_back(degree[v]);
          if (!weights.empty()) ids.weight.push_back(weights[v]);
          soup.vertices.push_back(p[v]);
          if (pass == 0) ++ids.core;
        }
    soup.triangles.reserve(tf.size());
    for (const auto& f : tf) soup.triangles.push_back({local[f[0]], local[f[1]], local[f[2]]});
    for (auto v : ids.global) local[v] = -1;

    AtomicFile out(dir / tile_name(t, ".ply"), overwrite);
    io::write_ply(out, soup, Encoding::Binary);
    out.commit();
    write_ids(dir / tile_name(t, ".ids"), ids, overwrite);
    auto& mt = m.tiles[static_cast<std::size_t>(t)];
    mt.core = ids.core;
    mt.vertices = ids.global.size();
    mt.faces = tf.size();
    rep.core.push_back(mt.core);
    rep.vertices.push_back(mt.vertices);
    if (progress && !progress(static_cast<float>(t + 1) / static_cast<float>(tiles))) throw Cancelled();
  }
  write_faces(dir / "faces.bin", m.cut_id, n, faces, overwrite);
  write_manifest(dir, m, overwrite);
  return rep;
}

}  // namespace

}  // namespace bmd
