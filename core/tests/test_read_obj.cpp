// core/io/read_obj.cpp: continued lines, corners with empty trailing fields,
// file bytes in messages made printable; and obj_agreement.cpp.
#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/readers.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;

namespace {

using Tri = std::array<int, 3>;

std::vector<Tri> faces_of(const Mesh& m) {
  std::vector<Tri> out;
  for (auto fh : m.faces()) {
    Tri t{};
    int k = 0;
    for (auto vh : m.fv_range(fh)) t[k++] = vh.idx();
    out.push_back(t);
  }
  return out;
}

Mesh load_text(const std::string& text, LoadReport* rep = nullptr) {
  return load_mesh_from_memory(text, "obj", "m.obj", rep);
}

std::string error_of(const std::string& text) {
  try {
    load_text(text);
  } catch (const IoError& e) {
    return e.what();
  }
  return "<no error>";
}

// An icosphere as OBJ text; `split` breaks every face line after its first
// corner and every vertex line after x with a trailing backslash.
std::string sphere_obj(bool split, const char* eol = "\n") {
  Mesh m = test::icosphere(1);
  std::ostringstream o;
  o.precision(17);
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    o << "v " << p[0] << (split ? std::string(" \\") + eol : std::string(" ")) << p[1] << " " << p[2] << eol;
  }
  for (auto f : m.faces()) {
    o << "f";
    int k = 0;
    for (auto v : m.fv_range(f)) {
      o << " " << v.idx() + 1;
      if (split && k++ == 0) o << " \\" << eol << "  ";
    }
    o << eol;
  }
  return o.str();
}

}  // namespace

TEST(ReadObj, ContinuedLinesJoinAtTheTrailingBackslash) {
  // An exporter's wrapped face line: "f 1 2 \" then "4 3" is one quad.
  Mesh q = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 \\\n4 3\n");
  EXPECT_EQ(faces_of(q), (std::vector<Tri>{{0, 1, 3}, {0, 3, 2}}));
  // A whole sphere with every vertex and face line continued (LF and CRLF)
  // reads exactly as the unbroken file.
  Mesh plain = load_text(sphere_obj(false));
  ASSERT_EQ(plain.n_faces(), 80u);
  for (const char* eol : {"\n", "\r\n"}) {
    SCOPED_TRACE(eol[0] == '\r' ? "CRLF" : "LF");
    Mesh joined = load_text(sphere_obj(true, eol));
    EXPECT_EQ(faces_of(joined), faces_of(plain));
    EXPECT_EQ(positions_hash(joined), positions_hash(plain));
  }
  // A problem on a continued line is reported at its first physical line.
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nf 1 \\\n2 \\\n9\n"),
            "m.obj: line 3: face 0: vertex index 9 is out of range (the file has 2 vertices)");
  // Line numbers after a continued line count physical lines.
  EXPECT_EQ(error_of("v 0 0 \\\n0\nv 1 0 0\nv x 0 0\n"), "m.obj: line 4: vertex 2: bad coordinate 'x'");
  // A comment is not continued: the vertex after it is read.
  EXPECT_EQ(load_text("# C:\\models\\\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").n_vertices(), 3u);
  // A backslash at the very end of the file continues into nothing.
  EXPECT_EQ(load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 \\").n_faces(), 1u);
}

TEST(ReadObj, CornersWithEmptyTrailingFieldsAreAccepted) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvn 0 0 1\n";
  EXPECT_EQ(faces_of(load_text(v + "f 1// 2// 3//\n")), (std::vector<Tri>{{0, 1, 2}}));
  EXPECT_EQ(faces_of(load_text(v + "f 2/2/ 4/4/ 1/1/\n")), (std::vector<Tri>{{1, 3, 0}}));
  EXPECT_EQ(faces_of(load_text(v + "f 2/ 4/ 3/\n")), (std::vector<Tri>{{1, 3, 2}}));
  EXPECT_EQ(faces_of(load_text(v + "f -1// -2// -3//\r\n")), (std::vector<Tri>{{3, 2, 1}}));
  // The position index itself is still required, and at most three fields.
  EXPECT_EQ(error_of(v + "f /1/ 2 3\n"), "m.obj: line 10: face 0: bad corner '/1/'");
  EXPECT_EQ(error_of(v + "f 1//// 2 3\n"), "m.obj: line 10: face 0: bad corner '1////'");
}

TEST(ReadObj, FileBytesInMessagesArePrintable) {
  // ESC ] 0 ; ... BEL would retitle the terminal; NUL would cut the message.
  const std::string corner = std::string("\033]0;owned\007", 10) + std::string(1, '\0');
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + corner + "\n"),
            "m.obj: line 4: face 0: bad corner '\\x1b]0;owned\\x07\\x00'");
  EXPECT_EQ(error_of("v 0 0 \x9b" "31m\n"), "m.obj: line 1: vertex 0: bad coordinate '\\x9b31m'");
  // Valid UTF-8 stays readable.
  EXPECT_EQ(error_of("v 0 0 z\xc3\xa9\n"), "m.obj: line 1: vertex 0: bad coordinate 'z\xc3\xa9'");
}

// tinyobjloader (not on the load path) must read every file the scan reads
// with the same vertex count and the same face corners, continued lines and
// empty trailing fields included.
TEST(ReadObj, TinyobjloaderAgreesWithTheScan) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvn 0 0 1\n";
  const std::vector<std::string> texts = {
      sphere_obj(false), sphere_obj(true, "\n"), sphere_obj(true, "\r\n"),
      v + "f 1// 2// 3//\n", v + "f 2/2/ 4/4/ 1/1/\n", v + "f -1// -2// -3//\r\n",
      v + "g part\nusemtl red\ns 1\nf 1/1/1 2/2/1 4/4/1 3/3/1\nl 1 2\np 3\n",
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 \\\n4 3\n"};
  for (std::size_t i = 0; i < texts.size(); ++i) {
    SCOPED_TRACE("text " + std::to_string(i));
    EXPECT_NO_THROW(io::check_obj_agreement("m.obj", texts[i]));
  }
  for (const char* name : {"stanford-bunny.obj", "spot.obj", "fandisk.obj", "benchmark/Fandisk0.3/Noisy.obj",
                           "regressions/obj-corner-forms-and-nul.obj"}) {
    SCOPED_TRACE(name);
    std::ifstream f(test::data_path(name), std::ios::binary);
    ASSERT_TRUE(f) << name;
    const std::string data((std::istreambuf_iterator<char>(f)), {});
    try {
      io::check_obj_agreement(name, data);
    } catch (const IoError& e) {
      // A file the scan refuses is not a disagreement; only "internal:" is.
      EXPECT_NE(std::string(e.reason()).rfind("internal:", 0), 0u) << e.what();
    }
  }
  // The scan's own message for a file it refuses.
  try {
    io::check_obj_agreement("m.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(), "m.obj: line 3: face 0: vertex index 9 is out of range (the file has 2 vertices)");
  }
}
