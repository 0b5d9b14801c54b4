#include "common/error.h"

#include <gtest/gtest.h>

namespace idvo {
namespace {

// Errors echo what the user gave; a binary file or a 10 MB token must not reach the terminal as
// it is (issue 17).
TEST(PrintableLine, EscapesControlBytesAndShortensLongMessages) {
  EXPECT_EQ(PrintableLine("a.txt:3: expected a number"), "a.txt:3: expected a number");
  EXPECT_EQ(PrintableLine(std::string("bad \x1b[31mred\nnext\x7f", 18)),
            "bad \\x1b[31mred\\x0anext\\x7f");
  EXPECT_EQ(PrintableLine("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 stays
  const std::string token = "x.json: unknown key \"" + std::string(10000000, 'k') + "\" (end)";
  const std::string line = PrintableLine(token);
  EXPECT_LT(line.size(), 2100u);
  EXPECT_EQ(line.rfind("x.json: unknown key", 0), 0u);
  EXPECT_NE(line.find("bytes left out"), std::string::npos);
  EXPECT_EQ(line.substr(line.size() - 7), "\" (end)");
}

TEST(InputError, NamesFileAndLine) {
  const InputError e("poses/09.txt", 57, "expected 12 numbers, found 11");
  EXPECT_STREQ(e.what(), "poses/09.txt:57: expected 12 numbers, found 11");
  EXPECT_EQ(e.path(), "poses/09.txt");
  EXPECT_EQ(e.line(), 57);
}

TEST(InputError, WholeFileHasNoLineNumber) {
  EXPECT_STREQ(InputError("a.txt", 0, "is empty").what(), "a.txt: is empty");
}

TEST(InputError, IsAlwaysOneLine) {
  const std::string message = InputError("a.txt", 3, "first\nsecond\r").what();
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_EQ(message.find('\r'), std::string::npos);
}

}  // namespace
}  // namespace idvo
