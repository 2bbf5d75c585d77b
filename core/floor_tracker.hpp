#pragma once
// The floor a walker is on, from the barometer. Air pressure falls about 0.12 hPa per metre
// up, so a storey is a few tenths of a hectopascal: a change of floor stands well clear of the
// sensor's noise, while the weather moves pressure by about 1 hPa an hour, several metres
// over a long walk. So the height is taken against the level of the floor the walker is on,
// and that level follows the pressure slowly while the height holds still near it.
//
// The floor changes as soon as the height has gone more than half a storey (and a margin)
// past the level of the floor it was on, so the floor is right from the moment the walker
// arrives; stairs and lifts alike (telling them apart takes the steps: core/pipeline). Once
// the height holds still again near a floor's expected level, that floor's level is taken
// from the measured height, so a storey taller or shorter than the setting does not add up
// over several floors.

#include <Eigen/Core>
#include <optional>

#include "core/ring_buffer.hpp"

namespace pdr {

/// Floor numbers run from -kMaxFloorNumber to kMaxFloorNumber (the tallest buildings have
/// under two hundred storeys); the tracker holds its floor within them.
inline constexpr int kMaxFloorNumber = 200;

struct FloorTrackerSettings {
  double floor_height_m = 3.0;  // one storey, floor to floor; a site sets its own
  double smoothing_s = 1.0;     // time constant of the height's low-pass: the sensor's noise
  double change_margin = 0.1;   // storeys past the half-way height before the floor changes
  double still_s = 4.0;         // the height holds still when it stays within still_band_m
  double still_band_m = 0.5;    //   over still_s seconds (stairs climb faster than this)
  // Storeys from a floor's expected level where the height may settle on it: wider than a
  // storey height guessed 30 % wrong, narrower than a landing half-way up the stairs.
  double level_band = 0.4;
  double drift_s = 60.0;    // time constant with which a still floor's level follows
  double max_gap_s = 10.0;  // a longer silence restarts the low-pass (the level is kept)
};
inline constexpr FloorTrackerSettings kDefaultFloorTrackerSettings{};

/// A change of floor, reported once when it happens.
struct FloorChange {
  double t_s = 0;
  int from = 0;
  int to = 0;
};

class FloorTracker {
 public:
  /// Throws std::invalid_argument for a setting out of its range (a storey of 1 to 20 m, times
  /// of 0.1 to 600 s, the margin 0 to 0.4 storeys, the level band 0 to 0.45).
  explicit FloorTracker(const FloorTrackerSettings& settings = kDefaultFloorTrackerSettings, int start_floor = 0);

  /// Starts over on `floor`: the next pressure becomes that floor's level.
  void reset(int floor);

  /// One barometer reading. Returns the change of floor it makes, if any. A reading that is not
  /// a pressure (non-finite time, outside 300-1100 hPa: plausible()) is ignored; the caller
  /// counts it. One older than the last is a clock that jumped back, and restarts the low-pass
  /// as a long silence does.
  std::optional<FloorChange> push(double t_s, double pressure_hpa);
  /// Whether push() would take this reading.
  static bool plausible(double pressure_hpa) { return pressure_hpa > 300 && pressure_hpa < 1100; }

  int floor() const { return floor_; }
  /// Smoothed height above the first reading since the reset, metres (0 before any).
  double height_m() const { return smoothed_m_; }
  /// Metres per second up over the last still_s seconds (0 until that long has been seen).
  double vertical_rate_m_s() const;
  bool has_pressure() const { return reference_hpa_.has_value(); }

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(floor_, anchor_floor_, anchor_m_, reference_hpa_, smoothed_m_, last_t_s_, recent_, next_keep_t_s_);
  }

 private:
  bool still() const;
  void follow_level(double dt_s);

  FloorTrackerSettings settings_;
  int floor_ = 0;
  int anchor_floor_ = 0;  // the last floor the height held still on
  double anchor_m_ = 0;   // and its level, metres above the reference
  std::optional<double> reference_hpa_;
  double smoothed_m_ = 0;
  std::optional<double> last_t_s_;
  RingBuffer<Eigen::Vector2d> recent_;  // (time, smoothed height) every kKeep_s over the last still_s
  double next_keep_t_s_ = 0;
};

}  // namespace pdr
