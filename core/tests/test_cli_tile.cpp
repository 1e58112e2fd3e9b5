// `bmd tile` and `bmd merge` through the real binary: the tiled run, its jobs
// run by GNU parallel, gives the bytes of `bmd denoise` on the whole mesh;
// bad input is refused with the file and the reason, and no output.
// Built twice: test_cli_tile (Fandisk, seconds) and, with BMD_TILE_LONG,
// test_cli_tile_long (the ~557K-vertex bunny in 8 tiles, label long).
#include "core/io/io.h"
#include "core/noise.h"
#include "core/tile/tile_files.h"
#include "fixtures.h"

#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <gtest/gtest.h>

#include <thread>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

using test::Run;

Run sh(const std::string& cmd, const fs::path& dir) { return test::run_shell(cmd, dir); }

Run bmd_cli(const std::string& args, const fs::path& dir) { return sh(std::string(BMD_CLI) + " " + args, dir); }

// (appended, not "'" + s + "'": GCC 12 warns falsely on that under -O2: -Wrestrict)
std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s.append(p.string());
  s.push_back('\'');
  return s;
}

// A saved mesh without its comment lines (OBJ '#', PLY header 'comment'):
// the whole-mesh run records how `bmd denoise` made it, the merge does not,
// and the data after them must be the same bytes.
std::string without_comments(const std::string& file) {
  std::string out;
  std::size_t pos = 0;
  const bool ply = file.rfind("ply\n", 0) == 0;
  while (pos < file.size()) {
    std::size_t nl = file.find('\n', pos);
    const std::size_t end = nl == std::string::npos ? file.size() : nl + 1;
    const std::string_view line(file.data() + pos, end - pos);
    const bool comment = ply ? line.rfind("comment ", 0) == 0 : line.rfind("#", 0) == 0;
    if (!comment) out.append(line);
    pos = end;
    if (ply && line == "end_header\n") {  // binary data follows: keep it whole
      out.append(file, pos);
      break;
    }
  }
  return out;
}

bool have_parallel() { return std::system("parallel --version >/dev/null 2>&1") == 0; }

// The whole-mesh run and the tiled one (jobs through GNU parallel) on `in`.
void expect_tiled_equals_whole(const fs::path& in, int tiles, const std::string& options, const fs::path& dir) {
  auto whole = bmd_cli("denoise " + q(in) + " -o " + q(dir / "whole.ply") + " " + options, dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  auto cut = bmd_cli("tile " + q(in) + " --tiles " + std::to_string(tiles) + " --for '" + options + "' -o " +
                         q(dir / "cut"),
                     dir);
  ASSERT_EQ(cut.code, 0) << cut.err;
  const std::string jobs_line = std::to_string(tiles) + " jobs)";
  EXPECT_NE(cut.out.find(jobs_line), std::string::npos) << cut.out;
  auto jobs = sh("parallel -j2 --halt now,fail=1 < " + q(dir / "cut" / "jobs.txt"), dir);
  ASSERT_EQ(jobs.code, 0) << jobs.out << jobs.err;
  for (int t = 0; t < tiles; ++t)
    EXPECT_NE(jobs.out.find("tile " + std::to_string(t) + ": "), std::string::npos) << jobs.out;
  auto merge = bmd_cli("merge " + q(dir / "cut") + " -o " + q(dir / "merged.ply"), dir);
  ASSERT_EQ(merge.code, 0) << merge.err;
  const std::string a = without_comments(test::read_text(dir / "whole.ply")),
                    b = without_comments(test::read_text(dir / "merged.ply"));
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the merged mesh differs from the whole-mesh run";
}

}  // namespace

#ifndef BMD_TILE_LONG

TEST(CliTile, TiledRunThroughGnuParallelIsBitIdentical) {
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian: parallel)";
  const fs::path dir = test::scratch_dir("cli_tile_bits");
  expect_tiled_equals_whole(test::asset_path("fandisk-noisy.obj"), 3, "--iterations 2 --sigma-c-edges 1.5", dir);
}

// The cut reads the input as arrays unless the Mesh differs from them or
// the options need it: a face the loader puts on copied corners (a fin on
// an edge of two faces) and --estimate-at take the Mesh path, still with
// the whole-mesh run's bits.
TEST(CliTile, NonManifoldInputAndEstimateAtAreBitIdenticalToo) {
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian: parallel)";
  const fs::path dir = test::scratch_dir("cli_tile_mesh_path");
  Mesh m = test::noisy(test::icosphere(4), 0.3);
  save_mesh(m, dir / "sphere.obj");
  const Vec3 tip = (m.point(Mesh::VertexHandle(0)) + m.point(Mesh::VertexHandle(1))) * 0.5 + Vec3(0, 0, 0.05);
  test::write_text(dir / "fin.obj", test::read_text(dir / "sphere.obj") + "v " + std::to_string(tip[0]) + " " +
                                        std::to_string(tip[1]) + " " + std::to_string(tip[2]) + "\nf 1 2 " +
                                        std::to_string(m.n_vertices() + 1) + "\n");
  LoadReport rep;
  load_mesh(dir / "fin.obj", &rep);
  ASSERT_EQ(rep.faces_on_split_vertices, 1u);
  fs::create_directories(dir / "fin");
  fs::create_directories(dir / "estimate");
  expect_tiled_equals_whole(dir / "fin.obj", 3, "--iterations 2 --sigma-c-edges 1.5", dir / "fin");
  expect_tiled_equals_whole(test::asset_path("fandisk-noisy.obj"), 3, "--iterations 2 --estimate-at 100 --radius-edges 3",
                            dir / "estimate");
}

// A region is cut with the tiles: its weights come from the whole mesh (the
// border is geodesic over it), so the tiled run is bmd denoise --region's.
TEST(CliTile, ARegionIsCutWithTheTilesBitIdentically) {
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian: parallel)";
  const fs::path dir = test::scratch_dir("cli_tile_region");
  fs::create_directories(dir / "sphere");
  fs::create_directories(dir / "protect");
  expect_tiled_equals_whole(test::asset_path("fandisk-noisy.obj"), 3,
                            "--iterations 2 --region-sphere 2.5,15,-1.3,1.5 --region-border 2", dir / "sphere");
  expect_tiled_equals_whole(test::asset_path("fandisk-noisy.obj"), 3,
                            "--iterations 2 --region-sphere 2.5,15,-1.3,1.5 --protect", dir / "protect");
  // And it is a region: beyond the sphere and its border (2 mean edges,
  // under 0.3 here), every vertex has the input's position.
  const Mesh in = load_mesh(test::asset_path("fandisk-noisy.obj")), out = load_mesh(dir / "sphere" / "merged.ply");
  std::size_t far = 0, kept = 0, moved = 0;
  for (auto v : in.vertices()) {
    const double d = (in.point(v) - Vec3(2.5, 15, -1.3)).norm();
    if (d > 1.8) ++far, kept += in.point(v) == out.point(v);
    if (d < 1.2) moved += in.point(v) != out.point(v);
  }
  EXPECT_GT(far, 1000u);
  EXPECT_EQ(kept, far);
  EXPECT_GT(moved, 100u);
}

TEST(CliTile, JobsRunWithXargsToo) {
  const fs::path dir = test::scratch_dir("cli_tile_xargs");
  const fs::path in = test::asset_path("fandisk-noisy.obj");
  ASSERT_EQ(bmd_cli("denoise " + q(in) + " -o " + q(dir / "whole.obj") + " --iterations 2 --normal-rings 2", dir).code, 0);
  ASSERT_EQ(bmd_cli("tile " + q(in) + " --tiles 2 --for '--iterations 2 --normal-rings 2' -o " + q(dir / "cut"), dir).code, 0);
  auto jobs = sh("xargs -P 2 -I{} sh -c {} < " + q(dir / "cut" / "jobs.txt"), dir);
  ASSERT_EQ(jobs.code, 0) << jobs.err;
  ASSERT_EQ(bmd_cli("merge " + q(dir / "cut") + " -o " + q(dir / "merged.obj"), dir).code, 0);
  EXPECT_EQ(without_comments(test::read_text(dir / "whole.obj")), without_comments(test::read_text(dir / "merged.obj")));
}

TEST(CliTile, RefusesOptionsThatCannotRunTiled) {
  const fs::path dir = test::scratch_dir("cli_tile_refuse");
  const fs::path in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--preserve-volume' -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "bmd: error: --preserve-volume cannot run tiled: every step rescales by the volume of the whole mesh, "
            "which no tile holds; run `bmd denoise` on the whole mesh\n");
  r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--adaptive' -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--adaptive cannot run tiled"), std::string::npos) << r.err;
  r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--method jones' -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bmd: error: --for \"--method jones\": "), std::string::npos) << r.err;
  // A denoise option tiles do not take, and a typo, each said by name.
  r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--report r.csv' -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --for \"--report r.csv\": --report is an option of bmd denoise that "
                   "a tiled run does not take (it runs the bilateral filter on the whole mesh); run bmd denoise for "
                   "it\n");
  r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--itrations 2' -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --for \"--itrations 2\": unknown option '--itrations' (did you mean --iterations?)\n");
  r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--iterations 2' --halo 0.01 -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bmd: error: halo 0.010000 is smaller than the "), std::string::npos) << r.err;
  // NaN passes CLI11's own number checks; bmd's refuse it in every numeric option.
  for (const char* opt : {"--halo", "--halo-edges"}) {
    r = bmd_cli("tile " + q(in) + " --tiles 2 --for '--iterations 2' " + opt + " nan -o " + q(dir / "cut"), dir);
    EXPECT_EQ(r.code, 2) << opt;
    EXPECT_EQ(r.err, std::string(opt) + ": must be a finite number > 0 (got 'nan')\nRun with --help for more information.\n");
  }
  r = bmd_cli("tile " + q(in) + " --tiles 2 -o " + q(dir / "cut"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: cutting a mesh needs --tiles N, --for \"OPTIONS\" and -o DIR\n");
  EXPECT_FALSE(fs::exists(dir / "cut" / "manifest.json"));
}

// Tile files swapped or damaged are found by their tile index and checksum,
// and named; nothing is written.
TEST(CliTile, MergeRefusesSwappedOrDamagedTileFiles) {
  const fs::path dir = test::scratch_dir("cli_tile_merge_swapped");
  const fs::path in = test::asset_path("fandisk-noisy.obj");
  const fs::path cut = dir / "c", out = dir / "out.ply";
  ASSERT_EQ(bmd_cli("tile " + q(in) + " --tiles 2 --for '--iterations 1' -o " + q(cut), dir).code, 0);
  ASSERT_EQ(sh("sh " + q(cut / "jobs.txt"), dir).code, 0);
  ASSERT_EQ(bmd_cli("merge " + q(cut) + " -o " + q(out), dir).code, 0);
  fs::remove(out);
  // The two .ids files swapped.
  const fs::path a = cut / "tile-000.ids", b = cut / "tile-001.ids", t = cut / "swap";
  fs::rename(a, t), fs::rename(b, a), fs::rename(t, b);
  auto r = bmd_cli("merge " + q(cut) + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + a.string() + ": holds the ids of tile 1, not of tile 0\n");
  EXPECT_FALSE(fs::exists(out));
  fs::rename(a, t), fs::rename(b, a), fs::rename(t, b);
  // More threads than the machine has are capped, and the run says so.
  const unsigned hw = std::thread::hardware_concurrency();
  if (hw > 0 && hw < 20000) {
    auto t0 = bmd_cli("tile " + q(cut) + " --run 0 --threads 20000", dir);
    EXPECT_EQ(t0.code, 0) << t0.err;
    EXPECT_NE(t0.err.find("bmd: note: --threads 20000 capped at " + std::to_string(hw)), std::string::npos) << t0.err;
  }
  // One byte of a result flipped.
  const fs::path res = cut / "tile-001.result.bin";
  std::string bytes = test::read_text(res);
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x10);
  test::write_text(res, bytes);
  r = bmd_cli("merge " + q(cut) + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + res.string() +
                       ": is damaged: its checksum does not match its contents (run that tile's job again)\n");
  EXPECT_FALSE(fs::exists(out));
  // A NaN in a well-formed result is the tile job's failure, not the output's.
  ASSERT_EQ(bmd_cli("tile " + q(cut) + " --run 1", dir).code, 0);  // the job again replaces its result
  const tile::Manifest m = tile::read_manifest(cut);
  std::vector<Vec3> core = tile::read_result(res, m.cut_id, 1, m.tiles[1].core);
  core[3][1] = std::nan("");
  tile::write_result(res, m.cut_id, 1, core, true);
  r = bmd_cli("merge " + q(cut) + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + res.string() + ": core vertex 3 of tile 1 is not finite: that tile's job went "
                       "wrong (run `bmd tile " + cut.string() + " --run 1` again)\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliTile, MergeRefusesMissingFailedAndForeignTilesWithNoOutput) {
  const fs::path dir = test::scratch_dir("cli_tile_merge_bad");
  const fs::path in = test::asset_path("fandisk-noisy.obj");
  ASSERT_EQ(bmd_cli("tile " + q(in) + " --tiles 3 --for '--iterations 2' -o " + q(dir / "a"), dir).code, 0);
  // Tiles 0 and 2 only.
  auto jobs = sh("sed -n '1p;3p' " + q(dir / "a" / "jobs.txt") + " | sh", dir);
  ASSERT_EQ(jobs.code, 0) << jobs.err;
  const fs::path out = dir / "out.ply";
  auto r = bmd_cli("merge " + q(dir / "a") + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + (dir / "a" / "tile-001.result.json").string() +
                       ": tile 1 has no result: its job has not run or failed (run `bmd tile " + (dir / "a").string() +
                       " --run 1`)\n");
  EXPECT_FALSE(fs::exists(out));

  // A tile whose proof failed (its result says so).
  ASSERT_EQ(bmd_cli("tile " + q(dir / "a") + " --run 1", dir).code, 0);
  const fs::path rj = dir / "a" / "tile-001.result.json";
  std::string text = test::read_text(rj);
  const auto at = text.find("\"proven\": ");
  ASSERT_NE(at, std::string::npos);
  const std::string failed = text.substr(0, at) + "\"proven\": 7,\n" + text.substr(text.find('\n', at) + 1);
  test::write_text(rj, failed);
  r = bmd_cli("merge " + q(dir / "a") + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tile 1 failed: its halo "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is too small for these options"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  // A tile of another source copied in.
  const fs::path other = dir / "other.obj";
  fs::copy_file(test::asset_path("fandisk-clean.obj"), other);
  ASSERT_EQ(bmd_cli("tile " + q(other) + " --tiles 3 --for '--iterations 2' -o " + q(dir / "b"), dir).code, 0);
  ASSERT_EQ(bmd_cli("tile " + q(dir / "b") + " --run 1", dir).code, 0);
  fs::copy_file(dir / "b" / "tile-001.result.json", rj, fs::copy_options::overwrite_existing);
  r = bmd_cli("merge " + q(dir / "a") + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tile 1 is of another cut (source " + other.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tiles of different sources or options never merge"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  // Not a cut at all.
  r = bmd_cli("merge " + q(dir) + " -o " + q(out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + (dir / "manifest.json").string() +
                       ": no manifest here: not a directory written by `bmd tile`\n");
}

#else

// Tiling at the size it is for: ~557K vertices (the bunny Loop-subdivided twice, noisy
// as bmd-bench makes it), 8 tiles through GNU parallel, 3 iterations.
TEST(CliTileLong, BunnyIn8TilesThroughGnuParallelIsBitIdentical) {
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian: parallel)";
  const fs::path dir = test::scratch_dir("cli_tile_long");
  Mesh m = load_mesh(test::data_path("stanford-bunny.obj"));
  m.request_vertex_status();  // deleting needs the flags, which bmd::Mesh does not carry
  m.request_edge_status();
  m.request_face_status();
  for (auto v : m.vertices())
    if (m.is_isolated(v)) m.delete_vertex(v, false);
  m.garbage_collection();
  OpenMesh::Subdivider::Uniform::LoopT<Mesh, double> loop;
  loop.attach(m);
  loop(2);
  loop.detach();
  NoiseParams np;
  np.sigma = 0.2;
  np.seed = 2003;
  add_noise(m, np);
  ASSERT_GT(m.n_vertices(), 550000u);
  save_mesh(m, dir / "bunny-sub2.ply");
  expect_tiled_equals_whole(dir / "bunny-sub2.ply", 8, "--iterations 3", dir);
}

#endif
