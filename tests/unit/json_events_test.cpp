#include "protocol/json_events.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace pdr::protocol;

namespace {

// What the reader reported, one token per value, so that a test can compare it with a literal.
struct Transcript : JsonHandler {
  std::string text;
  void literal() override { text += "lit "; }
  void number(double value, bool is_unsigned, std::uint64_t unsigned_value) override {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    text += std::signbit(value) && value == 0 ? "-0" : buffer;
    if (is_unsigned) text += "u" + std::to_string(unsigned_value);
    text += " ";
  }
  void string(std::string& value) override { text += "'" + value + "' "; }
  void key(std::string& name) override { text += name + ": "; }
  void start_container(bool object) override { text += object ? "{ " : "[ "; }
  void end_container() override { text += "} "; }
};

std::string read(std::string_view json) {
  Transcript t;
  return read_json(json, t) ? t.text : "INVALID";
}

}  // namespace

TEST(JsonEventsTest, ReportsEachValueInDocumentOrder) {
  EXPECT_EQ(read(R"( {"a": [1, -2, 2.5, true, null], "b": {}, "c": []} )"),
            "{ a: [ 1u1 -2 2.5 lit lit } b: { } c: [ } } ");
  EXPECT_EQ(read("\"x\""), "'x' ");
  EXPECT_EQ(read("0"), "0u0 ");
}

TEST(JsonEventsTest, NumbersKeepTheirKindAndExactValue) {
  EXPECT_EQ(read("18446744073709551615"), "1.8446744073709552e+19u18446744073709551615 ");
  EXPECT_EQ(read("18446744073709551616"), "1.8446744073709552e+19 ");  // past uint64: a double
  EXPECT_EQ(read("-9223372036854775808"), "-9.2233720368547758e+18 ");
  EXPECT_EQ(read("-0"), "0 ");  // an integer: nlohmann reads it as int 0
  EXPECT_EQ(read("-0.0"), "-0 ");
  EXPECT_EQ(read("1E2"), "100 ");
  EXPECT_EQ(read("0.1"), "0.10000000000000001 ");
  EXPECT_EQ(read("1e-400"), "0 ");      // underflow is zero, as strtod gives it
  EXPECT_EQ(read("1e400"), "INVALID");  // overflow is refused
  for (const char* bad : {"01", "1.", ".5", "+1", "-", "1e", "1e+", "--1", "0x10", "NaN", "Infinity"}) {
    EXPECT_EQ(read(bad), "INVALID") << bad;
  }
}

TEST(JsonEventsTest, DecodesEscapesAndChecksUtf8) {
  EXPECT_EQ(read(R"("\"\\\/\b\f\n\r\t")"), "'\"\\/\b\f\n\r\t' ");
  EXPECT_EQ(read(R"("\u0041\u00e9\u20AC")"), "'A\xC3\xA9\xE2\x82\xAC' ");
  EXPECT_EQ(read(R"("\ud83d\ude00")"), "'\xF0\x9F\x98\x80' ");  // a surrogate pair
  EXPECT_EQ(read("\"caf\xC3\xA9\""), "'caf\xC3\xA9' ");
  EXPECT_EQ(read(std::string_view("\"\\u0000\"", 8)), std::string("'\0' ", 4));
  for (const char* bad :
       {R"("\ud83d")", R"("\ude00")", R"("\ud83dx")", R"("\x")", R"("\u12")", "\"\x01\"", "\"\xC0\xAF\"",
        "\"\xED\xA0\x80\"", "\"\xF4\x90\x80\x80\"", "\"\xFF\"", "\"\xC3\"", "\"abc"}) {
    EXPECT_EQ(read(bad), "INVALID") << bad;
  }
}

TEST(JsonEventsTest, RefusesAnythingButOneValue) {
  for (const char* bad : {"", " ", "{} {}", "[1,]", "[,1]", "{\"a\"}", "{\"a\":}", "{\"a\":1,}", "{1:2}", "[1 2]",
                          "tru", "nulll", "[", "]", "{\"a\":1"}) {
    EXPECT_EQ(read(bad), "INVALID") << bad;
  }
  EXPECT_EQ(read("\xEF\xBB\xBF[]"), "[ } ");  // a byte order mark is skipped
  EXPECT_EQ(read("\xEF\xBB[]"), "INVALID");
}

TEST(JsonEventsTest, DeepNestingNeedsNoRecursion) {
  const std::size_t depth = 1'000'000;
  std::string deep(depth, '[');
  deep += std::string(depth, ']');
  Transcript t;
  EXPECT_TRUE(read_json(deep, t));
  EXPECT_FALSE(read_json(std::string(depth, '['), t));
}

TEST(JsonEventsTest, DepthScanCountsContainersOutsideStringsOnly) {
  EXPECT_TRUE(json_depth_at_most(R"({"a":[1,{"b":2}]})", 3));
  EXPECT_FALSE(json_depth_at_most(R"({"a":[1,{"b":2}]})", 2));
  EXPECT_TRUE(json_depth_at_most(R"({"a":"[[[[{{{{"})", 1));  // brackets inside a string
  EXPECT_TRUE(json_depth_at_most(R"({"a":"\"[[[["})", 1));    // an escaped quote does not end it
  EXPECT_FALSE(json_depth_at_most(std::string(kMaxJsonDepth + 1, '[')));
  EXPECT_TRUE(json_depth_at_most(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']')));
}
