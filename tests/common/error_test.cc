#include "common/error.h"

#include <gtest/gtest.h>

namespace idvo {
namespace {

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
