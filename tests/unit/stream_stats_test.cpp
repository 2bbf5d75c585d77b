#include "core/stream_stats.hpp"

#include <gtest/gtest.h>

#include "core/recording.hpp"

using pdr::stream_stats;
using pdr::StreamStats;

TEST(StreamStatsTest, RegularStreamWithOneGap) {
  std::vector<double> t;
  for (int i = 0; i < 100; ++i) t.push_back(10 + 0.01 * i);     // 100 Hz for 0.99 s
  for (int i = 0; i < 100; ++i) t.push_back(11.49 + 0.01 * i);  // after a 0.5 s gap
  const StreamStats s = stream_stats(std::span<const double>(t));
  EXPECT_EQ(s.count, 200u);
  EXPECT_DOUBLE_EQ(s.start_s, 10);
  EXPECT_NEAR(s.duration_s, 2.48, 1e-9);
  EXPECT_NEAR(s.rate_hz, 100, 1e-6);
  EXPECT_NEAR(s.mean_rate_hz, 199 / 2.48, 1e-6);
  EXPECT_EQ(s.gap_count, 1u);
  EXPECT_NEAR(s.gap_total_s, 0.5, 1e-9);
  EXPECT_NEAR(s.max_interval_s, 0.5, 1e-9);
  EXPECT_LT(s.jitter_s, 1e-9);  // the gap is not jitter
}

TEST(StreamStatsTest, JitterIsTheStandardDeviationOfIntervals) {
  // Intervals alternate 9 ms and 11 ms: mean 10 ms, standard deviation 1 ms.
  std::vector<pdr::Vec3Sample> samples;
  double t = 0;
  for (int i = 0; i < 101; ++i) {
    samples.push_back({t, {0, 0, 0}});
    t += i % 2 ? 0.011 : 0.009;
  }
  const StreamStats s = stream_stats(samples);
  EXPECT_NEAR(s.jitter_s, 0.001, 1e-9);
  EXPECT_EQ(s.gap_count, 0u);
  EXPECT_NEAR(s.mean_rate_hz, 100, 1e-6);
}

TEST(StreamStatsTest, GapThresholdIsASetting) {
  const std::vector<double> t{0, 0.1, 0.2, 0.5};
  EXPECT_EQ(stream_stats(std::span<const double>(t)).gap_count, 1u);
  EXPECT_EQ(stream_stats(std::span<const double>(t), {.gap_threshold_s = 0.05}).gap_count, 3u);
}

TEST(StreamStatsTest, EmptyAndSingleSample) {
  const StreamStats empty = stream_stats(std::span<const double>());
  EXPECT_EQ(empty.count, 0u);
  EXPECT_EQ(empty.rate_hz, 0);
  const std::vector<double> one{3.5};
  const StreamStats single = stream_stats(std::span<const double>(one));
  EXPECT_EQ(single.count, 1u);
  EXPECT_EQ(single.start_s, 3.5);
  EXPECT_EQ(single.duration_s, 0);
  EXPECT_EQ(single.rate_hz, 0);
}
