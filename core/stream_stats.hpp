#pragma once
// Timing statistics of one timestamped stream (rate, jitter, gaps, duration), for
// reporting what a recording holds and spotting streams that need care.

#include <cstddef>
#include <span>
#include <vector>

namespace pdr {

struct StreamStatsSettings {
  double gap_threshold_s = 0.2;  // an interval longer than this is a gap, seconds
};

inline constexpr StreamStatsSettings kDefaultStreamStatsSettings{};

struct StreamStats {
  std::size_t count = 0;
  double start_s = 0;         // first sample time, seconds (stream's clock)
  double duration_s = 0;      // last minus first sample time, seconds
  double rate_hz = 0;         // 1 / median interval: the nominal rate, robust to gaps
  double mean_rate_hz = 0;    // (count - 1) / duration, lowered by gaps and drops
  double jitter_s = 0;        // standard deviation of the intervals that are not gaps, seconds
  double max_interval_s = 0;  // longest interval, seconds
  std::size_t gap_count = 0;  // intervals longer than the gap threshold
  double gap_total_s = 0;     // summed length of those intervals, seconds
};

/// Statistics of sample times in increasing order (seconds). Zero rates for fewer than two.
StreamStats stream_stats(std::span<const double> times_s,
                         const StreamStatsSettings& settings = kDefaultStreamStatsSettings);

/// Same, for any stream of samples with a `t_s` member (Vec3Sample, MocapPose, ...).
template <class Sample>
StreamStats stream_stats(const std::vector<Sample>& samples,
                         const StreamStatsSettings& settings = kDefaultStreamStatsSettings) {
  std::vector<double> times_s;
  times_s.reserve(samples.size());
  for (const auto& s : samples) times_s.push_back(s.t_s);
  return stream_stats(std::span<const double>(times_s), settings);
}

}  // namespace pdr
