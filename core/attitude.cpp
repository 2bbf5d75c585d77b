#include "core/attitude.hpp"

#include <cmath>

namespace pdr {

namespace {

constexpr double kGravity_m_s2 = 9.80665;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The rotation taking device axes to a world frame whose z is `up` (device axes), with
// the smallest rotation: yaw is arbitrary.
Eigen::Quaterniond level_from_up(const Eigen::Vector3d& up) {
  return Eigen::Quaterniond::FromTwoVectors(up.normalized(), Eigen::Vector3d::UnitZ());
}

}  // namespace

std::optional<Eigen::Vector3d> up_from_mean_acc(std::span<const ImuFrame> frames) {
  if (frames.empty()) return std::nullopt;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& f : frames) {
    if (!finite(f.acc)) return std::nullopt;
    sum += f.acc;
  }
  const Eigen::Vector3d mean = sum / static_cast<double>(frames.size());
  if (mean.norm() < 1.0) return std::nullopt;
  return mean.normalized();
}

std::optional<Eigen::Vector3d> up_from_gyro_stabilised_mean(std::span<const ImuFrame> frames, double max_gap_s) {
  if (frames.empty()) return std::nullopt;
  // q: the rotation from the current frame's device axes to the first frame's. Sums in one pass:
  // the acceleration in the first frame, and the rotations back (q^-1) applied later to its up.
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d acc_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d back_sum = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const ImuFrame& f = frames[k];
    if (!finite(f.acc) || !f.has_gyro || !finite(f.gyro)) return std::nullopt;
    if (k > 0) {
      const ImuFrame& previous = frames[k - 1];
      const double dt = f.t_s - previous.t_s;
      if (!(dt > 0) || dt > max_gap_s) return std::nullopt;
      const Eigen::Vector3d rotation = 0.5 * (previous.gyro + f.gyro) * dt;  // trapezoid, radians
      if (const double angle = rotation.norm(); angle > 0) {
        q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle))).normalized();
      }
    }
    const Eigen::Matrix3d to_first = q.toRotationMatrix();
    acc_sum += to_first * f.acc;
    back_sum += to_first.transpose();
  }
  const double n = static_cast<double>(frames.size());
  if ((acc_sum / n).norm() < 1.0) return std::nullopt;
  const Eigen::Vector3d up = back_sum * acc_sum.normalized();
  if (!(up.norm() > 1e-6)) return std::nullopt;
  return up.normalized();
}

std::optional<EarthAxes> earth_axes(const Eigen::Vector3d& up, const Eigen::Vector3d& mag) {
  if (!finite(up) || !finite(mag) || up.norm() == 0 || mag.norm() == 0) return std::nullopt;
  EarthAxes axes;
  axes.up = up.normalized();
  const Eigen::Vector3d east = mag.normalized().cross(axes.up);
  if (east.norm() < 0.1) return std::nullopt;  // field within ~6 degrees of vertical
  axes.east = east.normalized();
  axes.north = axes.up.cross(axes.east);
  return axes;
}

std::optional<double> heading_of(const EarthAxes& axes, const Eigen::Vector3d& v, double min_horizontal_fraction) {
  if (!finite(v)) return std::nullopt;
  const double e = v.dot(axes.east);
  const double n = v.dot(axes.north);
  const double horizontal = std::hypot(e, n);
  if (horizontal == 0 || horizontal < min_horizontal_fraction * v.norm()) return std::nullopt;
  return std::atan2(e, n);
}

void AttitudeFilter::reset() {
  q_ = Eigen::Quaterniond::Identity();
  vertical_rotation_rad_ = 0;
  last_t_s_ = 0;
  initialised_ = false;
}

void AttitudeFilter::update(const ImuFrame& frame) {
  if (!frame.has_gyro || !finite(frame.acc) || !finite(frame.gyro) || !std::isfinite(frame.t_s)) return;
  const double dt = frame.t_s - last_t_s_;
  if (!initialised_ || dt <= 0 || dt > settings_.max_gap_s) {
    if (initialised_ && dt <= 0) return;  // repeated or out-of-order frame
    if (frame.acc.norm() < 1.0) return;
    q_ = level_from_up(frame.acc);
    last_t_s_ = frame.t_s;
    initialised_ = true;
    return;
  }
  last_t_s_ = frame.t_s;

  const Eigen::Vector3d up = up_in_device();
  Eigen::Vector3d omega = frame.gyro;
  const double acc_norm = frame.acc.norm();
  if (std::abs(acc_norm - kGravity_m_s2) <= settings_.acc_tolerance_m_s2 && acc_norm > 0) {
    // Rotating the estimate about (measured x estimated) turns the estimated up towards the
    // measured one.
    omega += settings_.gain_per_s * (frame.acc / acc_norm).cross(up);
  }
  vertical_rotation_rad_ += frame.gyro.dot(up) * dt;

  const double angle = omega.norm() * dt;
  if (angle > 0) q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega.normalized()))).normalized();
}

}  // namespace pdr
