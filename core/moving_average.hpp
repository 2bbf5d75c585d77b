#pragma once
// Causal moving average of the last N three-axis samples (the smoother after the low-pass).
// Until N samples have arrived since a reset it averages those it has, so a restart does not
// pull the signal towards zero. Delay: (N - 1) / 2 samples.

#include <Eigen/Core>

#include "core/ring_buffer.hpp"

namespace pdr {

class MovingAverage {
 public:
  static constexpr int kMaxSamples = 1000;

  /// Throws std::invalid_argument unless 1 <= samples <= kMaxSamples.
  explicit MovingAverage(int samples = 1);

  int samples() const { return static_cast<int>(window_.capacity()); }

  Eigen::Vector3d update(const Eigen::Vector3d& x);
  void reset();

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(window_, sum_, updates_since_resum_);
  }

 private:
  RingBuffer<Eigen::Vector3d> window_;
  Eigen::Vector3d sum_{0, 0, 0};
  int updates_since_resum_ = 0;  // the running sum is recomputed once per window length,
                                 // so rounding errors cannot accumulate over a long session
};

}  // namespace pdr
