#include "core/pca_heading.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

namespace {

bool usable(std::span<const ImuFrame> frames) {
  return frames.size() >= 3 && std::all_of(frames.begin(), frames.end(),
                                            [](const ImuFrame& f) { return f.acc.allFinite(); });
}

// Sign (+1 keeps, -1 reverses the right vector) and its margin in [0, 1].
struct Sign {
  double sign = 1;
  double margin = 0;
};

// Holding and Calling: a device axis known to point roughly forward.
Sign forward_axis_sign(const Eigen::Vector3d& right, const EarthAxes& axes,
                       const Eigen::Vector3d& forward_axis) {
  const Eigen::Vector3d forward = axes.up.cross(right);
  const double d = forward.dot(forward_axis);
  return {d < 0 ? -1.0 : 1.0, std::min(1.0, std::abs(d))};
}

Sign swing_hand_sign(std::span<const ImuFrame> frames, const Eigen::Vector3d& right) {
  // The phone is held along the hanging arm, so the mean x acceleration (the reaction to
  // gravity plus the swing's centripetal pull, towards the shoulder) says which end of the
  // phone is up; with the screen facing the thigh that fixes the right vector to +-x.
  double mean_x = 0;
  for (const auto& f : frames) mean_x += f.acc.x();
  mean_x /= static_cast<double>(frames.size());
  const double d = right.x() * (mean_x < 0 ? -1.0 : 1.0);
  return {d < 0 ? -1.0 : 1.0, std::min(1.0, std::abs(mean_x) / 9.81) * std::min(1.0, std::abs(right.x()))};
}

Sign thigh_flexion_sign(std::span<const ImuFrame> frames, const Eigen::Vector3d& right) {
  // Rotation about the right vector is positive when the thigh swings forward; swing lasts
  // about 40% of the gait cycle against stance's 60%, so the positive peak is the larger.
  double peak = 0, trough = 0;
  bool any = false;
  for (const auto& f : frames) {
    if (!f.has_gyro || !f.gyro.allFinite()) continue;
    const double w = f.gyro.dot(right);
    peak = std::max(peak, w);
    trough = std::min(trough, w);
    any = true;
  }
  if (!any || peak - trough == 0) return {};
  return {peak < -trough ? -1.0 : 1.0, std::abs(peak + trough) / (peak - trough)};
}

}  // namespace

std::optional<double> pca_heading(std::span<const Eigen::Vector2d> horizontal_acc_en,
                                  double reference_heading_rad) {
  if (horizontal_acc_en.size() < 3 || !std::isfinite(reference_heading_rad)) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& h : horizontal_acc_en) {
    if (!h.allFinite()) return std::nullopt;
    mean += h;
  }
  mean /= static_cast<double>(horizontal_acc_en.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& h : horizontal_acc_en) cov += (h - mean) * (h - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d ev = eig.eigenvalues();
  if (!(ev(1) > 0) || ev(0) >= 0.999 * ev(1)) return std::nullopt;
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);
  const double heading = std::atan2(axis.x(), axis.y());
  const double opposite = wrap_angle(heading + std::numbers::pi);
  return std::abs(wrap_angle(heading - reference_heading_rad)) <=
                 std::abs(wrap_angle(opposite - reference_heading_rad))
             ? heading
             : opposite;
}

AmbiguityCue ambiguity_cue(Pose pose) {
  switch (pose) {
    case Pose::Holding: return AmbiguityCue::ScreenForward;
    case Pose::Calling: return AmbiguityCue::MouthForward;
    case Pose::Swinging: return AmbiguityCue::SwingHand;
    case Pose::Pocket: return AmbiguityCue::ThighFlexion;
  }
  return AmbiguityCue::ScreenForward;
}

std::optional<PcaGaResult> pca_ga_heading(std::span<const ImuFrame> frames, const EarthAxes& axes,
                                          Pose pose) {
  if (!usable(frames)) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : frames) mean += f.acc;
  mean /= static_cast<double>(frames.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& f : frames) cov += (f.acc - mean) * (f.acc - mean).transpose();
  cov /= static_cast<double>(frames.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return std::nullopt;

  PcaGaResult r;
  r.eigenvalues = eig.eigenvalues().reverse();
  r.cue = ambiguity_cue(pose);
  const Eigen::Vector3d raw = eig.eigenvectors().col(0);  // smallest eigenvalue first
  Sign s;
  switch (r.cue) {
    case AmbiguityCue::ScreenForward: s = forward_axis_sign(raw, axes, Eigen::Vector3d::UnitY()); break;
    case AmbiguityCue::MouthForward: s = forward_axis_sign(raw, axes, -Eigen::Vector3d::UnitY()); break;
    case AmbiguityCue::SwingHand: s = swing_hand_sign(frames, raw); break;
    case AmbiguityCue::ThighFlexion: s = thigh_flexion_sign(frames, raw); break;
  }
  r.right = s.sign * raw;
  r.flipped = s.sign < 0;
  r.cue_margin = s.margin;
  // Forward = up x right; its heading equals the signed angle from east to the right vector.
  const auto heading = heading_of(axes, axes.up.cross(r.right));
  if (!heading) return std::nullopt;
  r.heading_rad = *heading;
  return r;
}

}  // namespace pdr
