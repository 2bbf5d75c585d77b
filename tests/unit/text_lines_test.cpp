#include "protocol/text_lines.hpp"

#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr::protocol;

TEST(TextLinesTest, ReadsLinesWithNumbersAndFlagsAnUnterminatedLastLine) {
  LineReader reader("a\r\nb\n\nc");
  auto a = reader.next();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->text, "a");
  EXPECT_EQ(a->number, 1u);
  EXPECT_TRUE(a->terminated);
  EXPECT_EQ(reader.next()->text, "b");
  EXPECT_EQ(reader.next()->text, "");
  auto c = reader.next();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->text, "c");
  EXPECT_EQ(c->number, 4u);
  EXPECT_FALSE(c->terminated);
  EXPECT_FALSE(reader.next());
}

TEST(TextLinesTest, SplitsFieldsKeepingEmptyOnesAndWhitespaceRuns) {
  std::vector<std::string_view> f;
  split_fields("MAGN; 1.5;;x ;", ';', f);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[1], "1.5");
  EXPECT_EQ(f[2], "");
  EXPECT_EQ(f[3], "x");
  EXPECT_EQ(f[4], "");
  split_whitespace("  1 \t 2   3 ", f);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], "1");
  EXPECT_EQ(f[2], "3");
}

TEST(TextLinesTest, ParsesNumbersStrictly) {
  EXPECT_EQ(parse_double("-2.5e-3"), -2.5e-3);
  EXPECT_EQ(parse_double("590886278292315"), 590886278292315.0);
  for (const char* bad : {"", "1.5x", "x1", "nan", "NaN", "inf", "-inf", "1e999", " 1", "1,5", "+1"}) {
    EXPECT_FALSE(parse_double(bad)) << bad;
  }
  EXPECT_EQ(parse_int64("-2"), -2);
  EXPECT_FALSE(parse_int64("1.5"));
  EXPECT_FALSE(parse_int64("99999999999999999999"));
}

TEST(TextLinesTest, SkipCounterSummarisesByReasonWithTheFirstLine) {
  SkipCounter counter("acc.txt");
  for (int i = 0; i < 37; ++i) counter.accept();
  counter.skip(TextLine{"1 x 2", 17, true}, skip_reason::kNotANumber, "1 x 2");
  counter.skip(TextLine{"1 y 2", 20, true}, skip_reason::kNotANumber, "1 y 2");
  counter.skip(TextLine{"0.5 1 2 3", 30, true}, skip_reason::kTimeBackwards);
  std::vector<std::string> problems;
  counter.report(problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0],
            "acc.txt: 3 of 40 lines skipped (2 not a finite number, first at line 17: '1 x 2'; "
            "1 time not increasing (sample dropped), first at line 30)");
}

TEST(TextLinesTest, SkipCounterThrowsOverTenPercentButToleratesOneBadLine) {
  SkipCounter tiny("tiny.txt");
  tiny.accept();
  tiny.skip_malformed(TextLine{"1 2", 2, false}, skip_reason::kFieldCount);
  std::vector<std::string> problems;
  EXPECT_NO_THROW(tiny.report(problems));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("1 truncated last line, first at line 2"), std::string::npos) << problems[0];

  SkipCounter bad("bad.txt", "ACCE");
  for (int i = 0; i < 17; ++i) bad.accept();
  for (std::size_t line = 5; line < 8; ++line) bad.skip(TextLine{"x", line, true}, skip_reason::kFieldCount);
  try {
    bad.report(problems);
    FAIL() << "3 bad lines of 20 should throw";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file, "bad.txt");
    EXPECT_EQ(e.line, 5u);
    EXPECT_NE(std::string(e.what()).find("ACCE: 3 of 20 lines skipped"), std::string::npos) << e.what();
  }
}
