#include "core/errors.hpp"

#include <gtest/gtest.h>

using namespace skelseg;

// Messages quote what a file held; on the terminal they stay one line and show what is there.
TEST(Errors, OneLineEscapesControlAndInvalidBytes) {
    EXPECT_EQ(one_line("plain text: 3 faces"), "plain text: 3 faces");
    EXPECT_EQ(one_line("a\nb\tc"), "a\\nb\\tc");
    EXPECT_EQ(one_line(std::string("bell \x07 esc \x1b[31m del \x7f nul ") + '\0' + "!"),
              "bell \\x07 esc \\x1b[31m del \\x7f nul \\x00!");
    EXPECT_EQ(one_line("κ_min 1 − RI"), "κ_min 1 − RI");                          // valid UTF-8 kept
    EXPECT_EQ(one_line("bad \xff\xc3( \xe2\x82"), "bad \\xff\\xc3( \\xe2\\x82");  // not UTF-8
    EXPECT_EQ(one_line("c1 \xc2\x85 control"), "c1 \\xc2\\x85 control");
}
