#include "clients/pdr/args.hpp"

#include <gtest/gtest.h>

using pdr::cli::Args;
using pdr::cli::HelpRequested;
using pdr::cli::Options;
using pdr::cli::UsageError;

namespace {

const Options kOptions{{"model", "FILE", "the model"},
                       {"rate", "HZ", "sampling rate"},
                       {"json", "", "JSON out"},
                       {"shared", "", "add the shared datasets"}};

std::string usage_error(const std::vector<std::string>& words) {
  try {
    Args(words, kOptions);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ArgsTest, SeparatesPositionalsOptionsAndFlags) {
  Args a({"rec", "--model", "m.json", "--json", "--rate=50", "more"}, kOptions);
  ASSERT_EQ(a.positionals(), (std::vector<std::string>{"rec", "more"}));
  EXPECT_EQ(a.option("model"), "m.json");
  EXPECT_TRUE(a.flag("json"));
  EXPECT_FALSE(a.flag("shared"));
  EXPECT_EQ(a.number("rate"), 50.0);
  EXPECT_FALSE(a.option("out").has_value());
  EXPECT_EQ(Args({"--rate", "-3"}, kOptions).number("rate"), -3.0);
}

TEST(ArgsTest, RejectsMissingValueAndBadNumber) {
  EXPECT_NE(usage_error({"--model"}).find("--model"), std::string::npos);
  Args a({"--rate", "5x"}, kOptions);
  EXPECT_THROW(a.number("rate"), UsageError);
  EXPECT_THROW(a.expect_positionals(1, 1, "x"), UsageError);
}

// A mistyped option is an error that names it, before any work: as a flag it would silently
// leave the setting it meant at its default.
TEST(ArgsTest, AnUndeclaredOptionOrAValuedFlagIsAUsageError) {
  EXPECT_NE(usage_error({"rec", "--no-hardiron-refinement"}).find("--no-hardiron-refinement"), std::string::npos);
  EXPECT_EQ(usage_error({"--json=yes"}), "--json takes no value");
  EXPECT_EQ(usage_error({"-", "-1.5"}), "");  // a lone dash or a negative number is a positional
}

TEST(ArgsTest, HelpSaysWhatEachOptionDoesWhateverElseIsThere) {
  for (const auto& words : {std::vector<std::string>{"--help"}, {"rec", "--bogus", "-h"}}) {
    try {
      Args(words, kOptions);
      FAIL() << "no help";
    } catch (const HelpRequested& e) {
      const std::string help = e.what();
      for (const char* line : {"--model FILE", "the model", "--rate HZ", "--json", "JSON out", "-h,--help"}) {
        EXPECT_NE(help.find(line), std::string::npos) << line << " not in\n" << help;
      }
    }
  }
}
