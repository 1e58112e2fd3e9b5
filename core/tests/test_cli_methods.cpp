// `bmd denoise --method ...`: the comparison methods through the real binary.
#include "core/io/io.h"
#include "core/methods/methods.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <filesystem>
#include <sstream>
#include <string>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

using test::Run;

Run bmd_cli(const std::string& args, const fs::path& dir) { return test::run_shell(std::string(BMD_CLI) + " " + args, dir); }

std::string q(const fs::path& p) {
  std::string s(1, '\'');  // built by appending: "'" + str trips GCC 12's -Wrestrict
  s += p.string();
  s += '\'';
  return s;
}

}  // namespace

TEST(CliMethods, EachMethodRunsAndWritesAMesh) {
  auto dir = test::scratch_dir("cli-methods-run");
  const auto in = test::asset_path("fandisk-noisy.obj");
  const Mesh input = load_mesh(in);
  for (std::string m : {"laplacian", "taubin", "implicit", "jones", "normal-bilateral"}) {
    const fs::path out = dir / (m + ".ply");
    auto r = bmd_cli("denoise " + q(in) + " -o " + q(out) + " --method " + m, dir);
    ASSERT_EQ(r.code, 0) << m << ": " << r.err;
    EXPECT_NE(r.out.find("parameters: " + m + " "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("iteration 1: moved 6475, fixed 0"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("wrote " + out.string() + "\n"), std::string::npos) << r.out;
    const Mesh result = load_mesh(out);
    ASSERT_EQ(result.n_vertices(), input.n_vertices()) << m;
    EXPECT_NE(positions_hash(result), positions_hash(input)) << m;
  }
  // Per-method defaults of --iterations: 10 Taubin pairs, one implicit step.
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "t.obj") + " --method taubin", dir);
  EXPECT_NE(r.out.find("iteration 10:"), std::string::npos);
  EXPECT_EQ(r.out.find("iteration 11:"), std::string::npos);
  r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "i.obj") + " --method implicit --operator umbrella --solver cg "
              "--iterations 2 --dt 4",
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("parameters: implicit dt=4 operator=umbrella solver=cg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iteration 2:"), std::string::npos);
  EXPECT_NE(r.out.find("cg iterations"), std::string::npos);
}

TEST(CliMethods, OneAndTwoThreadsWriteTheSameFile) {
  auto dir = test::scratch_dir("cli-methods-threads");
  const auto in = test::asset_path("fandisk-noisy.obj");
  for (std::string m : {"taubin", "jones", "normal-bilateral"}) {
    auto a = bmd_cli("denoise " + q(in) + " -o " + q(dir / "a.ply") + " --overwrite --threads 1 --method " + m, dir);
    auto b = bmd_cli("denoise " + q(in) + " -o " + q(dir / "b.ply") + " --overwrite --threads 2 --method " + m, dir);
    ASSERT_EQ(a.code, 0) << a.err;
    ASSERT_EQ(b.code, 0) << b.err;
    EXPECT_EQ(test::read_text(dir / "a.ply"), test::read_text(dir / "b.ply")) << m;
  }
}

TEST(CliMethods, AnOptionOfAnotherMethodIsRefused) {
  auto dir = test::scratch_dir("cli-methods-refused");
  const auto in = test::asset_path("fandisk-noisy.obj");
  const std::string base = "denoise " + q(in) + " -o " + q(dir / "o.obj") + " ";
  struct Case {
    std::string args, err;
  };
  for (const Case& c : {
           Case{"--method jones --mu -0.6", "bmd: error: --mu is an option of --method taubin, not of --method jones\n"},
           Case{"--lambda 0.3",
                "bmd: error: --lambda is an option of --method laplacian or taubin, not of --method bilateral\n"},
           Case{"--method taubin --sigma-s 0.1",
                "bmd: error: --sigma-s is an option of --method bilateral, not of --method taubin\n"},
           Case{"--method jones --sigma-c-edges 2",
                "bmd: error: --sigma-c-edges is an option of --method bilateral or normal-bilateral or guided, "
                "not of --method jones\n"},
           Case{"--method implicit --normal-iterations 5",
                "bmd: error: --normal-iterations is an option of --method normal-bilateral or guided or sun, not "
                "of --method implicit\n"},
           Case{"--method taubin --mu -0.3", "bmd: error: --mu must be in [-1, -lambda) = [-1, -0.5) (got -0.3)\n"},
           Case{"--method implicit --cg-tolerance 0", "bmd: error: --cg-tolerance must be in (0, 1) (got 0)\n"},
       }) {
    auto r = bmd_cli(base + c.args, dir);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_EQ(r.err, c.err) << c.args;
    EXPECT_FALSE(fs::exists(dir / "o.obj")) << c.args;
  }
  // Values out of range that CLI11 checks name the flag too.
  for (const Case& c : {Case{"--method laplacian --lambda 0", "--lambda"}, Case{"--method jones --sigma-f-edges -1",
                        "--sigma-f-edges"}, Case{"--method implicit --dt 0", "--dt"}, Case{"--method bogus", "--method"}}) {
    auto r = bmd_cli(base + c.args, dir);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.err), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "o.obj")) << c.args;
  }
}

TEST(CliMethods, HelpListsEachMethodsOptions) {
  auto dir = test::scratch_dir("cli-methods-help");
  auto r = bmd_cli("denoise --help", dir);
  ASSERT_EQ(r.code, 0);
  std::size_t at = 0;
  for (std::string s : {"--method bilateral (the default):", "--sigma-c ", "--method laplacian, taubin:", "--lambda",
                        "--method taubin:", "--mu", "--method implicit:", "--dt", "--operator", "--method jones:",
                        "--sigma-f-edges", "--sigma-g-edges", "--method normal-bilateral, guided:", "--sigma-normal",
                        "--method normal-bilateral, guided, sun:", "--normal-iterations", "--vertex-iterations",
                        "--method sun:", "--threshold"}) {
    auto pos = r.out.find(s, at);
    ASSERT_NE(pos, std::string::npos) << s << " after offset " << at << "\n" << r.out;
    at = pos;
  }
}

// The help lists exactly the registry's options, each in the group of the
// methods that take it.
TEST(CliMethods, HelpListsExactlyTheRegistrysOptions) {
  auto dir = test::scratch_dir("cli-methods-help-registry");
  auto r = bmd_cli("denoise --help", dir);
  ASSERT_EQ(r.code, 0);
  std::set<std::string> registry, listed;
  for (const auto& m : methods())
    for (const auto& o : m.options) registry.insert("--" + o.key);
  // Every "--name" that starts an option line inside a "--method ..." group.
  bool in_group = false;
  std::size_t pos = 0;
  while (pos < r.out.size()) {
    std::size_t end = r.out.find('\n', pos);
    if (end == std::string::npos) end = r.out.size();
    const std::string line = r.out.substr(pos, end - pos);
    pos = end + 1;
    if (line.rfind("--method ", 0) == 0 && line.back() == ':') in_group = true;
    else if (!line.empty() && line[0] != ' ') in_group = false;
    if (!in_group || line.rfind("  --", 0) != 0) continue;
    const std::string name = line.substr(2, line.find_first_of(" ,", 2) - 2);
    listed.insert(name);
  }
  EXPECT_EQ(listed, registry);
}

// Every option of every method given on the command line reaches the
// method: the "parameters:" line is the registry's description of exactly
// those settings.
TEST(CliMethods, EveryOptionRoundTripsThroughTheCommandLine) {
  auto dir = test::scratch_dir("cli-methods-roundtrip");
  const auto in = test::asset_path("fandisk-noisy.obj");
  const double edge = mean_edge_length(load_mesh(in));
  for (const auto& m : methods()) {
    if (m.name == "bilateral") continue;  // its own line: test_cli.cpp
    for (const auto& o : m.options) {
      MethodSettings s(m);
      const double v = o.type == OptionType::Real ? (std::isnan(o.default_value) ? 0.75 : o.default_value * 0.8)
                       : o.type == OptionType::Count ? o.default_value + 1
                                                      : 1;
      s.set(o.key, v);
      try {
        m.check(s);
      } catch (const std::exception&) {
        continue;  // a value the method refuses with its defaults (none today)
      }
      auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "o.ply") + " --overwrite --iterations 1" +
                           command_options(s),
                       dir);
      ASSERT_EQ(r.code, 0) << m.name << " --" << o.key << ": " << r.err;
      EXPECT_NE(r.out.find("parameters: " + m.describe(s, edge) + "\n"), std::string::npos)
          << m.name << " --" << o.key << "\n" << r.out;
    }
  }
}

// --auto prints a plain command; running it gives the same file, bit for bit.
TEST(CliMethods, AutoIsReproducedByTheCommandItPrints) {
  auto dir = test::scratch_dir("cli-methods-auto");
  const auto in = test::asset_path("fandisk-noisy.obj");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "auto.ply") + " --auto", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string tag = "auto: the same mesh as: ";
  const auto at = r.out.find(tag);
  ASSERT_NE(at, std::string::npos) << r.out;
  std::string cmd = r.out.substr(at + tag.size(), r.out.find('\n', at) - at - tag.size());
  ASSERT_EQ(cmd.rfind("bmd denoise ", 0), 0u) << cmd;
  const std::string out_arg = " -o " + (dir / "auto.ply").string();
  const auto o = cmd.find(out_arg);
  ASSERT_NE(o, std::string::npos) << cmd;
  cmd.replace(o, out_arg.size(), " -o " + (dir / "again.ply").string());
  auto again = bmd_cli(cmd.substr(4), dir);
  ASSERT_EQ(again.code, 0) << cmd << ": " << again.err;
  EXPECT_EQ(positions_hash(load_mesh(dir / "auto.ply")), positions_hash(load_mesh(dir / "again.ply"))) << cmd;
  // And the choice is not the input: it denoised.
  EXPECT_NE(positions_hash(load_mesh(dir / "auto.ply")), positions_hash(load_mesh(in)));
  // `bmd info` reads the jitter as --auto does, and says what --auto said of it.
  auto info = bmd_cli("info " + q(in), dir);
  ASSERT_EQ(info.code, 0) << info.err;
  const auto jitter = [](const std::string& out, const std::string& tag, const std::string& tail) {
    const auto a = out.find(tag);
    if (a == std::string::npos) return std::string("(no ") + tag + ")";
    const auto e = out.find(tail, a);
    return out.substr(a + tag.size(), e == std::string::npos ? std::string::npos : e - a - tag.size());
  };
  EXPECT_EQ(jitter(info.out, "jitter within the surface: ", " mean edges"),
            jitter(r.out, "auto: tangential noise level ", " mean edges"));
  EXPECT_NE(r.out.find("the score adds its noise along the normals\n"), std::string::npos) << r.out;
  EXPECT_NE(info.out.find("mean edges): --auto scores with noise along the normals\n"), std::string::npos) << info.out;
  // --auto chooses the method itself.
  auto refused = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto --method taubin", dir);
  EXPECT_EQ(refused.code, 2);
  EXPECT_EQ(refused.err, "bmd: error: --auto chooses the method, its options and --iterations: give none of them\n");
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
}

// --auto-sample: the search on a sample above that many vertices, on the
// whole mesh at 0; only with --auto.
TEST(CliMethods, AutoSampleSetsWhereTheSearchRunsOnASample) {
  auto dir = test::scratch_dir("cli-methods-auto-sample");
  const auto in = test::asset_path("fandisk-noisy.obj");  // 6,475 vertices
  const std::string sampled = "auto: the grid ran on a sample of ";
  auto small = bmd_cli("denoise " + q(in) + " -o " + q(dir / "s.ply") + " --auto --auto-sample 2000", dir);
  ASSERT_EQ(small.code, 0) << small.err;
  const auto at = small.out.find(sampled);
  ASSERT_NE(at, std::string::npos) << small.out;
  const int n = std::stoi(small.out.substr(at + sampled.size()));
  EXPECT_GT(n, 1500);
  EXPECT_LE(n, 2000);
  EXPECT_NE(small.out.find("(on the sample)"), std::string::npos) << small.out;
  // 0 is the whole mesh: what --auto does below 40,000 vertices, word for word.
  auto whole = bmd_cli("denoise " + q(in) + " -o " + q(dir / "w.ply") + " --auto --auto-sample 0", dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_EQ(whole.out.find(sampled), std::string::npos) << whole.out;
  auto plain = bmd_cli("denoise " + q(in) + " -o " + q(dir / "w.ply") + " --overwrite --auto", dir);
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(whole.out, plain.out);
  auto refused = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto-sample 2000", dir);
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.err.find("--auto-sample: needs --auto"), std::string::npos) << refused.err;
  auto tiny = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto --auto-sample 999", dir);
  EXPECT_NE(tiny.code, 0);
  EXPECT_NE(tiny.err.find("--auto-sample: 0 (the whole mesh) or at least 1000 vertices"), std::string::npos)
      << tiny.err;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
}

// --auto-around V searches one patch grown from vertex V (the bunny has
// 35,947 vertices, the patch 10,000); a vertex the mesh lacks is refused
// with no output written.
TEST(CliMethods, AutoAroundSearchesOnePatchFromTheVertex) {
  auto dir = test::scratch_dir("cli-methods-auto-around");
  const auto in = test::data_path("stanford-bunny.obj");
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "a.ply") + " --auto --auto-around 100", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("auto: the grid ran on a sample of 10000 vertices around vertex 100 (scored; "), std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir / "a.ply"));
  auto bad = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto --auto-around 35947", dir);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find(in.string() + ": --auto-around 35947 is not a vertex (the mesh has 35947)"), std::string::npos)
      << bad.err;
  auto both = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto --auto-around 100 --auto-sample 2000", dir);
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.err.find("--auto-sample excludes --auto-around"), std::string::npos) << both.err;
  auto alone = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto-around 100", dir);
  EXPECT_NE(alone.code, 0);
  EXPECT_NE(alone.err.find("--auto-around: needs --auto"), std::string::npos) << alone.err;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
}

// --auto-confirm N runs the sample's best N again on the whole mesh: they
// come first, without "(on the sample)", and the rest keep their sample rank.
TEST(CliMethods, AutoConfirmRanksTheSamplesBestOnTheWholeMesh) {
  auto dir = test::scratch_dir("cli-methods-auto-confirm");
  const auto in = test::asset_path("fandisk-noisy.obj");  // 6,475 vertices
  auto r = bmd_cli("denoise " + q(in) + " -o " + q(dir / "c.ply") + " --auto --auto-sample 2000 --auto-confirm 2", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("; the best 2 again on the whole mesh, which ranks them\n"), std::string::npos) << r.out;
  std::vector<std::string> ranked;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("  ", 0) == 0 && line.find(" iterations: score ") != std::string::npos) ranked.push_back(line);
  ASSERT_GE(ranked.size(), 3u) << r.out;
  EXPECT_EQ(ranked[0].find("(on the sample)"), std::string::npos) << ranked[0];
  EXPECT_EQ(ranked[1].find("(on the sample)"), std::string::npos) << ranked[1];
  EXPECT_NE(ranked[2].find("(on the sample)"), std::string::npos) << ranked[2];
  EXPECT_TRUE(fs::exists(dir / "c.ply"));
  auto refused = bmd_cli("denoise " + q(in) + " -o " + q(dir / "x.ply") + " --auto-confirm 2", dir);
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.err.find("--auto-confirm: needs --auto"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
}
