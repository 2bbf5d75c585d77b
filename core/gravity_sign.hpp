#pragma once
// Which way a phone app's gravity points in the phone's frame: up (+1), as Android's
// accelerometer reads it (a phone lying face up reads +9.81 m/s^2 on z), or down (-1), as
// iOS's Core Motion gives it and Sensor Logger passes it on while its "Standardise Units &
// Frames" switch is off, its default.
//
// Nothing in the accelerometer and the gyroscope can tell: turning every acceleration round
// keeps its magnitude, its steps, and its rotation with the gyroscope (gravity in the phone's
// frame turns as dg/dt = -w x g, and so does -g). The Earth's magnetic field does not turn
// round with it: it dips below the horizon in the northern magnetic hemisphere and above it
// in the southern, by 50 to 75 degrees where most people live, so the cosine between the
// gravity as read and the field is about -0.8 in the north with gravity up, +0.8 with it
// down. Near the magnetic equator the field is almost level and the dip cannot tell.

#include <Eigen/Core>
#include <cstddef>

namespace pdr {

struct GravitySignSettings {
  // |mean cosine| for a verdict: a dip of 30 degrees or more. A walk's own accelerations and
  // the field's disturbances indoors bring the mean of a real walk's 60-degree dip down to
  // between 0.6 and 1 (tests/dataset/gravity_sign_dataset_test.cpp).
  double min_mean_cosine = 0.5;
  std::size_t min_pairs = 20;  // readings, at the least
};

inline constexpr GravitySignSettings kDefaultGravitySignSettings{};

class GravitySign {
 public:
  static constexpr double kMinEarthFieldUt = 20;
  static constexpr double kMaxEarthFieldUt = 70;

  /// One gravity reading as the app gave it, and the magnetometer's at about the same time.
  /// The field must be the device-calibrated one: a raw magnetometer's own offset can
  /// outweigh the Earth's field. A field no Earth's could be (a magnet's nearby), a zero or a
  /// non-finite vector is skipped.
  void add(const Eigen::Vector3d& gravity, const Eigen::Vector3d& field);
  void merge(const GravitySign& other);
  /// +1 (gravity reads up), -1 (down), 0 (not enough readings, or a field too level);
  /// `northern`: the phone is in the northern magnetic hemisphere.
  int sign(bool northern, const GravitySignSettings& settings = kDefaultGravitySignSettings) const;
  std::size_t pairs() const { return pairs_; }
  double mean_cosine() const { return pairs_ ? sum_cosine_ / static_cast<double>(pairs_) : 0.0; }

 private:
  double sum_cosine_ = 0;
  std::size_t pairs_ = 0;
};

}  // namespace pdr
