// core/io/read_ply.cpp: ASCII read one element per line (errors name the line
// that does not match the header), data past the declared elements noted,
// a byte order mark skipped, header bytes in messages made printable.
#include "core/errors.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;

namespace {

Mesh load_text(const std::string& text, LoadReport* rep = nullptr) {
  return load_mesh_from_memory(text, "ply", "m.ply", rep);
}

std::string error_of(const std::string& text) {
  try {
    load_text(text);
  } catch (const IoError& e) {
    return e.what();
  }
  return "<no error>";
}

// Header of lines 1-10; the body starts at line 11.
const std::string kHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n";
const std::string kVertices = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n";  // lines 11-14

std::vector<std::string> notes_of(const std::string& text) {
  LoadReport rep;
  load_text(text, &rep);
  return rep.notes;
}

}  // namespace

TEST(ReadPly, AsciiLinesMustMatchTheHeader) {
  EXPECT_EQ(load_text(kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n").n_faces(), 2u);
  // Extra values on a face line: that line and that face, not the next ones.
  EXPECT_EQ(error_of(kHeader + kVertices + "3 0 1 2 0 7 7\n3 1 3 2 0\n"),
            "m.ply: line 15: face 0: 7 values on the line, the header declares 5");
  EXPECT_EQ(error_of(kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0 1\n"),
            "m.ply: line 16: face 1: 6 values on the line, the header declares 5");
  // An extra value on a vertex line.
  EXPECT_EQ(error_of(kHeader + "0 0 0\n1 0 0 5\n0 1 0\n1 1 0\n3 0 1 2 0\n3 1 3 2 0\n"),
            "m.ply: line 12: vertex 1: 4 values on the line, the header declares 3");
  // Too few: a vertex, a face short of an index, a face short of its flags,
  // and a line holding only part of what comes before a list.
  EXPECT_EQ(error_of(kHeader + "0 0 0\n1 0\n0 1 0\n1 1 0\n3 0 1 2 0\n3 1 3 2 0\n"),
            "m.ply: line 12: vertex 1: 2 values on the line, the header declares 3");
  EXPECT_EQ(error_of(kHeader + kVertices + "3 0 1\n3 1 3 2 0\n"),
            "m.ply: line 15: face 0: 3 values on the line, the header declares 5");
  EXPECT_EQ(error_of(kHeader + kVertices + "3 0 1 2\n3 1 3 2 0\n"),
            "m.ply: line 15: face 0: 4 values on the line, the header declares 5");
  const std::string flags_first =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(error_of(flags_first + "7\n3 0 1 2\n"),
            "m.ply: line 14: face 0: 1 value on the line, the header declares at least 2");
  EXPECT_EQ(load_text(flags_first + "7 3 0 1 2\n").n_faces(), 1u);
  // Cut off inside the last line: the file ended, not the line.
  EXPECT_EQ(error_of(kHeader + kVertices + "3 0 1 2 0\n3 1 3"),
            "m.ply: line 16: face 1: unexpected end of file");
  // Blank lines between elements carry nothing and are passed over.
  EXPECT_EQ(load_text(kHeader + "\n0 0 0\n1 0 0\n\n0 1 0\n1 1 0\n  \n3 0 1 2 0\n3 1 3 2 0\n").n_faces(), 2u);
}

TEST(ReadPly, DataPastTheDeclaredElementsIsNoted) {
  EXPECT_EQ(notes_of(kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n"), std::vector<std::string>{});
  EXPECT_EQ(notes_of(kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n3 0 1 3 0\n\n"),
            std::vector<std::string>{"1 line after the elements the header declares ignored (from line 17)"});
  EXPECT_EQ(notes_of(kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n\n4 0 1 3 2 0\n5 5\n"),
            std::vector<std::string>{"2 lines after the elements the header declares ignored (from line 18)"});
  // Binary: the same file saved, plus trailing bytes.
  auto dir = test::scratch_dir("read-ply-beyond");
  save_mesh(test::icosphere(1), dir / "b.ply");
  std::string bytes = test::read_text(dir / "b.ply") + std::string(17, '\0');
  LoadReport rep;
  Mesh m = load_mesh_from_memory(bytes, "ply", "b.ply", &rep);
  EXPECT_EQ(m.n_faces(), 80u);
  EXPECT_EQ(rep.notes, std::vector<std::string>{"17 bytes after the elements the header declares ignored"});
}

TEST(ReadPly, ByteOrderMarkIsSkipped) {
  LoadReport rep;
  Mesh m = load_text("\xEF\xBB\xBF" + kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n", &rep);
  EXPECT_EQ(m.n_faces(), 2u);
  EXPECT_EQ(rep.format, "ply-ascii");
  // Binary too: the body offsets count from after the mark.
  auto dir = test::scratch_dir("read-ply-bom");
  Mesh s = test::icosphere(1);
  save_mesh(s, dir / "b.ply");
  Mesh b = load_mesh_from_memory("\xEF\xBB\xBF" + test::read_text(dir / "b.ply"), "ply", "b.ply");
  EXPECT_EQ(positions_hash(b), positions_hash(s));
  EXPECT_EQ(error_of(std::string("\xFF\xFEp\0l\0y\0", 8)),
            "m.ply: file is UTF-16 text (only ASCII / UTF-8 is supported)");
}

TEST(ReadPly, CrOnlyLineEndsAreNamed) {
  std::string text = kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n";
  std::replace(text.begin(), text.end(), '\n', '\r');
  EXPECT_EQ(error_of(text),
            "m.ply: the PLY header's lines end in CR alone (classic Mac): convert them to LF or CR LF");
  std::string crlf;  // CR LF stays fine
  for (char c : kHeader + kVertices + "3 0 1 2 0\n3 1 3 2 0\n") crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(load_text(crlf).n_faces(), 2u);
}

TEST(ReadPly, HeaderBytesInMessagesArePrintable) {
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty fl\033]0;owned\007oat x\nend_header\n"),
            "m.ply: line 4: unknown property type in 'property fl\\x1b]0;owned\\x07oat x'");
  EXPECT_EQ(error_of(std::string("ply\nformat asc\0ii 1.0\n", 22)), "m.ply: line 2: unknown PLY format 'asc\\x00ii'");
  // Free text in the header becomes a note, printable as well.
  auto notes = notes_of("ply\nformat ascii 1.0\nMade by \033[31mX\nelement vertex 3\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(notes, std::vector<std::string>{"PLY header line 3 ignored: 'Made by \\x1b[31mX'"});
}
