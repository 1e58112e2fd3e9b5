// Tests of SaveOptions::comment: every writer puts the lines where its format
// keeps comments, each reader skips them (the mesh reads back exactly as
// without), and a line can neither break out of its comment nor carry
// control bytes.
#include "core/errors.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;
using bmd::test::read_text;
using bmd::test::scratch_dir;

namespace {

// A line with a newline that would start a vertex (OBJ) or end the header
// (PLY), a CR, NUL, ESC and DEL, and a trailing backslash (an OBJ line
// continuation outside comments).
const std::string kHostile = std::string("evil\nv 9 9 9\nend_header\r\x1b[2J") + '\0' + "\x7f tail\\";
const std::string kHostileEscaped = "evil\\x0av 9 9 9\\x0aend_header\\x0d\\x1b[2J\\x00\\x7f tail\\";

std::vector<std::string> comment_lines() {
  return {"made by bmd 1.2.3", "input: n\xc3\xa4isy.ply", "parameters: sigma_c=0.01 sigma_s=0.0035", kHostile};
}

// Vertex positions and faces equal, index by index.
void expect_same_mesh(const Mesh& a, const Mesh& b, const std::string& what) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices()) << what;
  ASSERT_EQ(a.n_faces(), b.n_faces()) << what;
  for (auto v : a.vertices()) EXPECT_EQ(a.point(v), b.point(Mesh::VertexHandle(v.idx()))) << what << " vertex " << v.idx();
  for (auto f : a.faces()) {
    std::vector<int> fa, fb;
    for (auto v : a.fv_range(f)) fa.push_back(v.idx());
    for (auto v : b.fv_range(Mesh::FaceHandle(f.idx()))) fb.push_back(v.idx());
    EXPECT_EQ(fa, fb) << what << " face " << f.idx();
  }
}

struct Case {
  std::string name;
  Encoding encoding;
};

}  // namespace

TEST(SaveComment, EveryFormatReadsBackTheSameMeshAndNoNotes) {
  auto dir = scratch_dir("write_comment_roundtrip");
  // STL stores float32: plane(3)'s coordinates (multiples of 1/3) are not, so
  // compare against the file written without a comment.
  Mesh m = test::plane(3);
  for (const Case& c : {Case{"a.obj", Encoding::Ascii}, Case{"a.off", Encoding::Ascii}, Case{"a.ply", Encoding::Ascii},
                        Case{"b.ply", Encoding::Binary}, Case{"a.stl", Encoding::Ascii}, Case{"b.stl", Encoding::Binary}}) {
    SaveOptions plain;
    plain.encoding = c.encoding;
    save_mesh(m, dir / ("plain_" + c.name), plain);
    SaveOptions with = plain;
    with.comment = comment_lines();
    save_mesh(m, dir / c.name, with);
    LoadReport rp, rc;
    Mesh p = load_mesh(dir / ("plain_" + c.name), &rp);
    Mesh r = load_mesh(dir / c.name, &rc);
    expect_same_mesh(p, r, c.name);
    EXPECT_EQ(rc.format, rp.format) << c.name;
    EXPECT_EQ(rc.notes, rp.notes) << c.name;  // no "header line ignored" or the like
    if (c.name != "a.stl" && c.name != "b.stl") {  // STL's own note: its corners are merged
      EXPECT_EQ(rc.notes, std::vector<std::string>{}) << c.name;
      expect_same_mesh(m, r, c.name);
    }
  }
}

TEST(SaveComment, LinesSitWhereEachFormatKeepsComments) {
  auto dir = scratch_dir("write_comment_placement");
  Mesh m = test::plane(1);
  SaveOptions o;
  o.comment = comment_lines();
  o.encoding = Encoding::Ascii;
  const std::string block_hash = "# made by bmd 1.2.3\n# input: n\xc3\xa4isy.ply\n"
                                 "# parameters: sigma_c=0.01 sigma_s=0.0035\n# " + kHostileEscaped + "\n";

  save_mesh(m, dir / "a.obj", o);
  EXPECT_EQ(read_text(dir / "a.obj").rfind("# BMD Studio\n" + block_hash + "v ", 0), 0u) << read_text(dir / "a.obj");

  save_mesh(m, dir / "a.off", o);
  EXPECT_EQ(read_text(dir / "a.off").rfind("OFF\n" + block_hash + "4 2 0\n", 0), 0u) << read_text(dir / "a.off");

  for (Encoding e : {Encoding::Ascii, Encoding::Binary}) {
    o.encoding = e;
    const fs::path p = dir / (e == Encoding::Ascii ? "a.ply" : "b.ply");
    save_mesh(m, p, o);
    const std::string head = std::string("ply\nformat ") + (e == Encoding::Ascii ? "ascii" : "binary_little_endian") +
                             " 1.0\ncomment BMD Studio\ncomment made by bmd 1.2.3\ncomment input: n\xc3\xa4isy.ply\n"
                             "comment parameters: sigma_c=0.01 sigma_s=0.0035\ncomment " + kHostileEscaped +
                             "\nelement vertex 4\n";
    EXPECT_EQ(read_text(p).rfind(head, 0), 0u) << p;
  }

  const std::string summary = "made by bmd 1.2.3; input: n\xc3\xa4isy.ply; parameters: sigma_c=0.01 sigma_s=0.0035; " +
                              kHostileEscaped;
  o.encoding = Encoding::Ascii;
  save_mesh(m, dir / "a.stl", o);
  const std::string ascii = read_text(dir / "a.stl");
  EXPECT_EQ(ascii.rfind("solid " + summary + "\nfacet normal ", 0), 0u) << ascii;
  EXPECT_NE(ascii.find("endfacet\nendsolid " + summary + "\n"), std::string::npos);

  o.encoding = Encoding::Binary;
  save_mesh(m, dir / "b.stl", o);
  const std::string bin = read_text(dir / "b.stl");
  ASSERT_EQ(bin.size(), 84u + 50u * 2);
  // ASCII only (the UTF-8 letter is one '?'), cut at 80 bytes.
  EXPECT_EQ(bin.substr(0, 80), "made by bmd 1.2.3; input: n?isy.ply; parameters: sigma_c=0.01 sigma_s=0.0035; ev");
}

TEST(SaveComment, BinaryStlHeaderNeverStartsWithSolidAndIsPadded) {
  auto dir = scratch_dir("write_comment_stl_header");
  Mesh m = test::plane(1);
  SaveOptions o;
  o.comment = {"  SOLID state"};
  save_mesh(m, dir / "a.stl", o);
  std::string bin = read_text(dir / "a.stl");
  EXPECT_EQ(bin.substr(0, 80), "bmd:   SOLID state" + std::string(62, ' '));
  LoadReport rep;
  Mesh r = load_mesh(dir / "a.stl", &rep);
  EXPECT_EQ(rep.format, "stl-binary");
  EXPECT_EQ(r.n_faces(), 2u);

  // Without a comment the header is the one written before comments existed.
  save_mesh(m, dir / "b.stl");
  EXPECT_EQ(read_text(dir / "b.stl").substr(0, 80), "BMD Studio binary STL" + std::string(59, ' '));
}

TEST(SaveComment, EmptyCommentChangesNoByte) {
  auto dir = scratch_dir("write_comment_empty");
  Mesh m = test::plane(2);
  EXPECT_EQ(read_text((save_mesh(m, dir / "a.obj"), dir / "a.obj")).rfind("# BMD Studio\nv ", 0), 0u);
  EXPECT_EQ(read_text((save_mesh(m, dir / "a.off"), dir / "a.off")).rfind("OFF\n9 8 0\n", 0), 0u);
  EXPECT_EQ(read_text((save_mesh(m, dir / "a.ply"), dir / "a.ply"))
                .rfind("ply\nformat binary_little_endian 1.0\ncomment BMD Studio\nelement vertex 9\n", 0),
            0u);
  SaveOptions o;
  o.encoding = Encoding::Ascii;
  save_mesh(m, dir / "a.stl", o);
  EXPECT_EQ(read_text(dir / "a.stl").rfind("solid bmd\n", 0), 0u);
}
