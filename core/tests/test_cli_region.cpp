// `bmd denoise --region / --region-sphere / --protect` (app/cli/region_args.cpp):
// the vertices outside stay bit-identical in the file written, for the
// bilateral filter and a --method; bad regions exit 2 with the reason.
#include "core/io/io.h"
#include "core/region/region.h"
#include "fixtures.h"

#include <gtest/gtest.h>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

test::Run bmd_cli(const std::string& args, const fs::path& dir) {
  return test::run_shell("timeout 60 " + std::string(BMD_CLI) + " " + args, dir);
}
std::string q(const fs::path& p) { return test::shell_quoted(p); }

}  // namespace

TEST(CliRegion, OutsideTheRegionTheFileKeepsItsCoordinates) {
  auto dir = test::scratch_dir("cli-region");
  const Mesh in = test::noisy(test::icosphere(4), 0.3);
  save_mesh(in, dir / "in.ply");
  RegionSpec r;
  for (int v = 0; v < 200; ++v) r.vertices.push_back(v);
  r.mesh_vertices = in.n_vertices();
  r.mesh_hash = positions_hash(in);
  write_region(dir / "r.region", r);
  const std::vector<float> w = region_weights(in, select_region(in, r, "r"));
  for (const char* method : {"", " --method taubin", " --method guided"}) {
    fs::remove(dir / "out.ply");
    auto run = bmd_cli("denoise " + q(dir / "in.ply") + " -o " + q(dir / "out.ply") + " --region " +
                           q(dir / "r.region") + method,
                       dir);
    ASSERT_EQ(run.code, 0) << run.err;
    EXPECT_NE(run.out.find("region: "), std::string::npos) << run.out;
    const Mesh out = load_mesh(dir / "out.ply");
    std::size_t moved = 0;
    for (auto v : out.vertices()) {
      const float wv = w[static_cast<std::size_t>(v.idx())];
      if (wv == 0.f) {
        ASSERT_EQ(out.point(v), in.point(v)) << method << " vertex " << v.idx();
      }
      moved += wv == 1.f && out.point(v) != in.point(v);
    }
    EXPECT_GT(moved, 100u) << method;
    EXPECT_NE(test::read_text(dir / "out.ply").find("comment region: file r.region, border 2 mean edges\n"),
              std::string::npos)
        << method;
  }
  // Protect: the listed vertices are the ones kept.
  auto run = bmd_cli("denoise " + q(dir / "in.ply") + " -o " + q(dir / "p.ply") + " --region " + q(dir / "r.region") +
                         " --protect --region-border 0",
                     dir);
  ASSERT_EQ(run.code, 0) << run.err;
  const Mesh p = load_mesh(dir / "p.ply");
  for (int v = 0; v < 200; ++v) EXPECT_EQ(p.point(Mesh::VertexHandle(v)), in.point(Mesh::VertexHandle(v)));
}

TEST(CliRegion, BadRegionsAreRefusedAndNothingIsWritten) {
  auto dir = test::scratch_dir("cli-region-bad");
  save_mesh(test::icosphere(2), dir / "in.ply");
  auto run = bmd_cli("denoise " + q(dir / "in.ply") + " -o " + q(dir / "o.ply") + " --region-sphere 1,2", dir);
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("must be X,Y,Z,R: four finite numbers, R > 0 (got '1,2')"), std::string::npos) << run.err;
  test::write_text(dir / "far.region", "bmd-region 1\nsphere 10 10 10 1\n");
  run = bmd_cli("denoise " + q(dir / "in.ply") + " -o " + q(dir / "o.ply") + " --region " + q(dir / "far.region"), dir);
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.err.find("far.region: the region holds no vertex of the mesh's surface"), std::string::npos)
      << run.err;
  test::write_text(dir / "other.region", "bmd-region 1\nmesh 5 abc\nvertices 1 2\n");
  run = bmd_cli("denoise " + q(dir / "in.ply") + " -o " + q(dir / "o.ply") + " --region " + q(dir / "other.region"),
                dir);
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.err.find("other.region: the region is of a mesh of 5 vertices, this one has 162"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}

TEST(CliRegion, MetricsJudgeTheRegionAndTheRestApart) {
  auto dir = test::scratch_dir("cli-region-metrics");
  const fs::path noisy = test::data_path("benchmark/Fandisk0.3/Noisy.obj"),
                 clean = test::data_path("benchmark/Fandisk0.3/Original.obj");
  auto run = bmd_cli("denoise " + q(noisy) + " -o " + q(dir / "r.ply") + " --region-sphere 0,15,0,1 --method guided",
                     dir);
  ASSERT_EQ(run.code, 0) << run.err;
  run = bmd_cli("metrics " + q(dir / "r.ply") + " --reference " + q(clean) + " --region-sphere 0,15,0,1", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  auto value = [&](const std::string& key) {
    const auto at = run.out.find("\n" + key + "=");
    EXPECT_NE(at, std::string::npos) << key << " in " << run.out;
    return at == std::string::npos ? 0.0 : std::stod(run.out.substr(at + key.size() + 2));
  };
  EXPECT_GT(value("region_faces"), 100);
  EXPECT_GT(value("rest_faces"), 10000);
  // Filtered inside, noisy outside: the region is judged far better.
  EXPECT_LT(value("region_theta_deg") * 3, value("rest_theta_deg"));
  EXPECT_LT(value("region_mean_vertex_distance"), value("rest_mean_vertex_distance"));
  run = bmd_cli("metrics " + q(dir / "r.ply") + " --reference " + q(clean) + " --region-sphere 0,15,0,1 --json", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  // One object: the whole mesh's keys, then "region" and "rest".
  EXPECT_EQ(run.out.rfind("{\"theta_deg\":", 0), 0u) << run.out;
  EXPECT_NE(run.out.find(",\"region\":{\"faces\":"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("},\"rest\":{\"faces\":"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.substr(run.out.size() - 3), "}}\n") << run.out;
}
