#include "core/stream_stats.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

StreamStats stream_stats(std::span<const double> times_s, const StreamStatsSettings& settings) {
  StreamStats s;
  s.count = times_s.size();
  if (times_s.empty()) return s;
  s.start_s = times_s.front();
  s.duration_s = times_s.back() - times_s.front();
  if (times_s.size() < 2) return s;

  std::vector<double> intervals_s(times_s.size() - 1);
  for (std::size_t i = 1; i < times_s.size(); ++i) intervals_s[i - 1] = times_s[i] - times_s[i - 1];

  double regular_sum_s = 0;
  std::size_t regular = 0;
  for (double dt : intervals_s) {
    s.max_interval_s = std::max(s.max_interval_s, dt);
    if (dt > settings.gap_threshold_s) {
      ++s.gap_count;
      s.gap_total_s += dt;
    } else {
      ++regular;
      regular_sum_s += dt;
    }
  }
  if (regular > 0) {
    const double mean_s = regular_sum_s / static_cast<double>(regular);
    double squares_s2 = 0;
    for (double dt : intervals_s) {
      if (dt <= settings.gap_threshold_s) squares_s2 += (dt - mean_s) * (dt - mean_s);
    }
    s.jitter_s = std::sqrt(squares_s2 / static_cast<double>(regular));
  }

  const auto mid = intervals_s.begin() + static_cast<std::ptrdiff_t>(intervals_s.size() / 2);
  std::nth_element(intervals_s.begin(), mid, intervals_s.end());
  if (*mid > 0) s.rate_hz = 1 / *mid;
  if (s.duration_s > 0) s.mean_rate_hz = static_cast<double>(times_s.size() - 1) / s.duration_s;
  return s;
}

}  // namespace pdr
