#pragma once
// Summary statistics of an error sample: mean and percentiles, as the paper's tables report.

#include <vector>

namespace pdr {

/// Linear-interpolated percentile (p in [0, 100]) of `values`; NaN when empty.
double percentile(std::vector<double> values, double p);

struct ErrorStats {
  std::size_t count = 0;
  double mean = 0;
  double p50 = 0;
  double p75 = 0;
  double p95 = 0;
  double max = 0;
};

/// Stats of absolute values; all NaN (count 0) when empty.
ErrorStats error_stats(const std::vector<double>& errors);

}  // namespace pdr
