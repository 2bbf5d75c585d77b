#include <gtest/gtest.h>

#include <exception>

#include "tests/support/run_info.hpp"

using pdr::test::run_info;

TEST(CmdInfoTest, MissingPathIsAnError) { EXPECT_THROW(run_info({"/nonexistent/recording"}), std::exception); }
