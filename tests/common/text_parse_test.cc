#include "common/text_parse.h"

#include "common/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo {
namespace {

TEST(FrameNumberOf, DigitsThatFit64Bits) {
  EXPECT_EQ(FrameNumberOf("/data/image_02/data/0000000042.png"), 42);
  EXPECT_EQ(FrameNumberOf("000000.txt"), 0);
  for (const char* bad :
       {"/d/12345678901234567890123.png", "/d/frame7.png", "/d/.png", "/d/-1.png", "/d/+1.png"}) {
    EXPECT_THROW(FrameNumberOf(bad), InputError) << bad;
  }
}

TEST(LineReader, NumbersLinesAndStripsCarriageReturns) {
  LineReader reader("a\r\nb\n\nc");
  TextLine line;
  std::vector<std::pair<int, std::string>> seen;
  while (reader.Next(&line)) seen.emplace_back(line.number, std::string(line.text));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0], std::make_pair(1, std::string("a")));
  EXPECT_EQ(seen[1], std::make_pair(2, std::string("b")));
  EXPECT_EQ(seen[2], std::make_pair(3, std::string("")));
  EXPECT_EQ(seen[3], std::make_pair(4, std::string("c")));
}

TEST(SplitFields, AcceptsSpacesTabsAndCommas) {
  std::vector<std::string_view> fields;
  SplitFields("  1.5\t2 ,3,,4  ", &fields);
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[0], "1.5");
  EXPECT_EQ(fields[3], "4");
}

TEST(IsBlankOrComment, RecognisesCommentsAndBlanks) {
  EXPECT_TRUE(IsBlankOrComment(""));
  EXPECT_TRUE(IsBlankOrComment("  \t"));
  EXPECT_TRUE(IsBlankOrComment("# timestamp tx ty"));
  EXPECT_FALSE(IsBlankOrComment("1 2 3"));
}

TEST(TryParseDouble, AcceptsOnlyWholeFiniteNumbers) {
  double v = 0;
  EXPECT_TRUE(TryParseDouble("1.000000e+00", &v));
  EXPECT_EQ(v, 1.0);
  EXPECT_TRUE(TryParseDouble("+2.5", &v));
  EXPECT_EQ(v, 2.5);
  EXPECT_TRUE(TryParseDouble("-4.440892e-16", &v));
  EXPECT_FALSE(TryParseDouble("nan", &v));
  EXPECT_FALSE(TryParseDouble("inf", &v));
  EXPECT_FALSE(TryParseDouble("-inf", &v));
  EXPECT_FALSE(TryParseDouble("1.0x", &v));
  EXPECT_FALSE(TryParseDouble("", &v));
  EXPECT_FALSE(TryParseDouble("1e999", &v));
}

TEST(ParseDouble, ThrowsWithFileLineAndToken) {
  try {
    ParseDouble("abc", "f.txt", 7, "column 3");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.txt:7: column 3: expected a finite number, found \"abc\"");
  }
}

TEST(SplitList, DropsEmptyItemsAndTrims) {
  EXPECT_EQ(SplitList("09, 10,,"), (std::vector<std::string>{"09", "10"}));
}

TEST(FormatNumber, UsesSignificantDigits) {
  EXPECT_EQ(FormatNumber(0.0123456789, 3), "0.0123");
  EXPECT_EQ(FormatNumber(std::nan(""), 3), "n/a");
}

}  // namespace
}  // namespace idvo

namespace idvo {
namespace {

TEST(FirstInvalidUtf8, FindsTheFirstMalformedSequence) {
  EXPECT_EQ(FirstInvalidUtf8("plain ascii"), std::string_view::npos);
  EXPECT_EQ(FirstInvalidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9a\x97"), std::string_view::npos);
  EXPECT_EQ(FirstInvalidUtf8("{s\xc1q}"), 2u);           // overlong lead byte
  EXPECT_EQ(FirstInvalidUtf8("ab\xe0\x80\x80"), 2u);     // overlong 3-byte form
  EXPECT_EQ(FirstInvalidUtf8("\xed\xa0\x80"), 0u);       // a surrogate
  EXPECT_EQ(FirstInvalidUtf8("x\xf4\x90\x80\x80"), 1u);  // above U+10FFFF
  EXPECT_EQ(FirstInvalidUtf8("ok\xc3"), 2u);             // cut short
  EXPECT_EQ(FirstInvalidUtf8("ok\xe2\x82x"), 2u);        // a bad continuation byte
  EXPECT_EQ(FirstInvalidUtf8("\x80"), 0u);               // a lone continuation byte
}

TEST(ReplaceInvalidUtf8, ReplacesEachMalformedByteAndKeepsTheRest) {
  const std::string fffd = "\xef\xbf\xbd";
  EXPECT_EQ(ReplaceInvalidUtf8("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");
  EXPECT_EQ(ReplaceInvalidUtf8(""), "");
  EXPECT_EQ(ReplaceInvalidUtf8("a\x93"
                               "b"),
            "a" + fffd + "b");
  EXPECT_EQ(ReplaceInvalidUtf8("ok\xc3"), "ok" + fffd);
  // A cut-short sequence loses its lead byte; what follows is read again on its own.
  EXPECT_EQ(ReplaceInvalidUtf8("\xe2\x82x"), fffd + fffd + "x");
  EXPECT_EQ(FirstInvalidUtf8(ReplaceInvalidUtf8("\xff\xfe\xed\xa0\x80z")), std::string_view::npos);
}

}  // namespace
}  // namespace idvo
