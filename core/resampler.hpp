#pragma once
// Linear interpolation of one three-axis stream onto a fixed-rate grid on the sensor clock.
// Grid point k is at t = k / output_rate_hz, so every stream resampled at the same rate
// lands on the same times and streams align by index. An interval longer than max_gap_s
// between two samples is a gap: nothing is interpolated across it and the stream restarts
// at the sample after it.
//
// Causal: grid point k goes out when the first sample at or after its time arrives, i.e. at
// most one input interval late. No heap.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

namespace pdr {

/// One value on the grid: time index / rate_hz.
struct GridSample {
  std::int64_t index = 0;
  Eigen::Vector3d value{0, 0, 0};

  template <class A>
  void visit_state(A& a) {
    a(index, value);
  }
};

class Resampler {
 public:
  /// Sensor times beyond this many seconds are rejected: they are corrupt, and their grid
  /// index would not fit in 64 bits at any sensible rate. Unix-epoch seconds (a phone that
  /// stamps its samples with the wall clock) are well inside it.
  static constexpr double kMaxAbsTime_s = 1e10;

  static constexpr double kMaxRate_hz = 1e6;

  enum class Step {
    Rejected,   // non-finite time or value, or time not after the previous sample's
    Started,    // first sample since construction or restart()
    Continued,  // interpolated from the previous sample
    AfterGap,   // the interval since the previous sample exceeded max_gap_s: restarted here
  };

  /// Throws std::invalid_argument unless both are positive and finite and the rate is at
  /// most kMaxRate_hz.
  explicit Resampler(double output_rate_hz = 100, double max_gap_s = 0.2);

  /// What push() would do with a sample at `t_s`, without changing anything.
  Step classify(double t_s) const;

  /// Feeds one sample; calls emit(const GridSample&) for each grid point it completes, in
  /// order. Returns what happened (Rejected samples change nothing).
  template <class Emit>
  Step push(double t_s, const Eigen::Vector3d& value, Emit&& emit);

  /// Forgets the previous sample; the next one starts a new segment.
  void restart() { last_.reset(); }

  double output_rate_hz() const { return rate_hz_; }
  double grid_time_s(std::int64_t index) const { return static_cast<double>(index) / rate_hz_; }
  /// Time of the last accepted sample; grid points up to it have all been emitted.
  std::optional<double> last_time_s() const { return last_ ? std::optional<double>(last_->t_s) : std::nullopt; }

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(last_, next_index_);
  }

 private:
  // A sample within this fraction of a grid period after a grid point counts as on it
  // (absorbs the rounding of k / rate).
  static constexpr double kOnGridTolerance = 1e-6;

  struct Last {
    double t_s;
    Eigen::Vector3d value;

    template <class A>
    void visit_state(A& a) {
      a(t_s, value);
    }
  };

  double rate_hz_;
  double max_gap_s_;
  std::optional<Last> last_;
  std::int64_t next_index_ = 0;  // first grid point not yet emitted in this segment
};

template <class Emit>
Resampler::Step Resampler::push(double t_s, const Eigen::Vector3d& value, Emit&& emit) {
  Step step = classify(t_s);
  if (step == Step::Rejected || !value.allFinite()) return Step::Rejected;
  if (step != Step::Continued) {
    next_index_ = static_cast<std::int64_t>(std::ceil(t_s * rate_hz_ - kOnGridTolerance));
    last_ = Last{t_s, value};
  }
  const auto last_index = static_cast<std::int64_t>(std::floor(t_s * rate_hz_ + kOnGridTolerance));
  const double span_s = t_s - last_->t_s;
  for (; next_index_ <= last_index; ++next_index_) {
    const double w = span_s > 0 ? std::clamp((grid_time_s(next_index_) - last_->t_s) / span_s, 0.0, 1.0) : 1.0;
    emit(GridSample{next_index_, last_->value + w * (value - last_->value)});
  }
  last_ = Last{t_s, value};
  return step;
}

}  // namespace pdr
