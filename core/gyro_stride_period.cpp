#include "core/gyro_stride_period.hpp"

#include <cmath>
#include <stdexcept>

namespace pdr {

GyroStridePeriod::GyroStridePeriod(const GyroStridePeriodSettings& settings) : settings_(settings) {
  const double all[] = {settings.sample_rate_hz, settings.window_s, settings.min_period_s, settings.max_period_s,
                        settings.min_deviation_rad_s};
  for (double x : all) {
    if (!std::isfinite(x) || x <= 0) throw std::invalid_argument("gyro stride period settings must be positive");
  }
  if (!(settings.min_period_s < settings.max_period_s)) {
    throw std::invalid_argument("gyro stride period: min_period_s must be below max_period_s");
  }
  if (!(settings.min_correlation >= -1 && settings.min_correlation <= 1)) {
    throw std::invalid_argument("gyro stride period: min_correlation must be -1 to 1");
  }
  window_samples_ = static_cast<std::size_t>(std::lround(settings.window_s * settings.sample_rate_hz));
  min_lag_ = static_cast<std::size_t>(std::lround(settings.min_period_s * settings.sample_rate_hz));
  max_lag_ = static_cast<std::size_t>(std::lround(settings.max_period_s * settings.sample_rate_hz));
  // One lag more than the longest, to tell a local maximum at the end of the range.
  if (min_lag_ < 1 || window_samples_ < 2 || window_samples_ + max_lag_ + 1 > kCapacity) {
    throw std::invalid_argument("gyro stride period: window and periods do not fit its history at this rate");
  }
}

void GyroStridePeriod::update(const Eigen::Vector3d& gyro_rad_s) {
  if (!gyro_rad_s.allFinite()) {  // one NaN would poison every correlation over it
    reset();
    return;
  }
  samples_[count_ % kCapacity] = gyro_rad_s;
  ++count_;
}

std::optional<double> GyroStridePeriod::period_s() const {
  const std::size_t used = window_samples_ + max_lag_ + 1;  // the longest lag and one more
  if (count_ < used) return std::nullopt;
  // The main axis: the largest variance over the window (the newest window_samples_).
  const auto n = static_cast<double>(window_samples_);
  const auto sample = [&](std::size_t age) -> const Eigen::Vector3d& {
    return samples_[(count_ - 1 - age) % kCapacity];
  };
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), squares = Eigen::Vector3d::Zero();
  for (std::size_t age = 0; age < window_samples_; ++age) {
    sum += sample(age);
    squares += sample(age).cwiseAbs2();
  }
  const Eigen::Vector3d variance = squares / n - (sum / n).cwiseAbs2();
  int axis = 0;
  const double best_variance = variance.maxCoeff(&axis);
  if (best_variance < settings_.min_deviation_rad_s * settings_.min_deviation_rad_s) return std::nullopt;
  // That axis oldest first, with prefix sums, so that each lag costs one dot product.
  std::array<double, kCapacity> x{};
  std::array<double, kCapacity + 1> prefix{}, prefix_squares{};
  for (std::size_t k = 0; k < used; ++k) {
    x[k] = sample(used - 1 - k)(axis);
    prefix[k + 1] = prefix[k] + x[k];
    prefix_squares[k + 1] = prefix_squares[k] + x[k] * x[k];
  }
  const std::size_t first = used - window_samples_;
  const double sx = prefix[used] - prefix[first];
  const double cxx = prefix_squares[used] - prefix_squares[first] - sx * sx / n;
  const auto correlation = [&](std::size_t lag) {
    const double sy = prefix[used - lag] - prefix[first - lag];
    const double cyy = prefix_squares[used - lag] - prefix_squares[first - lag] - sy * sy / n;
    double sxy = 0;
    for (std::size_t k = first; k < used; ++k) sxy += x[k] * x[k - lag];
    const double cxy = sxy - sx * sy / n;
    return cxx > 0 && cyy > 0 ? cxy / std::sqrt(cxx * cyy) : -1.0;
  };
  // The top of the first lobe of at least min_correlation. One that tops before the range is
  // a stride shorter than min_period_s (a run), whose multiples the range holds: none.
  // The top, not the lobe's first local maximum: with noise, its rising flank has small
  // maxima of its own.
  const double before_range = correlation(min_lag_ - 1);
  if (before_range >= settings_.min_correlation && correlation(min_lag_) <= before_range) return std::nullopt;
  std::optional<std::size_t> top_lag;
  double top = -1;
  for (std::size_t lag = min_lag_; lag <= max_lag_ + 1; ++lag) {
    const double r = correlation(lag);
    if (r >= settings_.min_correlation && r > top) {
      top = r;
      top_lag = lag;
    } else if (top_lag && r < settings_.min_correlation) {
      break;
    }
  }
  // A lobe still rising at the end of the range tops beyond it.
  if (!top_lag || *top_lag > max_lag_) return std::nullopt;
  // Half a stride later the arm or thigh swings the other way: anti-correlated. A multiple of a
  // shorter stride whose own lobe was too narrow to reach the range correlates there (running
  // with the phone in a pocket: strides below the range, lobes at two and three of them).
  if (correlation(*top_lag / 2) >= 0) return std::nullopt;
  return static_cast<double>(*top_lag) / settings_.sample_rate_hz;
}

}  // namespace pdr
