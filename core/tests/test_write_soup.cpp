// Tests of io::save_soup (core/io/write_soup.cpp) and io::load_soup: the
// array path writes, byte for byte, what save_mesh writes for the Mesh the
// arrays build, in every format and encoding, on the repository's real
// meshes; bad arrays are refused naming the file, and nothing is written.
#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/mesh_build.h"
#include "core/io/readers.h"
#include "core/io/writers.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;
using bmd::test::read_text;
using bmd::test::scratch_dir;

namespace {

struct Target {
  const char* name;
  Encoding encoding;
};
const Target kTargets[] = {{"a.ply", Encoding::Binary}, {"a-ascii.ply", Encoding::Ascii}, {"a.obj", Encoding::Binary},
                           {"a.off", Encoding::Binary}, {"a.stl", Encoding::Binary},       {"a-ascii.stl", Encoding::Ascii}};

std::vector<fs::path> real_meshes() {
  return {test::asset_path("fandisk-noisy.obj"), test::data_path("spot.obj"), test::data_path("stanford-bunny.obj")};
}

}  // namespace

TEST(WriteSoup, SameBytesAsSaveMeshOnRealMeshesInEveryFormat) {
  const fs::path dir = scratch_dir("write_soup_bytes");
  for (const fs::path& in : real_meshes()) {
    const Mesh m = load_mesh(in);
    const io::Soup s = io::soup_of(m, in);
    for (const bool with_comment : {false, true}) {
      SaveOptions so;
      if (with_comment) so.comment = {"made by a test", "input: " + in.filename().string()};
      for (const Target& t : kTargets) {
        so.encoding = t.encoding;
        so.overwrite = true;
        save_mesh(m, dir / ("mesh-" + std::string(t.name)), so);
        io::save_soup(s, dir / ("soup-" + std::string(t.name)), so);
        const std::string a = read_text(dir / ("mesh-" + std::string(t.name)));
        ASSERT_GT(a.size(), 1000u) << t.name;
        EXPECT_TRUE(a == read_text(dir / ("soup-" + std::string(t.name))))
            << in.filename() << " " << t.name << (with_comment ? " with comment" : "");
      }
    }
  }
}

TEST(WriteSoup, LoadSoupIsTheSoupEveryFormatBuildsItsMeshFrom) {
  const fs::path dir = scratch_dir("write_soup_load");
  const Mesh m = load_mesh(test::asset_path("fandisk-noisy.obj"));
  for (const Target& t : kTargets) {
    if (std::string(t.name).find(".stl") != std::string::npos) continue;  // STL welds float corners: below
    SaveOptions so;
    so.encoding = t.encoding;
    save_mesh(m, dir / t.name, so);
    LoadReport rep;
    const io::Soup s = io::load_soup(dir / t.name, rep);
    ASSERT_TRUE(io::builds_directly(s)) << t.name;
    const io::Soup from_mesh = io::soup_of(load_mesh(dir / t.name), dir / t.name);
    EXPECT_TRUE(s.vertices == from_mesh.vertices) << t.name;
    EXPECT_TRUE(s.triangles == from_mesh.triangles) << t.name;
    EXPECT_EQ(rep.file_vertices, m.n_vertices()) << t.name;
  }
  save_mesh(m, dir / "b.stl");
  LoadReport rep;
  const io::Soup s = io::load_soup(dir / "b.stl", rep);
  const io::Soup from_mesh = io::soup_of(load_mesh(dir / "b.stl"), dir / "b.stl");
  EXPECT_TRUE(s.vertices == from_mesh.vertices && s.triangles == from_mesh.triangles);
  // The loader's refusals, with its messages.
  try {
    io::load_soup(dir / "missing.ply", rep);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.ply").string() + ": no such file");
  }
  test::write_text(dir / "empty.off", "OFF\n0 0 0\n");
  try {
    io::load_soup(dir / "empty.off", rep);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "empty.off").string() + ": file contains no vertices");
  }
}

TEST(WriteSoup, RefusesBadArraysNamingTheFileAndWritesNothing) {
  const fs::path dir = scratch_dir("write_soup_bad");
  io::Soup s;
  s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 3}};
  try {
    io::save_soup(s, dir / "a.ply");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "a.ply").string() + ": face 0 refers to vertex 3 of 3");
  }
  s.triangles = {{0, 1, 2}};
  s.vertices[1][2] = std::numeric_limits<double>::quiet_NaN();
  try {
    io::save_soup(s, dir / "a.obj");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "a.obj").string() + ": vertex 1: coordinate is not finite");
  }
  s.vertices[1][2] = 0;
  EXPECT_THROW(io::save_soup(s, dir / "a.xyz"), IoError);
  EXPECT_TRUE(fs::is_empty(dir));
  io::save_soup(s, dir / "a.off");
  EXPECT_THROW(io::save_soup(s, dir / "a.off"), IoError);  // exists, no overwrite
  EXPECT_EQ(read_text(dir / "a.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
}

// STL keeps float32: what it cannot hold is refused, not written as inf or 0.
TEST(WriteSoup, StlRefusesCoordinatesFloat32CannotHold) {
  const fs::path dir = scratch_dir("write_soup_stl_range");
  io::Soup s;
  s.vertices = {{0, 0, 0}, {1e300, 0, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 2}};
  try {
    io::save_soup(s, dir / "big.stl");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "vertex 1: coordinate 1e+300 is beyond STL's float32 (about 1.2e-38 to "
                          "3.4e38): save as .ply, .obj or .off, which keep every double");
  }
  s.vertices = {{0, 0, 0}, {1e-300, 0, 0}, {0, 1e-300, 0}};
  try {
    io::save_soup(s, dir / "tiny.stl");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "vertex 1: coordinate 1e-300 is too small for STL's float32 (about "
                          "1.2e-38 to 3.4e38): save as .ply, .obj or .off, which keep every double");
  }
  EXPECT_TRUE(fs::is_empty(dir));  // nothing written
  io::save_soup(s, dir / "tiny.ply");  // a format that keeps doubles takes it
  s.vertices = {{0, 0, 0}, {1e30, 0, 0}, {0, 1e-30, 0}};  // within float32's range: written
  io::save_soup(s, dir / "fine.stl");
  EXPECT_TRUE(fs::exists(dir / "fine.stl"));
}
