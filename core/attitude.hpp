#pragma once
// Attitude of the phone, per stride and per frame, in device axes (Android: x right, y up the
// screen, z out of the screen).
//  - up_from_mean_acc(): the gravity direction from the mean acceleration over one stride
//    (the paper's eq. 5): the periodic walking accelerations average out over a stride.
//  - up_from_gyro_stabilised_mean(): the same mean taken in a frame the gyroscope holds still
//    over the stride, where the walking accelerations do average out even while the phone turns.
//  - AttitudeFilter: a gyro+accelerometer (Mahony-style) filter, for comparison and for the
//    gyro-integrated heading change that carries the heading through magnetic disturbances.
//  - earth_axes(): east, north and up in device axes from gravity and the tilt-compensated
//    magnetic field (eq. 9-10); heading_of() measures a device vector against them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "core/imu_frame.hpp"

namespace pdr {

/// Unit vector pointing up (against gravity) in device axes: the normalised mean
/// accelerometer reading over `frames` (eq. 5). nullopt when there are no frames, a reading
/// is not finite, or the mean is under 1 m/s^2 (free fall, nonsense).
std::optional<Eigen::Vector3d> up_from_mean_acc(std::span<const ImuFrame> frames);

/// Unit vector pointing up in device axes, averaged over the stride like the device-axes
/// readings it goes with. Eq. 5 assumes the accelerations other than gravity average out over a
/// stride, which holds in a frame fixed to the room but not in device axes while the phone turns:
/// a swinging hand's centripetal acceleration points at the shoulder all stride long, and on
/// tyrex-attitude's Swinging walks the stride mean tilts visibly from the captured up, and the
/// field's steep dip turns that tilt into a larger error of heading.
/// Here each reading is rotated into the stride's first frame with the gyroscope, the mean there
/// is gravity, and that up is rotated back into every frame and averaged in device axes (much
/// closer to the captured up on the same walks). nullopt where up_from_mean_acc() gives none,
/// or a frame has no finite gyroscope reading, or frames are more than `max_gap_s` apart or out
/// of order.
std::optional<Eigen::Vector3d> up_from_gyro_stabilised_mean(std::span<const ImuFrame> frames, double max_gap_s = 0.1);

/// The earth's axes seen from the device: unit vectors in device axes, right-handed
/// (east x north = up). North is magnetic north.
struct EarthAxes {
  Eigen::Vector3d east{1, 0, 0};
  Eigen::Vector3d north{0, 1, 0};
  Eigen::Vector3d up{0, 0, 1};
};

/// east = magnetic x up (the same as gravity x magnetic with gravity pointing down, eq. 9),
/// north = up x east (eq. 10). `up` need not be unit; `mag` in any unit (calibrated). nullopt
/// when either is not finite or the field is within about 6 degrees of vertical.
std::optional<EarthAxes> earth_axes(const Eigen::Vector3d& up, const Eigen::Vector3d& mag);

/// Heading of the horizontal projection of `v` (device axes): radians clockwise from the
/// axes' north, in (-pi, pi]. nullopt when v's horizontal part is under
/// `min_horizontal_fraction` of its length (nearly vertical: no meaningful heading).
std::optional<double> heading_of(const EarthAxes& axes, const Eigen::Vector3d& v, double min_horizontal_fraction = 0.1);

/// Gyro+accelerometer attitude filter (Mahony's complementary filter without the
/// integral term): integrates the gyroscope and pulls the estimated up direction towards
/// the measured specific force. The world frame is z up with an arbitrary but continuous
/// yaw: it does not use the magnetometer.
struct AttitudeFilterSettings {
  double gain_per_s = 1.0;          // accelerometer correction gain (1/s); 0 = gyro only
  double acc_tolerance_m_s2 = 3.0;  // no correction while | |acc| - 9.81 | exceeds this
  double max_gap_s = 0.2;           // longer gaps between frames restart the filter
};
inline constexpr AttitudeFilterSettings kDefaultAttitudeFilterSettings{};

class AttitudeFilter {
 public:
  explicit AttitudeFilter(const AttitudeFilterSettings& settings = kDefaultAttitudeFilterSettings)
      : settings_(settings) {}

  void reset();
  /// Frames without a gyroscope or with non-finite readings are skipped. The first usable
  /// frame initialises the attitude from the accelerometer alone.
  void update(const ImuFrame& frame);

  bool initialised() const { return initialised_; }
  /// Rotation from device axes to the filter's world frame (z up).
  const Eigen::Quaterniond& device_to_world() const { return q_; }
  /// Unit up direction in device axes.
  Eigen::Vector3d up_in_device() const { return q_.conjugate() * Eigen::Vector3d::UnitZ(); }
  /// Accumulated rotation about the vertical since reset, radians, counterclockwise seen from
  /// above (the integral of gyro . up). Minus this is the change of any heading.
  double vertical_rotation_rad() const { return vertical_rotation_rad_; }
  /// Time of the last frame used, seconds.
  double last_t_s() const { return last_t_s_; }

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(q_, vertical_rotation_rad_, last_t_s_, initialised_);
  }

 private:
  AttitudeFilterSettings settings_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  double vertical_rotation_rad_ = 0;
  double last_t_s_ = 0;
  bool initialised_ = false;
};

}  // namespace pdr
