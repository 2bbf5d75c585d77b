#include "clients/pdr/args.hpp"

#include <gtest/gtest.h>

using pdr::cli::Args;
using pdr::cli::UsageError;

TEST(ArgsTest, SeparatesPositionalsOptionsAndFlags) {
  Args a({"rec", "--model", "m.json", "--json", "--rate=50"}, {"model", "rate"});
  ASSERT_EQ(a.positionals().size(), 1u);
  EXPECT_EQ(a.positionals()[0], "rec");
  EXPECT_EQ(a.option("model"), "m.json");
  EXPECT_TRUE(a.flag("json"));
  EXPECT_EQ(a.number("rate"), 50.0);
  EXPECT_FALSE(a.option("out").has_value());
}

TEST(ArgsTest, RejectsMissingValueAndBadNumber) {
  EXPECT_THROW(Args({"--model"}, {"model"}), UsageError);
  Args a({"--rate", "5x"}, {"rate"});
  EXPECT_THROW(a.number("rate"), UsageError);
  EXPECT_THROW(a.expect_positionals(1, 1, "x"), UsageError);
}
