#include "core/error_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace pdr {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = std::min(lo + 1, values.size() - 1);
  const double frac = rank - static_cast<double>(lo);
  return values[lo] + frac * (values[hi] - values[lo]);
}

ErrorStats error_stats(const std::vector<double>& errors) {
  ErrorStats s;
  if (errors.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {0, nan, nan, nan, nan, nan};
  }
  std::vector<double> abs_errors(errors.size());
  std::transform(errors.begin(), errors.end(), abs_errors.begin(), [](double e) { return std::abs(e); });
  s.count = abs_errors.size();
  s.mean = std::accumulate(abs_errors.begin(), abs_errors.end(), 0.0) / static_cast<double>(s.count);
  s.p50 = percentile(abs_errors, 50);
  s.p75 = percentile(abs_errors, 75);
  s.p95 = percentile(abs_errors, 95);
  s.max = *std::max_element(abs_errors.begin(), abs_errors.end());
  return s;
}

}  // namespace pdr
