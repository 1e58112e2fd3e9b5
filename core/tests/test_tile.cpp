// Tiles with halos (core/tile.h): the partition, the halo, the exactness
// proof, and cut + run + merge giving the whole-mesh run's bits; the cut's
// input read as arrays and the merge written from them, without the Mesh.
#include "core/tile/tile.h"
#include "core/tile/tile_files.h"

#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/mesh_build.h"
#include "core/io/writers.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

TiledDenoise job_for(const Mesh& m, int iterations, int rings = 1) {
  TiledDenoise j;
  j.iterations = iterations;
  j.params.normal_rings = rings;
  j.params = resolve_params(j.params, m);
  j.options_text = "--iterations " + std::to_string(iterations);
  return j;
}

Mesh whole_run(Mesh m, const TiledDenoise& j) {
  BilateralFilter f(m);
  for (int i = 0; i < j.iterations; ++i) f.step(m, j.params, {}, j.iterations > 1);
  return m;
}

Mesh tiled_run(const Mesh& m, const TiledDenoise& j, int tiles, const fs::path& dir, double halo = 0) {
  cut_tiles(m, dir / "source.ply", tiles, j, halo, dir / "cut");
  for (int t = 0; t < tiles; ++t) {
    auto r = run_tile(dir / "cut", t);
    EXPECT_EQ(r.proven, r.core) << "tile " << t;
  }
  return merge_tiles(dir / "cut");
}

}  // namespace

TEST(TilePartition, BalancedDeterministicAndInsideTheCells) {
  const Mesh m = test::noisy(test::icosphere(4), 0.2);
  const auto p = positions(m);
  for (int n : {1, 2, 3, 7, 8}) {
    std::vector<int> a, b;
    const auto cells = tile::partition(p, n, a);
    tile::partition(p, n, b);
    EXPECT_EQ(a, b);
    ASSERT_EQ(cells.size(), static_cast<std::size_t>(n));
    std::vector<std::size_t> count(static_cast<std::size_t>(n), 0);
    for (std::size_t v = 0; v < p.size(); ++v) {
      ASSERT_GE(a[v], 0);
      ++count[static_cast<std::size_t>(a[v])];
      const auto& c = cells[static_cast<std::size_t>(a[v])];
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(p[v][k], c[k]);
        EXPECT_LE(p[v][k], c[3 + k]);
      }
    }
    const auto [lo, hi] = std::minmax_element(count.begin(), count.end());
    EXPECT_LE(*hi - *lo, 1u) << n << " tiles of " << p.size();
  }
  std::vector<int> t;
  EXPECT_THROW(tile::partition(p, 0, t), InvalidArgument);
}

TEST(TileHalo, ReachIsIterationsTimesRhoPlusRingsTimesLongestEdge) {
  BilateralParams p;
  p.sigma_c = 1;
  p.sigma_s = 0.25;
  p.rho = 2;
  p.normal_rings = 3;
  EXPECT_DOUBLE_EQ(tile_reach(p, 4, 0.5), 4 * (2 + 3 * 0.5));
  EXPECT_DOUBLE_EQ(default_tile_halo(p, 4, 0.5), 4 * (2 + 3 * 0.5) + 2 * 4 * 0.25);
  EXPECT_DOUBLE_EQ(longest_edge_length(test::cube(1, 1.0)), std::sqrt(8.0));  // the faces' diagonals
}

TEST(TileHalo, RefusesWhatNoTileCanHold) {
  BilateralParams p;
  p.sigma_c = p.sigma_s = p.rho = 1;
  p.preserve_volume = true;
  try {
    check_tileable(p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()),
              "--preserve-volume cannot run tiled: every step rescales by the volume of the whole mesh, which no "
              "tile holds; run `bmd denoise` on the whole mesh");
  }
  p.preserve_volume = false;
  p.adaptive = true;
  EXPECT_THROW(check_tileable(p), InvalidArgument);
  p.adaptive = false;
  p.neighbourhood = Neighbourhood::Ball;
  EXPECT_THROW(check_tileable(p), InvalidArgument);
  p.neighbourhood = Neighbourhood::Connected;
  EXPECT_NO_THROW(check_tileable(p));
}

// On a flat grid of unit spacing with rho = 1.5 and one incomplete vertex c:
// a step spoils the vertices whose search enters c (within rho of it), and
// every later step the vertices whose search tests a spoilt one (an entered
// vertex's ring), so the damage grows by rho + one edge per step at most.
TEST(TileProof, SpreadsFromIncompleteVerticesAsTheSearchReaches) {
  const Mesh m = test::plane(20, 20.0);  // 21 x 21 vertices, spacing 1, vertex y * 21 + x
  const MeshTopology topo = build_topology(m);
  const auto p = positions(m);
  std::vector<Vec3> slot_p(topo.n_vertices);
  std::vector<int> slot_of(topo.n_vertices);
  for (std::size_t s = 0; s < topo.n_vertices; ++s) {
    slot_p[s] = p[static_cast<std::size_t>(topo.order[s])];
    slot_of[static_cast<std::size_t>(topo.order[s])] = static_cast<int>(s);
  }
  const auto at = [&](int x, int y) { return static_cast<std::size_t>(slot_of[static_cast<std::size_t>(y * 21 + x)]); };
  std::vector<char> complete(topo.n_vertices, 1);
  complete[at(10, 10)] = 0;
  BilateralParams bp;
  bp.sigma_c = 0.75;
  bp.sigma_s = 0.3;
  bp.rho = 1.5;
  tile::ExactnessProof proof(topo, complete, bp, 2);
  proof.advance(slot_p);
  EXPECT_FALSE(proof.exact(at(10, 10)));
  EXPECT_FALSE(proof.exact(at(11, 10)));  // enters c at distance 1
  EXPECT_FALSE(proof.exact(at(9, 11)));   // ... and at 1.41 < rho
  EXPECT_TRUE(proof.exact(at(12, 10)));   // tests c (a neighbour of (11, 10)) but c's position is still exact
  EXPECT_TRUE(proof.exact(at(10, 14)));
  proof.advance(slot_p);
  EXPECT_FALSE(proof.exact(at(12, 10)));  // enters (11, 10), spoilt by step 1
  EXPECT_FALSE(proof.exact(at(13, 10)));  // enters (12, 10), whose ring holds (11, 10)
  EXPECT_TRUE(proof.exact(at(14, 10)));
  EXPECT_TRUE(proof.exact(at(10, 14)));
}

TEST(TileRun, CutRunMergeGivesTheWholeMeshBits) {
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  for (int rings : {1, 2}) {
    const fs::path dir = test::scratch_dir("tile_bits_" + std::to_string(rings));
    const TiledDenoise j = job_for(m, 3, rings);
    const Mesh whole = whole_run(m, j);
    const Mesh merged = tiled_run(m, j, 5, dir);
    ASSERT_EQ(merged.n_vertices(), whole.n_vertices());
    ASSERT_EQ(merged.n_faces(), whole.n_faces());
    EXPECT_EQ(positions_hash(merged), positions_hash(whole)) << rings << " rings";
    EXPECT_NE(positions_hash(merged), positions_hash(m));
    // Saved, the two give the same bytes.
    save_mesh(whole, dir / "whole.ply");
    save_mesh(merged, dir / "merged.ply");
    EXPECT_EQ(test::read_text(dir / "whole.ply"), test::read_text(dir / "merged.ply"));
  }
}

TEST(TileRun, AHaloBelowTheReachIsRefusedAtTheCut) {
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  const fs::path dir = test::scratch_dir("tile_small_halo");
  const TiledDenoise j = job_for(m, 2);
  const double reach = tile_reach(j.params, 2, longest_edge_length(m));
  EXPECT_THROW(cut_tiles(m, dir / "s.ply", 2, j, reach * 0.5, dir / "cut"), InvalidArgument);
  EXPECT_FALSE(fs::exists(dir / "cut" / "manifest.json"));
}

// A cut that stops part-way (here a cancel after two of four tiles; a full
// disk does the same) leaves nothing in its directory, and the retry works.
TEST(TileRun, AnUnfinishedCutLeavesNothingBehind) {
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  const fs::path dir = test::scratch_dir("tile_unfinished");
  const TiledDenoise j = job_for(m, 1);
  int calls = 0;
  EXPECT_THROW(cut_tiles(m, dir / "s.ply", 4, j, 0, dir / "cut", false, [&](float) { return ++calls < 2; }),
               Cancelled);
  EXPECT_FALSE(fs::exists(dir / "cut"));
  EXPECT_TRUE(fs::is_empty(dir)) << "a staging directory was left behind";
  const auto rep = cut_tiles(m, dir / "s.ply", 4, j, 0, dir / "cut");
  EXPECT_EQ(rep.core.size(), 4u);
  EXPECT_TRUE(fs::exists(dir / "cut" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "cut" / "tile-003.ply"));
  // Tile files without a manifest (an older bmd's unfinished cut) are named, with the way out.
  fs::remove(dir / "cut" / "manifest.json");
  try {
    cut_tiles(m, dir / "s.ply", 4, j, 0, dir / "cut");
    ADD_FAILURE() << "cut over an unfinished one";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "cut" / "tile-000.ply").string() +
                                         ": file exists, without a manifest.json beside it (an unfinished cut?): "
                                         "remove the tile files or use --overwrite");
  }
  // --overwrite replaces the files in place, keeping what else the directory holds.
  test::write_text(dir / "cut" / "joblog", "kept\n");
  cut_tiles(m, dir / "s.ply", 4, j, 0, dir / "cut", true);
  EXPECT_TRUE(fs::exists(dir / "cut" / "manifest.json"));
  EXPECT_EQ(test::read_text(dir / "cut" / "joblog"), "kept\n");
  for (int t = 0; t < 4; ++t) run_tile(dir / "cut", t);
  EXPECT_EQ(positions_hash(merge_tiles(dir / "cut")), positions_hash(whole_run(m, j)));
}

TEST(TileRun, MergeNamesAMissingTileAndAForeignOne) {
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  const fs::path dir = test::scratch_dir("tile_missing");
  const TiledDenoise j = job_for(m, 2);
  cut_tiles(m, dir / "s.ply", 3, j, 0, dir / "a");
  for (int t : {0, 2}) run_tile(dir / "a", t);
  try {
    merge_tiles(dir / "a");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), dir / "a" / "tile-001.result.json");
    EXPECT_NE(std::string(e.what()).find("tile 1 has no result: its job has not run or failed"), std::string::npos)
        << e.what();
  }
  // A tile of a cut with other options (4 iterations) copied in.
  TiledDenoise other = job_for(m, 4);
  cut_tiles(m, dir / "s.ply", 3, other, 0, dir / "b");
  run_tile(dir / "b", 1);
  fs::copy_file(dir / "b" / "tile-001.result.json", dir / "a" / "tile-001.result.json");
  fs::copy_file(dir / "b" / "tile-001.result.bin", dir / "a" / "tile-001.result.bin");
  try {
    merge_tiles(dir / "a");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("tile 1 is of another cut"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("options \"--iterations 4\""), std::string::npos) << e.what();
  }
  // A tile's ids file from the other cut is refused by its job.
  fs::copy_file(dir / "b" / "tile-002.ids", dir / "a" / "tile-002.ids", fs::copy_options::overwrite_existing);
  EXPECT_THROW(run_tile(dir / "a", 2), IoError);
  EXPECT_THROW(run_tile(dir / "a", 3), InvalidArgument);  // no such tile
}

namespace {

// Every file of a cut directory, by name, as bytes.
std::map<std::string, std::string> cut_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = test::read_text(e.path());
  return out;
}

// An icosphere with a fin: a third face on edge 0-1, which the loader puts
// on copied corners, so its Mesh is not the file's arrays.
fs::path write_fin_mesh(const fs::path& dir) {
  Mesh m = test::noisy(test::icosphere(3), 0.2);
  const Mesh::VertexHandle a(0), b(1);
  const Vec3 tip = (m.point(a) + m.point(b)) * 0.5 + Vec3(0, 0, 0.3);
  const auto c = m.add_vertex(tip);
  io::Soup s = io::soup_of(m, "fin");
  s.triangles.push_back({0, 1, c.idx()});
  io::save_soup(s, dir / "fin.ply");
  return dir / "fin.ply";
}

}  // namespace

TEST(TileSource, ReadWithoutTheMeshEqualsTheLoadedMeshsToTheBit) {
  const fs::path dir = test::scratch_dir("tile_source");
  save_mesh(test::noisy(test::icosphere(4), 0.3), dir / "sphere.ply");
  for (const fs::path& in : {test::asset_path("fandisk-noisy.obj"), test::data_path("spot.obj"),
                             test::data_path("stanford-bunny.obj"), dir / "sphere.ply"}) {
    const Mesh m = load_mesh(in);
    const std::optional<TileSource> s = read_tile_source(in);
    ASSERT_TRUE(s) << in;
    const TileSource t = tile_source(m);
    EXPECT_TRUE(s->positions == t.positions) << in;
    EXPECT_TRUE(s->triangles == t.triangles) << in;
    // Exact equality: the resolved options and the cut id keep every bit.
    EXPECT_EQ(s->mean_edge, mean_edge_length(m)) << in;
    EXPECT_EQ(s->longest_edge, longest_edge_length(m)) << in;
    EXPECT_EQ(s->positions_hash, positions_hash(m)) << in;
    EXPECT_EQ(t.mean_edge, mean_edge_length(m));
    EXPECT_GT(s->mean_edge, 0);
  }
  // A face the loader would put on copied corners: no arrays, the Mesh path.
  const fs::path fin = write_fin_mesh(dir);
  LoadReport rep;
  load_mesh(fin, &rep);
  ASSERT_GT(rep.faces_on_split_vertices, 0u);
  EXPECT_FALSE(read_tile_source(fin));
  EXPECT_THROW(read_tile_source(dir / "missing.ply"), IoError);
}

TEST(TileSource, CutFromTheArraysWritesTheFilesOfTheCutFromTheMesh) {
  const fs::path dir = test::scratch_dir("tile_source_cut");
  const fs::path in = test::asset_path("fandisk-noisy.obj");
  const Mesh m = load_mesh(in);
  const TiledDenoise j = job_for(m, 2, 2);
  const auto a = cut_tiles(m, in, 4, j, 0, dir / "mesh");
  const auto b = cut_tiles(*read_tile_source(in), in, 4, j, 0, dir / "arrays");
  EXPECT_EQ(a.halo, b.halo);
  EXPECT_EQ(a.core, b.core);
  const auto fa = cut_files(dir / "mesh"), fb = cut_files(dir / "arrays");
  ASSERT_EQ(fa.size(), 1u + 1u + 4u * 2u);  // manifest, faces.bin, per tile .ply and .ids
  EXPECT_TRUE(fa == fb);
}

TEST(TileMerge, ToFileWritesTheBytesOfTheMergedMeshSavedInEveryFormat) {
  const fs::path dir = test::scratch_dir("tile_merge_file");
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  const TiledDenoise j = job_for(m, 2);
  const Mesh merged = tiled_run(m, j, 3, dir);
  const std::pair<const char*, Encoding> targets[] = {{"m.ply", Encoding::Binary}, {"m-ascii.ply", Encoding::Ascii},
                                                      {"m.obj", Encoding::Binary}, {"m.off", Encoding::Binary},
                                                      {"m.stl", Encoding::Binary}, {"m-ascii.stl", Encoding::Ascii}};
  for (const auto& [name, enc] : targets) {
    SaveOptions so;
    so.encoding = enc;
    save_mesh(merged, dir / ("mesh-" + std::string(name)), so);
    const TileMergeReport r = merge_tiles_to_file(dir / "cut", dir / name, so);
    EXPECT_EQ(r.tiles, 3);
    EXPECT_EQ(r.vertices, m.n_vertices());
    EXPECT_EQ(r.faces, m.n_faces());
    EXPECT_TRUE(test::read_text(dir / name) == test::read_text(dir / ("mesh-" + std::string(name)))) << name;
  }
  // A missing result: the same error as merge_tiles, and no file.
  fs::remove(dir / "cut" / "tile-001.result.json");
  try {
    merge_tiles_to_file(dir / "cut", dir / "none.ply");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), dir / "cut" / "tile-001.result.json");
    EXPECT_NE(std::string(e.what()).find("tile 1 has no result: its job has not run or failed"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "none.ply"));
}

TEST(TileMerge, AFaceThatCannotBeRebuiltIsRefusedAsBefore) {
  // faces.bin edited past its checks (cut id intact, checksum redone): a
  // face repeated, which add_face refuses; the replay sends the merge down
  // the Mesh path, whose error names the file and the face. Without the new
  // checksum the edit is caught as damage first.
  const fs::path dir = test::scratch_dir("tile_merge_bad_face");
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  tiled_run(m, job_for(m, 1), 2, dir);
  std::string faces = test::read_text(dir / "cut" / "faces.bin");
  faces.replace(32 + 12, 12, faces.substr(32, 12));  // face 1 := face 0
  test::write_text(dir / "cut" / "faces.bin", faces);
  try {
    merge_tiles_to_file(dir / "cut", dir / "out.ply");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("faces.bin: is damaged: its checksum"), std::string::npos) << e.what();
  }
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a of all but the last 8 bytes
  for (std::size_t i = 0; i + 8 < faces.size(); ++i) h = (h ^ static_cast<unsigned char>(faces[i])) * 1099511628211ull;
  faces.replace(faces.size() - 8, 8, std::string(reinterpret_cast<const char*>(&h), 8));
  test::write_text(dir / "cut" / "faces.bin", faces);
  try {
    merge_tiles_to_file(dir / "cut", dir / "out.ply");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "cut" / "faces.bin").string() + ": face 1 cannot be rebuilt");
  }
  EXPECT_FALSE(fs::exists(dir / "out.ply"));
}
