// core/io/read_stl.cpp: a byte order mark before an ASCII STL, and bytes past
// the triangles a binary STL declares.
#include "core/errors.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace bmd;

namespace {

const std::string kAscii =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
    "endsolid t\n";

}  // namespace

TEST(ReadStl, ByteOrderMarkBeforeAsciiIsSkipped) {
  LoadReport rep;
  Mesh m = load_mesh_from_memory("\xEF\xBB\xBF" + kAscii, "stl", "m.stl", &rep);
  EXPECT_EQ(m.n_faces(), 1u);
  EXPECT_EQ(rep.format, "stl-ascii");
}

TEST(ReadStl, BytesPastTheDeclaredTrianglesAreNoted) {
  auto dir = test::scratch_dir("read-stl-beyond");
  save_mesh(test::icosphere(1), dir / "b.stl");
  const std::string bytes = test::read_text(dir / "b.stl");
  LoadReport rep;
  EXPECT_EQ(load_mesh_from_memory(bytes, "stl", "b.stl", &rep).n_faces(), 80u);
  EXPECT_EQ(rep.notes.size(), 1u);  // only the welding note
  Mesh m = load_mesh_from_memory(bytes + "padding", "stl", "b.stl", &rep);
  EXPECT_EQ(m.n_faces(), 80u);
  EXPECT_EQ(rep.format, "stl-binary");
  EXPECT_EQ(rep.notes, (std::vector<std::string>{"STL: 240 triangle corners merged into 42 vertices",
                                                 "7 bytes after the 80 triangles the header declares ignored"}));
  // Fewer bytes than declared is still refused.
  try {
    load_mesh_from_memory(bytes.substr(0, bytes.size() - 1), "stl", "b.stl");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "not an ASCII STL, and as binary STL the header declares 80 triangles (4084 bytes) but "
                          "the file has 4083 bytes");
  }
}
