// `bmd denoise --method ...`: the comparison methods through the real binary.
#include "core/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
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
                "bmd: error: --sigma-c-edges is an option of --method bilateral or normal-bilateral, not of "
                "--method jones\n"},
           Case{"--method implicit --normal-iterations 5",
                "bmd: error: --normal-iterations is an option of --method normal-bilateral, not of --method "
                "implicit\n"},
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
                        "--sigma-f-edges", "--sigma-g-edges", "--method normal-bilateral:", "--sigma-normal",
                        "--normal-iterations", "--vertex-iterations"}) {
    auto pos = r.out.find(s, at);
    ASSERT_NE(pos, std::string::npos) << s << " after offset " << at << "\n" << r.out;
    at = pos;
  }
}
