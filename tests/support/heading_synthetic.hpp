#pragma once
// Synthetic walking strides for the heading tests: a phone with a known orientation carried
// by a walker with a known heading, in a known magnetic field.

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/imu_frame.hpp"

namespace pdr::synthetic {

struct SyntheticWalk {
  double heading_rad = 0;                                          // walking direction, clockwise from north
  Eigen::Matrix3d device_in_walker = Eigen::Matrix3d::Identity();  // device axes in (right, forward, up)
  Eigen::Vector3d field_enu_ut{0, 20, -40};                        // east, north, up; dip 63.4 deg
  double stride_s = 1.2;
  double rate_hz = 100;
  double forward_amplitude = 1.5;   // m/s^2, at the step frequency
  double vertical_amplitude = 2.5;  // m/s^2, at the step frequency
  double lateral_amplitude = 0.3;   // m/s^2, at the stride frequency
  // Gyro about the walker's right axis (rad/s): a flexion half-sine peaking at
  // thigh_peak_rad_s for 40% of the stride, then an extension half-sine reaching
  // thigh_trough_rad_s (negative). The orientation itself is kept fixed.
  double thigh_peak_rad_s = 0;
  double thigh_trough_rad_s = 0;
  // Gyro about the walker's right axis at the step frequency, rad/s: the part of a swinging
  // arm's rotation that the ArmSwing cue reads, a quarter step ahead of the vertical
  // acceleration (as measured on tyrex-attitude Swinging). Zero-mean, and kept small so that
  // the phone the synthetic holds still barely moves the attitude filter.
  double arm_rate_rad_s = 0;

  // Device axes to ENU: walker (right, forward, up) to ENU is a rotation by -heading about up.
  Eigen::Matrix3d device_to_enu() const {
    return Eigen::AngleAxisd(-heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * device_in_walker;
  }

  std::vector<ImuFrame> stride(double t0_s) const {
    std::vector<ImuFrame> frames;
    const Eigen::Matrix3d to_device = device_to_enu().transpose();
    const Eigen::Matrix3d walker_to_enu = Eigen::AngleAxisd(-heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto n = static_cast<int>(std::lround(stride_s * rate_hz));
    for (int i = 0; i < n; ++i) {
      const double t = t0_s + i / rate_hz;
      const double phase = 2 * std::numbers::pi * (t - t0_s) / stride_s;
      const Eigen::Vector3d walker_acc(lateral_amplitude * std::sin(phase), forward_amplitude * std::sin(2 * phase),
                                       9.81 + vertical_amplitude * std::cos(2 * phase));
      ImuFrame f;
      f.t_s = t;
      f.acc = to_device * walker_to_enu * walker_acc;
      f.mag = to_device * field_enu_ut;
      f.has_mag = true;
      f.has_gyro = true;
      // Swing (positive, about the right axis) for 40% of the stride, stance for 60%.
      const double u = (t - t0_s) / stride_s;
      const double w = u < 0.4 ? thigh_peak_rad_s * std::sin(std::numbers::pi * u / 0.4)
                               : thigh_trough_rad_s * std::sin(std::numbers::pi * (u - 0.4) / 0.6);
      f.gyro = to_device * walker_to_enu * Eigen::Vector3d(w + arm_rate_rad_s * std::sin(2 * phase), 0, 0);
      frames.push_back(f);
    }
    return frames;
  }
};

}  // namespace pdr::synthetic
