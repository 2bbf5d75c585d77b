#pragma once
// One instant of the conditioned inertial streams, on the fixed-rate timeline.

#include <Eigen/Core>

namespace pdr {

struct ImuFrame {
  double t_s = 0;                 // sensor clock, seconds, a multiple of the grid period
  Eigen::Vector3d acc{0, 0, 0};   // m/s^2, device axes, includes gravity; filtered
  Eigen::Vector3d gyro{0, 0, 0};  // rad/s, device axes; filtered
  Eigen::Vector3d mag{0, 0, 0};   // microtesla, device axes, as measured (uncalibrated)
  bool has_gyro = false;          // false: the recording has no gyroscope here
  bool has_mag = false;           // false: the recording has no magnetometer here

  template <class A>
  void visit_state(A& a) {
    a(t_s, acc, gyro, mag, has_gyro, has_mag);
  }
};

}  // namespace pdr
