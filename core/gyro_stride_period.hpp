#pragma once
// Stride period from the gyroscope: a swinging arm, or the thigh a phone sits on in a pocket,
// turns forth and back once per stride, so the device's rotation rate about its main axis
// repeats with the stride period even where |acc| shows one peak per stride instead of one
// per step (a slow swinging walk: long strides, one broad |acc| hump
// each). The step detector asks it whether a long gap between two peaks was one stride.
//
// The period is the lag (within [min_period_s, max_period_s]) at the top of the first lobe
// of at least min_correlation in the normalised autocorrelation of the axis that varies most
// over the last window_s; nothing when that lobe tops below min_period_s, or correlates
// positively half its lag back (a run's stride, whose multiples would otherwise pass for
// one). It needs window_s plus max_period_s of samples since the last reset (4.4 s by
// default). Computed on demand (at most some 10^5 multiply-adds); bounded memory, no heap.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>

namespace pdr {

struct GyroStridePeriodSettings {
  double sample_rate_hz = 100;       // Hz: the conditioned grid (core/conditioning)
  double window_s = 2.0;             // seconds: the stretch correlated with its lagged copy
  double min_period_s = 0.8;         // seconds: shorter periods are steps, or running strides,
                                     // which have a peak per step anyway
  double max_period_s = 2.4;         // seconds: two of the step detector's longest steps
  double min_correlation = 0.6;      // normalised. On tyrex-attitude's walks a stride is found
                                     // nearly all along the swinging ones, mostly in a pocket
  double min_deviation_rad_s = 0.3;  // rad/s: the main axis must swing (a phone at rest or
                                     // carried without swinging has no stride period)
};

inline constexpr GyroStridePeriodSettings kDefaultGyroStridePeriodSettings{};

class GyroStridePeriod {
 public:
  // Samples kept: a window and its longest lag at 100 Hz.
  static constexpr std::size_t kCapacity = 512;

  /// Throws std::invalid_argument for settings that are not positive and finite, whose
  /// periods are not ordered, or whose window and longest lag exceed kCapacity samples.
  explicit GyroStridePeriod(const GyroStridePeriodSettings& settings = kDefaultGyroStridePeriodSettings);

  /// One sample of the rotation rate (rad/s, device axes) on the fixed grid. A non-finite one
  /// restarts the history, as reset() does.
  void update(const Eigen::Vector3d& gyro_rad_s);
  /// Forgets the samples (a gap in the frames, or no gyroscope).
  void reset() { count_ = 0; }

  /// Seconds per stride over the last window, or nothing when the history is too short or the
  /// rotation does not repeat.
  std::optional<double> period_s() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(samples_, count_);
  }

 private:
  GyroStridePeriodSettings settings_;
  std::size_t window_samples_ = 0, min_lag_ = 0, max_lag_ = 0;
  std::array<Eigen::Vector3d, kCapacity> samples_{};
  std::size_t count_ = 0;  // samples since the last reset
};

}  // namespace pdr
