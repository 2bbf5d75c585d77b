#pragma once
// Whether the compass may correct the heading: its north must stay put while the gyroscope
// turns.
//
// A compass with the wrong hard iron (no calibration yet, a phone whose offset is hundreds of
// microtesla) does not turn when the walker turns, or turns by the wrong amount; corrected by
// it, a walk of loops comes out as a straight line. In a frame the gyroscope holds still (the
// attitude filter's world frame) the Earth's field points one way, so the direction of each
// stride's horizontal field in that frame must stay constant while the phone turns; with a
// wrong hard iron it turns with the phone. Its spread about its circular mean over the strides
// of a short window is the test: short, because the gyro-carried frame drifts (by up to a few
// degrees per second in a pocket). It can be judged only over a window that turned through
// enough of a circle (a walk straight on agrees with any compass): until then the verdict stays
// what it was, and a compass not yet judged is believed. Not believing it until judged would
// also refuse the streams the operating system has calibrated already, for as long as the walk
// goes straight on; an uncalibrated one is judged within the first turn.

#include <cstddef>

#include "core/ring_buffer.hpp"

namespace pdr {

struct CompassCheckSettings {
  double window_s = 12;         // seconds of strides judged together
  double min_span_rad = 1.5;    // the window's gyro rotation must span this much (86 degrees)
  double max_spread_rad = 0.4;  // RMS spread of north in the gyro frame for a good compass; a
                                // compass that does not turn at all spreads by 0.43 over 1.5 rad
};

inline constexpr CompassCheckSettings kDefaultCompassCheckSettings{};

class CompassCheck {
 public:
  enum class Verdict { Unjudged, Consistent, Inconsistent };
  static constexpr std::size_t kMaxStrides = 64;  // more than a window's strides, running

  explicit CompassCheck(const CompassCheckSettings& settings = kDefaultCompassCheckSettings);

  /// One undisturbed stride: its end time (seconds), the gyroscope's rotation about the
  /// vertical (radians, any fixed origin, not wrapped) and the direction of the stride's
  /// horizontal field in the gyro-held frame (radians). Non-finite values are ignored.
  void add(double t_s, double gyro_rotation_rad, double north_rad);

  Verdict verdict() const { return verdict_; }
  bool trusted() const { return verdict_ != Verdict::Inconsistent; }
  /// The last judged window's RMS spread of north, radians; 0 before any.
  double spread_rad() const { return spread_rad_; }
  /// Forgets the window and the verdict (the compass changed: a new calibration).
  void reset();

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(window_, verdict_, spread_rad_);
  }

 private:
  struct Stride {
    double t_s = 0;
    double gyro_rad = 0;
    double north_rad = 0;

    template <class A>
    void visit_state(A& a) {
      a(t_s, gyro_rad, north_rad);
    }
  };

  void judge();

  CompassCheckSettings settings_;
  RingBuffer<Stride> window_;
  Verdict verdict_ = Verdict::Unjudged;
  double spread_rad_ = 0;
};

}  // namespace pdr
