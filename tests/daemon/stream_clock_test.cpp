#include "server/stream_clock.hpp"

#include <gtest/gtest.h>

#include <limits>

using pdr::server::StreamClock;

TEST(StreamClockTest, TheBatchWithTheLeastLatencyGivesTheOffset) {
  StreamClock clock;
  EXPECT_FALSE(clock.unix_s(10.0));
  // A phone clock since boot; batches arrive 0.3, 0.1 and 0.5 s after their newest sample.
  clock.on_batch(100.0, 1'700'000'000.3 - 1000 + 100);
  clock.on_batch(101.0, 1'700'000'000.1 - 1000 + 101);
  clock.on_batch(102.0, 1'700'000'000.5 - 1000 + 102);
  ASSERT_TRUE(clock.unix_s(150.0));
  EXPECT_NEAR(*clock.unix_s(150.0), 1'700'000'000.1 - 1000 + 150, 1e-6);
}

TEST(StreamClockTest, APhoneThatSendsUtcKeepsItsOwnClock) {
  StreamClock clock;
  clock.on_batch(1'700'000'000.0, 1'700'000'002.5);  // 2.5 s of network and batching
  EXPECT_DOUBLE_EQ(*clock.unix_s(1'700'000'010.0), 1'700'000'010.0);
}

TEST(StreamClockTest, AClockThatJumpsBackStartsTheMappingAgain) {
  StreamClock clock;
  clock.on_batch(5000.0, 1'700'000'000.0);
  // The phone restarted: its clock is at 20 s, a minute later.
  clock.on_batch(20.0, 1'700'000'060.0);
  EXPECT_NEAR(*clock.unix_s(21.0), 1'700'000'061.0, 1e-6);
  // A late (reordered) batch from before says nothing new.
  clock.on_batch(19.0, 1'700'000'065.0);
  EXPECT_NEAR(*clock.unix_s(21.0), 1'700'000'061.0, 1e-6);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  clock.on_batch(nan, 1'700'000'070.0);
  EXPECT_NEAR(*clock.unix_s(21.0), 1'700'000'061.0, 1e-6);
  EXPECT_FALSE(clock.unix_s(nan));
  clock.reset();
  EXPECT_FALSE(clock.unix_s(21.0));
}
