// Runs the real `bmd` binary as a user would and checks its output, exit codes
// and files.
#include "core/filter/bilateral.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <cmath>
#include <iterator>
#include <string>
#include <thread>
#include <utility>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

using test::Run;

Run bmd_cli(const std::string& args, const fs::path& dir) { return test::run_shell(std::string(BMD_CLI) + " " + args, dir); }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string printed(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

double value_of(const std::string& text, const std::string& key) {
  auto pos = text.find(key + "=");
  if (pos == std::string::npos) return NAN;
  return std::stod(text.substr(pos + key.size() + 1));
}

}  // namespace

TEST(Cli, VersionAndHelp) {
  auto dir = test::scratch_dir("cli-version");
  auto r = bmd_cli("--version", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "bmd " BMD_PROJECT_VERSION "\n");  // the project version, exactly
  r = bmd_cli("denoise --help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--sigma-c-edges"), std::string::npos);
  EXPECT_NE(r.out.find("--estimate-at"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  auto dir = test::scratch_dir("cli-usage");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --bogus", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: unknown option '--bogus'\nRun with --help for more information.\n");
  // A near miss is named with the option it resembles, not with CLI11's leftovers in reverse.
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --itrations 2", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: unknown option '--itrations' (did you mean --iterations?)\nRun with --help for more information.\n");
  r = bmd_cli("sweep " + q(in) + " --sigma-s-edge 0.2,0.3", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: unknown option '--sigma-s-edge' (did you mean --sigma-s-edges?)\nRun with --help for more information.\n");
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --sigma-c 1 --sigma-c-edges 1", dir);
  EXPECT_EQ(r.code, 2);
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --estimate-at 3", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("needs --radius or --radius-edges"), std::string::npos);
  r = bmd_cli("estimate " + q(in) + " --vertex 999999 --radius 1", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: vertex 999999 out of range (mesh has 6475 vertices)\n");
  EXPECT_FALSE(fs::exists(dir / "o.obj"));
}

TEST(Cli, InfoOnRealMeshes) {
  auto dir = test::scratch_dir("cli-info");
  auto r = bmd_cli("info " + q(test::data_path("stanford-bunny.obj")), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("vertices: 35947 (1113 unreferenced)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faces: 69451\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("boundary loops closed virtually"), std::string::npos) << r.out;
  r = bmd_cli("info " + q(test::data_path("fandisk.obj")), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("boundary loops: 0 (0 boundary edges)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("non-manifold: 0 faces kept on 0 split vertices\n"), std::string::npos) << r.out;
  // The clean Fandisk shows no noise; the benchmark's noisy one about 0.29
  // mean edges (its noise: 0.3 mean edges of the clean mesh).
  EXPECT_NE(r.out.find("noise level: 0 (0 mean edges"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("self-intersections: 0 crossing face pairs\n"), std::string::npos) << r.out;
  // No noise: the jitter is the mesh's own sampling, and --auto has nothing
  // to choose against, so the line says nothing of it.
  EXPECT_NE(r.out.find("jitter within the surface: 0.00553514 (0.05108 mean edges)\n"), std::string::npos) << r.out;
  // Above its face limit the count is left out, and the report says so and
  // how to have it; the rest of the report is the same.
  auto limited = bmd_cli("info " + q(test::data_path("fandisk.obj")) + " --self-intersections-max-faces 12945", dir);
  ASSERT_EQ(limited.code, 0) << limited.err;
  const std::string counted = "self-intersections: 0 crossing face pairs\n";
  const std::string skipped = "self-intersections: not counted (12946 faces, more than --self-intersections-max-faces 12945)\n";
  ASSERT_NE(limited.out.find(skipped), std::string::npos) << limited.out;
  EXPECT_EQ(limited.out.replace(limited.out.find(skipped), skipped.size(), counted), r.out);
  limited = bmd_cli("info " + q(test::data_path("fandisk.obj")) + " --self-intersections-max-faces 12946", dir);
  EXPECT_EQ(limited.out, r.out);
  limited = bmd_cli("info " + q(test::data_path("fandisk.obj")) + " --self-intersections-max-faces -1", dir);
  EXPECT_EQ(limited.code, 2);
  EXPECT_EQ(limited.err, "--self-intersections-max-faces: must be >= 0 (got -1)\nRun with --help for more information.\n");
  r = bmd_cli("info " + q(test::data_path("benchmark/Fandisk0.3/Noisy.obj")), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto at = r.out.find("noise level: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double edges = std::stod(r.out.substr(r.out.find('(', at) + 1));
  EXPECT_NEAR(edges, 0.29, 0.02) << r.out;
}

TEST(Cli, EstimateMatchesLibrary) {
  auto dir = test::scratch_dir("cli-estimate");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("estimate " + q(in) + " --vertex 2220 --radius 0.2", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  auto e = estimate_parameters(load_mesh(in), 2220, 0.2);
  EXPECT_EQ(value_of(r.out, "sigma_c"), 0.2);
  EXPECT_EQ(value_of(r.out, "rho"), 0.4);
  EXPECT_EQ(value_of(r.out, "sigma_s"), e.sigma_s);  // printed with 17 digits: exact
  EXPECT_EQ(value_of(r.out, "neighbours"), static_cast<double>(e.neighbours));
}

TEST(Cli, DenoiseThenMetricsOnFandisk) {
  auto dir = test::scratch_dir("cli-denoise");
  auto in = test::asset_path("fandisk-noisy.obj"), clean = test::asset_path("fandisk-clean.obj");
  auto out = dir / "result.ply";
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(out) +
                       " --estimate-at 2220 --radius-edges 1.5 --iterations 3 --preserve-volume",
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("estimated at vertex 2220"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iteration 3:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote " + out.string()), std::string::npos);
  r = bmd_cli("metrics " + q(out) + " --reference " + q(clean) + " --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(r.out.front(), '{');
  auto theta = std::stod(r.out.substr(r.out.find("\"theta_deg\":") + 12));
  auto ratio = std::stod(r.out.substr(r.out.find("\"volume_ratio\":") + 15));
  EXPECT_LT(theta, 12.0);
  EXPECT_NEAR(ratio, 1.0, 0.01);
  r = bmd_cli("metrics " + q(in) + " --reference " + q(clean), dir);
  EXPECT_NEAR(value_of(r.out, "theta_deg"), 28.42, 0.01);
}

TEST(Cli, NeverOverwritesWithoutAsking) {
  auto dir = test::scratch_dir("cli-overwrite");
  auto in = dir / "in.obj";
  fs::copy_file(test::asset_path("fandisk-noisy.obj"), in);
  const std::string original = test::read_text(in);
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(in), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + in.string() + ": file exists (use --overwrite to replace it)\n");
  EXPECT_EQ(test::read_text(in), original);
  r = bmd_cli("denoise " + q(in) + " -o " + q(in) + " --overwrite --iterations 1", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(test::read_text(in), original);
  int files = 0;
  for (auto& e : fs::directory_iterator(dir)) (void)e, ++files;
  EXPECT_EQ(files, 1);  // no temporary left behind
}

TEST(Cli, BadInputNamesTheFileAndWritesNothing) {
  auto dir = test::scratch_dir("cli-bad");
  auto bad = dir / "bad.obj";
  test::write_text(bad, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  auto r = bmd_cli("denoise " + q(bad) + " -o " + q(dir / "out.obj"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("bmd: error: " + bad.string() + ": ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.obj"));
  r = bmd_cli("info " + q(dir / "missing.ply"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find((dir / "missing.ply").string()), std::string::npos);
  r = bmd_cli("denoise " + q(test::asset_path("fandisk-noisy.obj")) + " -o " + q(dir / "out.xyz"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown mesh format"), std::string::npos) << r.err;
  r = bmd_cli("metrics " + q(test::asset_path("fandisk-noisy.obj")) + " --reference " +
                  q(test::data_path("spot.obj")), dir);
  EXPECT_EQ(r.code, 1);
  // A user must see which two files disagree, and by how much.
  EXPECT_EQ(r.err, "bmd: error: " + test::asset_path("fandisk-noisy.obj").string() + " against the reference " +
                       test::data_path("spot.obj").string() +
                       ": meshes differ in size: result has 6475 vertices / 12946 faces, reference has 2930 / 5856\n");
}

TEST(Cli, ThreadCountDoesNotChangeOutputBytes) {
  auto dir = test::scratch_dir("cli-threads");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r1 = bmd_cli("denoise " + q(in) + " -o " + q(dir / "t1.ply") + " --threads 1 --neighborhood ball", dir);
  auto r2 = bmd_cli("denoise " + q(in) + " -o " + q(dir / "t2.ply") + " --threads 2 --neighborhood ball", dir);
  ASSERT_EQ(r1.code, 0) << r1.err;
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(test::read_text(dir / "t1.ply"), test::read_text(dir / "t2.ply"));
  // Same report apart from the file name on the last line.
  EXPECT_EQ(r1.out.substr(0, r1.out.rfind("wrote ")), r2.out.substr(0, r2.out.rfind("wrote ")));
  EXPECT_NE(r1.out.find("iteration 3:"), std::string::npos);
}

// The jitter line says which way --auto's score will add its noise: in
// every direction for noise in random directions, along the normals for
// noise along them (the same level and seed).
TEST(Cli, InfoTellsNoiseInEveryDirectionFromNoiseAlongTheNormals) {
  auto dir = test::scratch_dir("cli-info-jitter");
  auto in = test::data_path("fandisk.obj");
  for (const char* direction : {"normal", "random"}) {
    const auto noisy = dir / (std::string(direction) + ".obj");
    auto n = bmd_cli("noise " + q(in) + " -o " + q(noisy) + " --sigma-edges 0.3 --seed 6 --direction " + direction, dir);
    ASSERT_EQ(n.code, 0) << n.err;
    auto r = bmd_cli("info " + q(noisy), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto at = r.out.find("jitter within the surface: ");
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    const std::string expected = std::string(": --auto scores with noise ") +
                                 (std::string(direction) == "random" ? "in every direction" : "along the normals");
    EXPECT_EQ(line.substr(line.size() - expected.size()), expected) << line;
  }
}

TEST(Cli, NoiseIsSeeded) {
  auto dir = test::scratch_dir("cli-noise");
  auto in = test::data_path("fandisk.obj");
  auto a = bmd_cli("noise " + q(in) + " -o " + q(dir / "a.obj") + " --sigma-edges 0.3 --seed 5", dir);
  auto b = bmd_cli("noise " + q(in) + " -o " + q(dir / "b.obj") + " --sigma-edges 0.3 --seed 5", dir);
  auto c = bmd_cli("noise " + q(in) + " -o " + q(dir / "c.obj") + " --sigma-edges 0.3 --seed 6 --direction random", dir);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(test::read_text(dir / "a.obj"), test::read_text(dir / "b.obj"));
  EXPECT_NE(test::read_text(dir / "a.obj"), test::read_text(dir / "c.obj"));
  auto r = bmd_cli("metrics " + q(dir / "a.obj") + " --reference " + q(in), dir);
  EXPECT_GT(value_of(r.out, "theta_deg"), 5.0);
  r = bmd_cli("noise " + q(in) + " -o " + q(dir / "d.obj"), dir);
  EXPECT_EQ(r.code, 2);
}

TEST(Cli, AsciiFlagWritesTextPly) {
  auto dir = test::scratch_dir("cli-ascii");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("noise " + q(in) + " -o " + q(dir / "a.ply") + " --sigma-edges 0.1 --ascii", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(test::read_text(dir / "a.ply").rfind("ply\nformat ascii 1.0\n", 0), 0u);
  r = bmd_cli("noise " + q(in) + " -o " + q(dir / "b.ply") + " --sigma-edges 0.1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(test::read_text(dir / "b.ply").rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_EQ(load_mesh(dir / "a.ply").n_vertices(), load_mesh(dir / "b.ply").n_vertices());
}

// Hardening: bad geometry and bad numbers through the real binary.

#include <sys/stat.h>  // mkfifo

TEST(Cli, NonFiniteInputIsRefusedWithTheLine) {
  auto dir = test::scratch_dir("cli-nan");
  auto bad = dir / "nan.obj";
  test::write_text(bad, "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  for (const std::string& cmd : {"info " + q(bad), "denoise " + q(bad) + " -o " + q(dir / "o.ply"),
                                 "noise " + q(bad) + " -o " + q(dir / "o.ply") + " --sigma-edges 0.1",
                                 "estimate " + q(bad) + " --vertex 0 --radius 1"}) {
    auto r = bmd_cli(cmd, dir);
    EXPECT_EQ(r.code, 1) << cmd;
    EXPECT_EQ(r.err, "bmd: error: " + bad.string() + ": line 3: vertex 2: coordinate is not finite (nan)\n") << cmd;
  }
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}

TEST(Cli, DegenerateAndNonManifoldMeshDenoisesToFiniteOutput) {
  auto dir = test::scratch_dir("cli-degenerate");
  auto in = dir / "bad.obj";
  // Two triangles, a zero-area one, a fin on edge (1, 2), a duplicate of vertex
  // 0 and an isolated vertex.
  test::write_text(in,
                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.2\nv 2 2 0\nv 0.5 0.5 1\nv 0 0 0\nv 9 9 9\n"
                   "f 1 2 3\nf 2 4 3\nf 2 3 2\nf 2 3 6\nf 7 2 5\n");
  auto r = bmd_cli("info " + q(in), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // Vertex 8 is isolated; vertex 6 only in the fin, which went onto copies;
  // vertex 7 is welded to vertex 1 (the same point), so its face goes onto
  // copies too.
  EXPECT_NE(r.out.find("vertices: 17 (4 unreferenced)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("non-manifold: 3 faces kept on 9 split vertices\n"), std::string::npos) << r.out;
  auto out = dir / "out.obj";
  r = bmd_cli("denoise " + q(in) + " -o " + q(out) + " --iterations 10", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // The file's 8 vertices come back, copies merged (load throws on a NaN / Inf coordinate).
  FileAttributes a;
  LoadOptions o;
  o.attributes = &a;
  Mesh m = load_mesh(out, nullptr, o);
  EXPECT_EQ(a.file_vertices, 8u);
  EXPECT_EQ(m.n_vertices(), 17u);
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "ad.ply") + " --adaptive --iterations 10", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(load_mesh(dir / "ad.ply").n_vertices(), 17u);
  r = bmd_cli("metrics " + q(out) + " --reference " + q(dir / "ad.ply") + " --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
  // The isolated vertex has no tangent plane.
  r = bmd_cli("estimate " + q(in) + " --vertex 7 --radius 1", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, in.string() + ": 3 non-manifold faces kept on 9 split vertices\n"
                   "bmd: error: vertex 7 belongs to no face: it has no tangent plane\n");
}

TEST(Cli, MeshWithoutEdgeLengthRefusesEdgeUnits) {
  auto dir = test::scratch_dir("cli-no-edge");
  auto in = dir / "points.obj";
  test::write_text(in, "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n");  // a face collapsed to a point
  // The file, and only options that apply: a fix the user can act on.
  const std::string msg = "bmd: error: " + in.string() +
                          ": the mesh has no edge of non-zero length, so parameters in mean edge lengths are "
                          "undefined: give them in model units (";
  const std::pair<std::string, std::string> cases[] = {
      {"denoise " + q(in) + " -o " + q(dir / "o.obj"), "--sigma-c, --sigma-s"},
      {"denoise " + q(in) + " -o " + q(dir / "o.obj") + " --sigma-c 1", "--sigma-s"},
      {"denoise " + q(in) + " -o " + q(dir / "o.obj") + " --sigma-c 1 --sigma-s-edges 1", "--sigma-s"},
      {"denoise " + q(in) + " -o " + q(dir / "o.obj") + " --estimate-at 0 --radius-edges 1", "--radius"},
      {"estimate " + q(in) + " --vertex 0 --radius-edges 2", "--radius"}};
  for (const auto& [args, options] : cases) {
    auto r = bmd_cli(args, dir);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_EQ(r.err, msg + options + ")\n") << args;
  }
  // A comparison method with lengths only in mean edges says so.
  auto jr = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --method jones", dir);
  EXPECT_EQ(jr.code, 1);
  EXPECT_EQ(jr.err, "bmd: error: " + in.string() +
                        ": the mesh has no edge of non-zero length, and --method jones measures its lengths in mean "
                        "edges\n");
  auto cloud = dir / "cloud.obj";  // points only, no face at all
  test::write_text(cloud, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  auto c = bmd_cli("denoise " + q(cloud) + " -o " + q(dir / "o.obj"), dir);
  EXPECT_EQ(c.code, 1);
  EXPECT_EQ(c.err, "bmd: error: " + cloud.string() +
                       ": the file has no faces (a point cloud?): the filter needs a surface\n");
  EXPECT_FALSE(fs::exists(dir / "o.obj"));
  // In model units it runs (nothing can move) and writes a finite mesh.
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --sigma-c 1 --sigma-s 0.5", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(load_mesh(dir / "o.obj").n_vertices(), 3u);
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "a.obj") + " --adaptive", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  r = bmd_cli("estimate " + q(in) + " --vertex 0 --radius 1", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: vertex 0 has a degenerate normal (zero-area faces)\n");
}

TEST(Cli, MtllibIsNotFollowed) {
  auto dir = test::scratch_dir("cli-mtllib");
  ASSERT_EQ(::mkfifo((dir / "evil.mtl").c_str(), 0600), 0);
  auto in = dir / "m.obj";
  test::write_text(in, "mtllib evil.mtl\nmtllib /etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  // `timeout` ends a bmd that blocked opening the FIFO (exit 124).
  std::string cmd = "timeout 20 " + std::string(BMD_CLI) + " info " + q(in) + " >/dev/null 2>&1 </dev/null";
  int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  auto r = bmd_cli("info " + q(in), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("note: materials kept as named (the material library is not opened)\n"), std::string::npos) << r.out;
}

// A range error names the bound, not the largest double.
TEST(Cli, RangeErrorsSayTheBound) {
  auto dir = test::scratch_dir("cli-range");
  const std::string in = q(test::asset_path("fandisk-noisy.obj")), out = " -o " + q(dir / "o.ply");
  const std::string help = "Run with --help for more information.\n";
  const std::pair<std::string, std::string> cases[] = {
      {"denoise " + in + out + " --sigma-c -1", "--sigma-c: must be > 0 (got -1)\n"},
      {"denoise " + in + out + " --sigma-c 0", "--sigma-c: must be > 0 (got 0)\n"},
      {"denoise " + in + out + " --sigma-s-edges inf", "--sigma-s-edges: must be a finite number > 0 (got 'inf')\n"},
      {"denoise " + in + out + " --rho nan", "--rho: must be a finite number > 0 (got 'nan')\n"},
      {"denoise " + in + out + " --iterations -1", "--iterations: must be >= 0 (got -1)\n"},
      {"denoise " + in + out + " --threads -2", "--threads: must be >= 0 (got -2)\n"},
      {"estimate " + in + " --vertex 1 --radius -0.5", "--radius: must be > 0 (got -0.5)\n"},
      {"estimate " + in + " --vertex x --radius 1", "--vertex: must be a finite number >= 0 (got 'x')\n"},
      {"noise " + in + out + " --sigma-edges -1", "--sigma-edges: must be >= 0 (got -1)\n"},
  };
  for (const auto& [args, msg] : cases) {
    auto r = bmd_cli(args, dir);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, msg + help) << args;
  }
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}

// More threads than the machine has are capped, and said so.
TEST(Cli, ThreadsAboveTheHardwareAreCapped) {
  const unsigned hw = std::thread::hardware_concurrency();
  if (hw == 0 || hw >= 100000) GTEST_SKIP() << "hardware thread count unknown or huge: " << hw;
  auto dir = test::scratch_dir("cli-threads-cap");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "many.ply") + " --threads 100000 --iterations 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "bmd: note: --threads 100000 capped at " + std::to_string(hw) +
                       ", the hardware threads of this machine (the result is the same for any count)\n");
  auto one = bmd_cli("denoise " + q(in) + " -o " + q(dir / "one.ply") + " --threads 1 --iterations 1", dir);
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(one.err, "");
  EXPECT_EQ(test::read_text(dir / "many.ply"), test::read_text(dir / "one.ply"));
}

TEST(Cli, MetricsOnOtherConnectivityNamesBothFiles) {
  auto dir = test::scratch_dir("cli-metrics-conn");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  test::write_text(dir / "a.obj", v + "f 1 2 3\nf 2 4 3\n");
  test::write_text(dir / "b.obj", v + "f 1 2 4\nf 1 4 3\n");
  auto r = bmd_cli("metrics " + q(dir / "a.obj") + " --reference " + q(dir / "b.obj"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bmd: error: " + (dir / "a.obj").string() + " against the reference " + (dir / "b.obj").string() +
                       ": meshes differ in connectivity: face 0 has other vertices in the reference\n");
}

// A radius that reaches no neighbour says which would.
TEST(Cli, EstimateRadiusTooSmallSaysWhatReaches) {
  auto dir = test::scratch_dir("cli-estimate-radius");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto e = estimate_parameters(load_mesh(in), 2220, 0.001);
  ASSERT_EQ(e.neighbours, 1u);
  const std::string msg = "bmd: error: no vertex but the centre lies within radius 0.001 of vertex 2220: its nearest "
                          "neighbour lies 0.0536356 away, so the radius must exceed that\n";
  for (const std::string& args : {"estimate " + q(in) + " --vertex 2220 --radius 0.001",
                                  "denoise " + q(in) + " -o " + q(dir / "o.ply") + " --estimate-at 2220 --radius 0.001"}) {
    auto r = bmd_cli(args, dir);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, msg) << args;
  }
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
  // Just above it the estimate works, with a warning: two vertices are few.
  auto r = bmd_cli("estimate " + q(in) + " --vertex 2220 --radius 0.0537", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(value_of(r.out, "neighbours"), 2.0);
  EXPECT_EQ(r.err, "bmd: warning: the estimate rests on only 2 vertices within radius 0.0537 of vertex 2220; with "
                   "fewer than 8, sigma_s is unsteady: a larger radius steadies it\n");
  r = bmd_cli("estimate " + q(in) + " --vertex 2220 --radius 0.2", dir);  // 13 vertices: no warning
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // A flat patch: every offset is 0, so the estimate cannot be used as sigma_s.
  auto flat = dir / "flat.obj";
  test::write_text(flat, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  r = bmd_cli("denoise " + q(flat) + " -o " + q(dir / "o.ply") + " --estimate-at 0 --radius 1.5", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: the 4 vertices within radius 1.5 of vertex 0 all lie in its tangent plane, so "
                   "sigma_s would be 0: pick a noisy region or give --sigma-s\n");
  r = bmd_cli("denoise " + q(flat) + " -o " + q(dir / "o.ply") + " --estimate-at 0 --radius 1.5 --sigma-s 0.1", dir);
  EXPECT_EQ(r.code, 0) << r.err;
}

// Any finite scale. Fandisk scaled by 2^k (exact) must give
// the same result scaled by 2^k as at its own scale: at 1e160 the defaults were
// "sigma_c ... (got inf)", at 1e80 and 1e-100 every vertex stayed "fixed", at
// 1e-200 "no edge of non-zero length". Powers of two keep the comparison exact.
TEST(Cli, AnyFiniteScaleGivesTheScaledResult) {
  auto dir = test::scratch_dir("cli-scale");
  const Mesh base = load_mesh(test::asset_path("fandisk-noisy.obj"));
  save_mesh(base, dir / "k0.ply");
  const std::string opts[] = {"--iterations 2 --preserve-volume", "--adaptive --iterations 1",
                              "--neighbourhood ball --iterations 1", "--estimate-at 2220 --radius-edges 1.5 --iterations 1"};
  // The frame line: the largest |coordinate| and the power of two applied.
  const std::pair<int, std::string> scales[] = {
      {532, "frame: coordinates up to 2.51647e+161, computed scaled by 2^-537 (exact); all figures in model units\n"},
      {270, "frame: coordinates up to 3.39572e+82, computed scaled by 2^-275 (exact); all figures in model units\n"},
      {-335, "frame: coordinates up to 2.55732e-100, computed scaled by 2^330 (exact); all figures in model units\n"},
      {-665, "frame: coordinates up to 1.16919e-199, computed scaled by 2^660 (exact); all figures in model units\n"}};
  auto moved_fixed = [](const std::string& out) {  // "moved 6475, fixed 0" of iteration 1
    const auto b = out.find("moved "), e = out.find(", mean neighbours");
    return b < e && e != std::string::npos ? out.substr(b, e - b) : "(none)";
  };
  auto scaled = [](Mesh m, int k) {
    std::vector<Vec3> p = positions(m);
    for (Vec3& x : p)
      for (int c = 0; c < 3; ++c) x[c] = std::ldexp(x[c], k);
    set_positions(m, p);
    return m;
  };
  for (std::size_t o = 0; o < std::size(opts); ++o) {
    auto ref = bmd_cli("denoise " + q(dir / "k0.ply") + " -o " + q(dir / ("r" + std::to_string(o) + ".ply")) + " " +
                           opts[o], dir);
    ASSERT_EQ(ref.code, 0) << ref.err;
    EXPECT_EQ(ref.out.find("frame:"), std::string::npos);  // at its own scale the mesh is not touched
    const Mesh expect = load_mesh(dir / ("r" + std::to_string(o) + ".ply"));
    for (const auto& [k, frame] : scales) {
      const std::string tag = std::to_string(k) + "-" + std::to_string(o);
      if (o == 0) save_mesh(scaled(base, k), dir / ("k" + std::to_string(k) + ".ply"));
      auto r = bmd_cli("denoise " + q(dir / ("k" + std::to_string(k) + ".ply")) + " -o " + q(dir / (tag + ".ply")) +
                           " " + opts[o], dir);
      ASSERT_EQ(r.code, 0) << opts[o] << " at 2^" << k << ": " << r.err;
      EXPECT_EQ(r.out.rfind(frame, 0), 0u) << r.out;
      EXPECT_EQ(moved_fixed(r.out), moved_fixed(ref.out)) << r.out;  // not all "fixed"
      const Mesh got = load_mesh(dir / (tag + ".ply"));
      ASSERT_EQ(got.n_vertices(), expect.n_vertices());
      EXPECT_EQ(positions_hash(scaled(expect, k)), positions_hash(got)) << opts[o] << " at 2^" << k;
    }
  }
  // Model-unit options are scaled into the frame and printed back.
  const double sc = std::ldexp(0.1, -665), ss = std::ldexp(0.03, -665);
  auto r = bmd_cli("denoise " + q(dir / "k-665.ply") + " -o " + q(dir / "m.ply") + " --iterations 1 --sigma-c " +
                       printed("%.17g", sc) + " --sigma-s " + printed("%.17g", ss), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("parameters: sigma_c=" + printed("%g", sc) + " sigma_s=" + printed("%g", ss) +
                       " rho=" + printed("%g", 2 * sc)), std::string::npos) << r.out;
  // 20.2834 (fandisk's volume) * 2^-1995 lies beyond double's range, and is printed.
  EXPECT_NE(r.out.find("volume: 5.65326e-600 -> "), std::string::npos) << r.out;
  r = bmd_cli("estimate " + q(dir / "k532.ply") + " --vertex 2220 --radius-edges 1.5", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  auto e = estimate_parameters(base, 2220, 1.5 * mean_edge_length(base));
  EXPECT_EQ(value_of(r.out, "sigma_s"), std::ldexp(e.sigma_s, 532));
  EXPECT_EQ(value_of(r.out, "neighbours"), static_cast<double>(e.neighbours));
}

// A frame that cannot hold every coordinate: a triangle at 1e300 beside one
// at 1.2345678901234567e-20 and one at 3e-30 (which underflow once scaled by
// 2^-997). The line says what the frame loses, and vertices that do not move
// come back with their bits (they came back as 1.2348152184191597e-20 and 0).
TEST(Cli, AScaledFrameSaysWhatItLosesAndKeepsUnmovedVertices) {
  auto dir = test::scratch_dir("cli-scale-lossy");
  const auto in = dir / "wide.obj";
  test::write_text(in, "v 1e300 0 0\nv 0 1e300 0\nv 0 0 1e300\n"
                       "v 1.2345678901234567e-20 0 0\nv 0 1.2345678901234567e-20 0\nv 0 0 3e-30\n"
                       "f 1 2 3\nf 4 5 6\n");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.obj") + " --iterations 0", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("computed scaled by 2^-997 (coordinates below 2.98023e-08 lose bits in that frame where their "
                       "vertices move; unmoved vertices keep theirs)"),
            std::string::npos)
      << r.out;
  const Mesh got = load_mesh(dir / "o.obj");
  const Mesh want = load_mesh(in);
  ASSERT_EQ(got.n_vertices(), 6u);
  for (auto v : want.vertices())
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got.point(v)[k], want.point(v)[k]) << "vertex " << v.idx() << " axis " << k;
}

// The command-line half of the viewer's pick: a pick by position, as the viewer
// copies it, is the surface point nearest it: a face and weights.
TEST(Cli, EstimateAtAPointUsesTheNearestSurfacePoint) {
  auto dir = test::scratch_dir("cli-point");
  auto in = test::asset_path("fandisk-noisy.obj");
  const Mesh m = load_mesh(in);
  const double r = 1.5 * mean_edge_length(m);
  // A point inside face 5156 (weights 0.2, 0.3, 0.5 of its corners).
  const int face = 5156;
  const Vec3 w(0.2, 0.3, 0.5);
  Vec3 c[3];
  int k = 0;
  for (auto v : m.fv_range(m.face_handle(face))) c[k++] = m.point(v);
  const Vec3 x = c[0] * w[0] + c[1] * w[1] + c[2] * w[2];
  const std::string xyz = printed("%.17g", x[0]) + "," + printed("%.17g", x[1]) + "," + printed("%.17g", x[2]);
  auto r1 = bmd_cli("estimate " + q(in) + " --point " + xyz + " --radius-edges 1.5", dir);
  ASSERT_EQ(r1.code, 0) << r1.err;
  EXPECT_EQ(value_of(r1.out, "face"), face);
  EXPECT_LT(value_of(r1.out, "distance"), 1e-15);
  const auto lib = estimate_parameters(m, face, w, r);
  EXPECT_NEAR(value_of(r1.out, "sigma_s"), lib.sigma_s, 1e-12 * lib.sigma_s);
  EXPECT_EQ(value_of(r1.out, "neighbours"), static_cast<double>(lib.neighbours));
  EXPECT_EQ(value_of(r1.out, "nearest_vertex"), lib.nearest_vertex);
  EXPECT_NE(r1.out.find("\nbarycentric=0.2"), std::string::npos) << r1.out;
  // Off the surface: the point above vertex 2220 along its normal picks it.
  const Vec3 v = m.point(m.vertex_handle(2220));
  const auto at_vertex = estimate_parameters(m, 2220, r);
  const Vec3 above = v + at_vertex.normal * 0.01;
  const std::string pt = printed("%.17g", above[0]) + "," + printed("%.17g", above[1]) + "," + printed("%.17g", above[2]);
  auto d = bmd_cli("denoise " + q(in) + " -o " + q(dir / "p.ply") + " --estimate-at-point " + pt +
                       " --radius-edges 1.5 --iterations 1", dir);
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(d.err, "");
  const auto line = d.out.substr(0, d.out.find('\n'));
  EXPECT_EQ(line.rfind("estimate point: ", 0), 0u) << line;
  EXPECT_NE(line.find(", nearest vertex 2220, "), std::string::npos) << line;
  EXPECT_NE(d.out.find("; estimated at that point from 13 vertices)"), std::string::npos) << d.out;
  // Bad points and missing pieces are usage errors.
  const std::string help = "Run with --help for more information.\n";
  const std::pair<std::string, std::string> bad[] = {
      {"estimate " + q(in) + " --point 1,2 --radius 1",
       "--point: must be X,Y,Z: three finite numbers separated by commas (got '1,2')\n"},
      {"estimate " + q(in) + " --point 1,2,inf --radius 1",
       "--point: must be X,Y,Z: three finite numbers separated by commas (got '1,2,inf')\n"},
      {"estimate " + q(in) + " --radius 1", "--vertex or --point is required\n"},
      {"denoise " + q(in) + " -o " + q(dir / "o.ply") + " --estimate-at-point 1,2,3",
       "--estimate-at-point: needs --radius or --radius-edges\n"},
      {"denoise " + q(in) + " -o " + q(dir / "o.ply") + " --radius 1", "--radius: needs --estimate-at or --estimate-at-point\n"},
  };
  for (const auto& [args, msg] : bad) {
    auto r = bmd_cli(args, dir);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, msg + help) << args;
  }
  // Too small a radius at a point says what reaches two vertices.
  auto small = bmd_cli("estimate " + q(in) + " --point " + xyz + " --radius 1e-6", dir);
  EXPECT_EQ(small.code, 2);
  EXPECT_EQ(small.err.rfind("bmd: error: fewer than two vertices lie within radius 1e-06 of the surface point nearest " +
                                printed("%g", x[0]) + "," + printed("%g", x[1]) + "," + printed("%g", x[2]) +
                                ": the radius must exceed ", 0), 0u) << small.err;
  // A mesh without faces has no surface point.
  auto cloud = dir / "cloud.obj";
  test::write_text(cloud, "v 0 0 0\nv 1 0 0\n");
  auto none = bmd_cli("estimate " + q(cloud) + " --point 0,0,0 --radius 1", dir);
  EXPECT_EQ(none.code, 1);
  EXPECT_EQ(none.err, "bmd: error: " + cloud.string() + ": the mesh has no face, so no surface point to estimate at\n");
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}

// The GNF code's adaptive sigma_s from the command line.
TEST(Cli, AdaptiveSigmaSAsTheGnfCode) {
  auto dir = test::scratch_dir("cli-gnf");
  auto in = test::data_path("benchmark/Fandisk0.3/Noisy.obj");
  const std::string gnf = " --adaptive --include-self --normal-weighting unit-sum --iterations 2";
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "g.ply") + gnf + " --adaptive-sigma-s gnf", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("parameters: adaptive (per vertex sigma_c = shortest edge, sigma_s = std of |h| with the "
                        "centre, as the GNF code)\n", 0), 0u) << r.out;
  Mesh m = load_mesh(in);
  BilateralParams p;
  p.adaptive = true;
  p.include_self = true;
  p.normal_weighting = NormalWeighting::UnitSum;
  p.adaptive_sigma_s = AdaptiveSigmaS::WithCentreGnf;
  bilateral_denoise(m, p, 2);
  EXPECT_EQ(positions_hash(load_mesh(dir / "g.ply")), positions_hash(m));
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "n.ply") + gnf + " --adaptive-sigma-s neighbours", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(positions_hash(load_mesh(dir / "n.ply")), positions_hash(m));
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --adaptive-sigma-s gnf", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "--adaptive-sigma-s requires --adaptive\nRun with --help for more information.\n");
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --adaptive --adaptive-sigma-s gfn", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("gfn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
}

// The parameters line on stdout, exactly, from a run's output.
static std::string parameters_line(const std::string& out) {
  auto b = out.find("parameters: ");
  if (b == std::string::npos) return {};
  return out.substr(b, out.find('\n', b) - b);
}

TEST(Cli, SavedMeshesRecordHowTheyWereMade) {
  auto dir = test::scratch_dir("cli-comment");
  auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "a.ply") + " --ascii --iterations 2 --sigma-c-edges 1.5 "
                   "--include-self",
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string params = parameters_line(r.out);
  ASSERT_EQ(params.rfind("parameters: sigma_c=", 0), 0u) << r.out;
  const std::string ply = test::read_text(dir / "a.ply");
  EXPECT_EQ(ply.rfind("ply\nformat ascii 1.0\ncomment BMD Studio\n"
                      "comment made by bmd " BMD_PROJECT_VERSION " (bmd denoise)\n"
                      "comment input: fandisk-noisy.obj\ncomment method: bilateral\n"
                      "comment " + params + "\n"
                      "comment options: neighbourhood connected, normal rings 1, normal weighting area, include self\n"
                      "comment iterations: 2\n"
                      "comment 6475 vertices, 12946 faces\n"  // the input's own comment, kept
                      "element vertex 6475\n",
                      0),
            0u)
      << ply.substr(0, 600);
  // No date or path in it: the same run elsewhere gives the same bytes.
  fs::create_directories(dir / "elsewhere");
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "elsewhere" / "a.ply") + " --ascii --iterations 2 "
              "--sigma-c-edges 1.5 --include-self",
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(test::read_text(dir / "elsewhere" / "a.ply"), ply);

  // --method: its own parameters line and iteration count.
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "t.obj") + " --method taubin --iterations 4", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(parameters_line(r.out), "parameters: taubin lambda=0.5 mu=-0.53 (pass band 0.1132; boundary fixed)");
  EXPECT_EQ(test::read_text(dir / "t.obj")
                .rfind("# BMD Studio\n# made by bmd " BMD_PROJECT_VERSION " (bmd denoise)\n# input: fandisk-noisy.obj\n"
                       "# method: taubin\n# parameters: taubin lambda=0.5 mu=-0.53 (pass band 0.1132; boundary fixed)\n"
                       "# iterations: 4\n# 6475 vertices, 12946 faces\nv ",
                       0),
            0u);

  // noise: sigma in model units and as given, direction, seed.
  r = bmd_cli("noise " + q(in) + " -o " + q(dir / "n.off") + " --sigma-edges 0.2 --direction random --seed 5", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string off = test::read_text(dir / "n.off");
  const auto b = r.out.find("sigma=") + 6;
  const std::string sigma = r.out.substr(b, r.out.find(' ', b) - b);
  EXPECT_EQ(off.rfind("OFF\n# made by bmd " BMD_PROJECT_VERSION " (bmd noise)\n# input: fandisk-noisy.obj\n"
                      "# noise: sigma=" + sigma + " (model units; 0.2 mean edges), direction random, seed 5\n",
                      0),
            0u)
      << off.substr(0, 300);
  // And the file reads back as a mesh (the comment is skipped).
  EXPECT_EQ(load_mesh(dir / "n.off").n_vertices(), 6475u);
}

// Refusals for the right reason, before any work: a dangling symlink as the
// output (the whole job ran before "file exists"), --plot without --report
// (found after the mesh loaded), a query point whose distances overflow
// ("the mesh has no face"), the registry methods on coordinates at 1e200
// ("no edge of non-zero length": they now get the scaled frame too).
TEST(Cli, RefusalsNameTheRealProblemBeforeTheWork) {
  auto dir = test::scratch_dir("cli-right-reason");
  const auto in = test::asset_path("fandisk-noisy.obj");
  fs::create_symlink(dir / "missing" / "x.ply", dir / "dangling.ply");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "dangling.ply") + " --iterations 1", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "");  // nothing ran
  EXPECT_EQ(r.err, "bmd: error: " + (dir / "dangling.ply").string() +
                       ": is a symbolic link to a missing file (not written through)\n");
  for (const char* method : {"", " --method laplacian"}) {
    r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.ply") + " --plot " + q(dir / "p.svg") + method, dir);
    EXPECT_EQ(r.code, 2) << method;
    EXPECT_EQ(r.out, "") << method;
    EXPECT_EQ(r.err, "bmd: error: --plot needs --report\n") << method;
  }
  r = bmd_cli("estimate " + q(in) + " --point 1e155,15,0 --radius-edges 1.5", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: the query point (1e+155, 15, 0) lies too far from the mesh: its squared distance "
                   "to every face overflows a double\n");
  const auto big = dir / "big.obj";
  test::write_text(big, "v 1e200 0 0\nv 0 1e200 0\nv 0 0 1e200\nv 1e200 1e200 1e200\nf 1 2 3\nf 2 4 3\n");
  for (const char* method : {"implicit", "jones", "normal-bilateral", "taubin"}) {
    r = bmd_cli("denoise " + q(big) + " -o " + q(dir / (std::string(method) + ".ply")) + " --method " + method, dir);
    EXPECT_EQ(r.code, 0) << method << ": " << r.err;
    EXPECT_EQ(r.out.rfind("frame: coordinates up to 1e+200, computed scaled by 2^-665 (exact)", 0), 0u) << r.out;
  }
}
