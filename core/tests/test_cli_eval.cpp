// `bmd denoise --reference --report --plot --stop-when`, `bmd sweep`, and the
// self-intersection counts of `bmd info` and `bmd metrics`, run as a user would.
#include "fixtures.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

using test::Run;

Run bmd_cli(const std::string& args, const fs::path& dir) { return test::run_shell(std::string(BMD_CLI) + " " + args, dir); }

std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) f.push_back(cell), cell.clear();
      else cell += c;
    }
    f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

const fs::path kNoisy = test::asset_path("fandisk-noisy.obj");
const fs::path kClean = test::asset_path("fandisk-clean.obj");

// `bmd metrics MESH --reference clean --json`, parsed (null when it failed).
nlohmann::json metrics_json(const fs::path& mesh, const fs::path& dir) {
  auto m = bmd_cli("metrics " + q(mesh) + " --reference " + q(kClean) + " --json", dir);
  EXPECT_EQ(m.code, 0) << m.err;
  return m.code == 0 ? nlohmann::json::parse(m.out) : nlohmann::json();
}

// The report's last row (a CSV of `denoise --report`) is `bmd metrics` of
// the written mesh, to the bit.
void expect_last_row_is_metrics_of(const std::vector<std::vector<std::string>>& rows, const fs::path& mesh,
                                   const fs::path& dir) {
  const auto j = metrics_json(mesh, dir);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(std::stod(rows.back()[1]), j["theta_deg"].get<double>());
  EXPECT_EQ(std::stod(rows.back()[2]), j["ev"].get<double>());
  EXPECT_EQ(std::stoll(rows.back()[7]), j["self_intersections"].get<long long>());
}

// Runs a sweep with a report, a plot and -o, and checks that its best is the
// minimum of its own table, that -o wrote that mesh, and that one thread
// gives the same table.
void expect_best_is_the_minimum(const std::string& method_options, int settings, int iterations,
                                const fs::path& dir) {
  auto r = bmd_cli("sweep " + q(kNoisy) + " --reference " + q(kClean) + " " + method_options + " --iterations " +
                       std::to_string(iterations) + " --report " + q(dir / "s.csv") + " --plot " + q(dir / "s.svg") +
                       " -o " + q(dir / "best.ply"),
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  auto rows = csv_rows(test::read_text(dir / "s.csv"));
  ASSERT_EQ(rows.size(), 1u + settings * (iterations + 1)) << method_options;
  EXPECT_EQ(rows[0][0], "setting");
  EXPECT_TRUE(fs::exists(dir / "s.svg"));
  double best = 1e300;
  std::string label;
  int it = -1;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][1] == "0") continue;
    const double t = std::stod(rows[i][2]);
    if (t < best) best = t, label = rows[i][0], it = std::stoi(rows[i][1]);
  }
  EXPECT_NE(r.out.find("best: " + label + " at iteration " + std::to_string(it) + " "), std::string::npos) << r.out;
  EXPECT_EQ(metrics_json(dir / "best.ply", dir)["theta_deg"].get<double>(), best) << method_options;
  EXPECT_NE(r.err.find("sweep: " + std::to_string(settings) + "/" + std::to_string(settings) + " settings done"),
            std::string::npos);
  // Thread-invariant: the same table on one thread.
  auto one = bmd_cli("sweep " + q(kNoisy) + " --reference " + q(kClean) + " " + method_options + " --iterations " +
                         std::to_string(iterations) + " --threads 1 --report " + q(dir / "s1.csv"),
                     dir);
  ASSERT_EQ(one.code, 0) << one.err;
  auto a = csv_rows(test::read_text(dir / "s1.csv"));
  ASSERT_EQ(a.size(), rows.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < 9; ++k) EXPECT_EQ(a[i][k], rows[i][k]) << i << "," << k;  // not ms
}

}  // namespace

TEST(CliEval, DenoiseReportMatchesMetricsOfTheSavedMesh) {
  auto dir = test::scratch_dir("clieval-report");
  auto r = bmd_cli("denoise " + q(kNoisy) + " -o " + q(dir / "out.ply") + " --estimate-at 2220 --radius-edges 1.5" +
                       " --iterations 3 --reference " + q(kClean) + " --report " + q(dir / "r.csv") + " --plot " +
                       q(dir / "r.svg"),
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  auto rows = csv_rows(test::read_text(dir / "r.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header + iterations 0..3
  EXPECT_EQ(rows[0][0], "iteration");
  EXPECT_EQ(rows[0][1], "theta_deg");
  EXPECT_EQ(rows[0][7], "self_intersections");
  EXPECT_EQ(rows[4][0], "3");
  expect_last_row_is_metrics_of(rows, dir / "out.ply", dir);
  // The probe falls from the estimate's sigma_s.
  EXPECT_LT(std::stod(rows[4][6]), std::stod(rows[1][6]));
  const std::string svg = test::read_text(dir / "r.svg");
  EXPECT_NE(svg.find(">theta_deg</text>"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(CliEval, StopWhenThetaKeepsTheBestIteration) {
  auto dir = test::scratch_dir("clieval-stop");
  auto r = bmd_cli("denoise " + q(kNoisy) + " -o " + q(dir / "out.ply") + " --estimate-at 2220 --radius-edges 1.5" +
                       " --iterations 20 --reference " + q(kClean) + " --stop-when theta --report " + q(dir / "r.json"),
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
  const auto& rec = j["series"][0]["records"];
  ASSERT_GE(rec.size(), 3u);
  const std::size_t last = rec.size() - 1;
  ASSERT_LT(last, 20u) << "theta never rose in 20 iterations";
  EXPECT_GT(rec[last]["theta_deg"].get<double>(), rec[last - 1]["theta_deg"].get<double>());
  EXPECT_NE(r.out.find("stopped after iteration " + std::to_string(last) + ": theta rose"), std::string::npos) << r.out;
  EXPECT_EQ(metrics_json(dir / "out.ply", dir)["theta_deg"].get<double>(), rec[last - 1]["theta_deg"].get<double>());
  // The file records the iteration it holds, not the 20 asked for.
  EXPECT_NE(test::read_text(dir / "out.ply").find("\ncomment iterations: " + std::to_string(last - 1) + "\ncomment "),
            std::string::npos);
}

TEST(CliEval, SweepBestIsTheMinimumOfItsTable) {
  auto dir = test::scratch_dir("clieval-sweep");
  expect_best_is_the_minimum("--sigma-c-edges 1,2 --sigma-s-edges 0.2,0.5", 4, 4, dir);
}

// The table names each column once and lines the columns up.
TEST(CliEval, SweepTableHeaderAndColumns) {
  auto dir = test::scratch_dir("clieval-sweep-table");
  auto r = bmd_cli("sweep " + q(kNoisy) + " --reference " + q(kClean) +
                       " --method taubin --lambda 0.5,0.6 --mu -0.7 --iterations 2",
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto at = r.out.find("setting ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string head = r.out.substr(at, r.out.find('\n', at) - at);
  EXPECT_EQ(head, "setting             best_iteration  theta_deg  ev         volume_ratio  self_intersections");
  const std::string row = r.out.substr(r.out.find('\n', at) + 1, head.size());
  EXPECT_EQ(row.find("  2   "), head.find("best_iteration") - 2) << row;  // under its heading
}

TEST(CliEval, InfoAndMetricsCountSelfIntersections) {
  auto dir = test::scratch_dir("clieval-info");
  auto r = bmd_cli("info " + q(kClean), dir);
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("self-intersections: 0 crossing face pairs\n"), std::string::npos) << r.out;
  r = bmd_cli("metrics " + q(kClean) + " --reference " + q(kClean), dir);
  EXPECT_NE(r.out.find("self_intersections=0\n"), std::string::npos) << r.out;
}

TEST(CliEval, BadInput) {
  auto dir = test::scratch_dir("clieval-bad");
  const std::string base = "denoise " + q(kNoisy) + " -o " + q(dir / "o.ply");
  auto r = bmd_cli(base + " --report " + q(dir / "r.txt"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --report " + (dir / "r.txt").string() + ": the name must end in .csv or .json\n");
  r = bmd_cli(base + " --stop-when sometimes", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --stop-when: unknown rule 'sometimes' (known: self-intersections, theta, estimate[:STEPS], probe:FRACTION)\n");
  r = bmd_cli(base + " --stop-when theta", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --stop-when theta needs --reference with the same connectivity\n");
  // A reference that fails to load: exit 1, and no output at all.
  r = bmd_cli(base + " --reference " + q(dir / "missing.obj") + " --report " + q(dir / "r.csv"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.obj"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
  EXPECT_FALSE(fs::exists(dir / "r.csv"));
  // Other connectivity is said, not an error: surface distances only.
  r = bmd_cli(base + " --iterations 1 --reference " + q(test::data_path("stanford-bunny.obj")) + " --report " +
                  q(dir / "d.csv"),
              dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("has other connectivity"), std::string::npos) << r.err;
  auto rows = csv_rows(test::read_text(dir / "d.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][1], "");   // theta: not computed
  EXPECT_NE(rows[1][4], "");   // hausdorff
  EXPECT_NE(rows[1][3], "");   // mean_vertex_distance: the two-sided surface mean, as the viewer shows
  EXPECT_LT(std::stod(rows[1][3]), std::stod(rows[1][4]));  // a mean below the maximum
  EXPECT_NE(r.out.find("surface mean "), std::string::npos) << r.out;
}

// --method with the evaluation: the same report for every method.
TEST(CliEval, DenoiseMethodReportMatchesMetricsOfTheSavedMesh) {
  auto dir = test::scratch_dir("clieval-method-report");
  auto r = bmd_cli("denoise " + q(kNoisy) + " -o " + q(dir / "out.ply") + " --method taubin --iterations 3" +
                       " --estimate-at 2220 --radius-edges 1.5 --reference " + q(kClean) + " --report " +
                       q(dir / "r.csv") + " --plot " + q(dir / "r.svg"),
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("parameters: taubin lambda=0.5 mu=-0.53"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("iteration 3: moved "), std::string::npos) << r.out;
  auto rows = csv_rows(test::read_text(dir / "r.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header + iterations 0..3
  EXPECT_EQ(rows[4][0], "3");
  expect_last_row_is_metrics_of(rows, dir / "out.ply", dir);
  // Taubin smooths: theta and the probe's noise fall below the input's (iteration 0).
  EXPECT_LT(std::stod(rows[4][1]), std::stod(rows[1][1]));
  EXPECT_LT(std::stod(rows[4][6]), std::stod(rows[1][6]));  // rows[1]: iteration 0
  EXPECT_TRUE(fs::exists(dir / "r.svg"));

  // The stop rule keeps the best iteration for a method too.
  r = bmd_cli("denoise " + q(kNoisy) + " -o " + q(dir / "imp.ply") + " --method implicit --iterations 6" +
                  " --reference " + q(kClean) + " --stop-when theta --report " + q(dir / "i.json"),
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rec = nlohmann::json::parse(test::read_text(dir / "i.json"))["series"][0]["records"];
  ASSERT_GE(rec.size(), 3u);
  const std::size_t last = rec.size() - 1;
  ASSERT_LT(last, 6u) << "theta never rose in 6 implicit steps";
  EXPECT_EQ(metrics_json(dir / "imp.ply", dir)["theta_deg"].get<double>(), rec[last - 1]["theta_deg"].get<double>());
}

TEST(CliEval, SweepMethodBestIsTheMinimumOfItsTable) {
  {
    auto dir = test::scratch_dir("clieval-sweep-taubin");
    expect_best_is_the_minimum("--method taubin --lambda 0.3,0.5 --mu -0.53,-0.6", 4, 3, dir);
    // The labels name each combination, first list slowest.
    auto rows = csv_rows(test::read_text(dir / "s.csv"));
    EXPECT_EQ(rows[1][0], "lambda=0.3 mu=-0.53");
    EXPECT_EQ(rows[1 + 3 * 4][0], "lambda=0.5 mu=-0.6");
  }
  {
    auto dir = test::scratch_dir("clieval-sweep-implicit");
    expect_best_is_the_minimum("--method implicit --dt 1,2 --operator umbrella,cotan", 4, 2, dir);
  }
}

TEST(CliEval, SweepMethodRefusesOtherMethodsOptions) {
  auto dir = test::scratch_dir("clieval-sweep-bad");
  const std::string base = "sweep " + q(kNoisy) + " --reference " + q(kClean) + " -o " + q(dir / "o.ply") + " ";
  auto r = bmd_cli(base + "--method jones --sigma-f-edges 1 --sigma-s-edges 0.5", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --sigma-s-edges is an option of --method bilateral, not of --method jones\n");
  r = bmd_cli(base + "--sigma-c-edges 1 --sigma-s-edges 0.5 --lambda 0.5", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --lambda is an option of --method laplacian or taubin, not of --method bilateral\n");
  r = bmd_cli(base + "--method implicit --sigma-normal 0.3", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --sigma-normal is an option of --method normal-bilateral or guided, not of --method "
                   "implicit\n");
  r = bmd_cli(base + "--method taubin --lambda 0.5 --mu -0.6,-0.3", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --mu must be in [-1, -lambda) = [-1, -0.5) (got -0.3)\n");
  r = bmd_cli(base + "--method taubin --estimate-at 5 --radius-edges 1,2", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --radius-edges: with --method taubin --estimate-at places the probe, so give one "
                   "radius (got 2)\n");
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
  // denoise: the probe of a method needs the evaluation it belongs to.
  r = bmd_cli("denoise " + q(kNoisy) + " -o " + q(dir / "o.ply") + " --method jones --estimate-at 5 --radius-edges 2",
              dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bmd: error: --estimate-at with --method jones places the probe of --reference, --report or "
                   "--stop-when: give one of them\n");
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}
