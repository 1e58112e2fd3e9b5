// core/errors.h: what() is printable whatever bytes a message quotes.
#include "core/errors.h"

#include <gtest/gtest.h>

#include <string>

using namespace bmd;

TEST(Printable, EscapesControlBytesAndInvalidUtf8Only) {
  EXPECT_EQ(printable("plain text, 1.5e3 /x\\y"), "plain text, 1.5e3 /x\\y");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("\033]0;title\007\t\r\n\x7f"), "\\x1b]0;title\\x07\\x09\\x0d\\x0a\\x7f");
  // UTF-8: kept when valid (2, 3 and 4 bytes), escaped byte by byte when not.
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"), "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80");
  EXPECT_EQ(printable("\xc3"), "\\xc3");                  // cut short
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");         // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable("\x9b"), "\\x9b");                  // 8-bit CSI
  EXPECT_EQ(printable("\xc2\x9b"), "\\xc2\\x9b");         // CSI as UTF-8 (C1 control)
  // Idempotent: escaping an escaped message changes nothing.
  const std::string once = printable("\033x\xff");
  EXPECT_EQ(printable(once), once);
}

TEST(Printable, EveryErrorTypeIsPrintable) {
  EXPECT_STREQ(IoError("a\033b.obj", "bad '\007'").what(), "a\\x1bb.obj: bad '\\x07'");
  EXPECT_EQ(IoError("f.obj", "bad '\007'").reason(), "bad '\\x07'");
  EXPECT_EQ(IoError("a\033b.obj", "r").path().string(), "a\033b.obj");  // the path itself is kept
  EXPECT_STREQ(InvalidMesh("x\001").what(), "x\\x01");
  EXPECT_STREQ(InvalidArgument(std::string("y\0", 2)).what(), "y\\x00");
}
