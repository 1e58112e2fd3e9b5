// core/io/read_off.cpp: a count glued to the keyword, data past the declared
// faces noted, a byte order mark skipped.
#include "core/errors.h"
#include "core/io/io.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace bmd;

namespace {

Mesh load_text(const std::string& text, LoadReport* rep = nullptr) {
  return load_mesh_from_memory(text, "off", "m.off", rep);
}

std::string error_of(const std::string& text) {
  try {
    load_text(text);
  } catch (const IoError& e) {
    return e.what();
  }
  return "<no error>";
}

const std::string kBody = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n";

}  // namespace

TEST(ReadOff, CountGluedToTheKeyword) {
  EXPECT_EQ(load_text("OFF4 2 0\n" + kBody).n_faces(), 2u);
  EXPECT_EQ(load_text("COFF4 2\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n1 1 0 1 1 1 1\n3 0 1 2\n3 1 3 2\n")
                .n_faces(),
            2u);
  // The glued count is checked like any other.
  EXPECT_EQ(error_of("OFF4x 2 0\n" + kBody), "m.off: line 1: bad vertex count '4x'");
  EXPECT_EQ(error_of("OFF9 2 0\n" + kBody), "m.off: header declares 9 vertices but the file has only 40 bytes of data");
  // Letters after the keyword are still not OFF.
  EXPECT_EQ(error_of("OFFX 4 2 0\n" + kBody), "m.off: line 1: not an OFF file (expected 'OFF', found 'OFFX')");
}

TEST(ReadOff, DataPastTheDeclaredFacesIsNoted) {
  LoadReport rep;
  EXPECT_EQ(load_text("OFF\n4 2 0\n" + kBody + "\n# a comment\n", &rep).n_faces(), 2u);
  EXPECT_EQ(rep.notes, std::vector<std::string>{});
  EXPECT_EQ(load_text("OFF\n4 2 0\n" + kBody + "3 0 1 3\n", &rep).n_faces(), 2u);
  EXPECT_EQ(rep.notes, std::vector<std::string>{"1 line after the 2 faces the header declares ignored (from line 9)"});
  load_text("OFF\n4 1 0\n" + kBody + "# more\n3 0 1 3\n", &rep);
  EXPECT_EQ(rep.notes, std::vector<std::string>{"2 lines after the 1 face the header declares ignored (from line 8)"});
}

TEST(ReadOff, ByteOrderMarkIsSkipped) {
  EXPECT_EQ(load_text("\xEF\xBB\xBFOFF\n4 2 0\n" + kBody).n_faces(), 2u);
}
