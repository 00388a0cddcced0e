// Text from files shown on a terminal (vision/printable_text.hpp): controls escaped, UTF-8 kept.
#include "vision/printable_text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace procam::vision {
namespace {

TEST(PrintableText, ControlsAreEscapedAndTextIsKept) {
  EXPECT_EQ(printable("cam_left"), "cam_left");
  EXPECT_EQ(printable("two\nlines\tand a tab"), "two\nlines\tand a tab");
  EXPECT_EQ(printable("\x1b]0;owned\x07"), "\\x1b]0;owned\\x07");
  EXPECT_EQ(printable("a\rb\x7f"), "a\\x0db\\x7f");
  EXPECT_EQ(printable(std::string("nul\0here", 8)), "nul\\x00here");
}

TEST(PrintableText, Utf8IsKeptAndC1ControlsAndBrokenBytesAreEscaped) {
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x93\xb7"),
            "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x93\xb7");
  EXPECT_EQ(printable("\xc2\x9b"
                      "31m"),
            "\\xc2\\x9b31m");  // U+009B, CSI in 8-bit terminals
  EXPECT_EQ(printable("\x9b"
                      "31m"),
            "\\x9b31m");                                    // a bare CSI byte
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable("end\xe2\x82"), "end\\xe2\\x82");     // cut short
}

}  // namespace
}  // namespace procam::vision
