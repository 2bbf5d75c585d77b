#include "core/pca_heading.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

namespace {

bool usable(std::span<const ImuFrame> frames) {
  return frames.size() >= 3 &&
         std::all_of(frames.begin(), frames.end(), [](const ImuFrame& f) { return f.acc.allFinite(); });
}

// Sign (+1 keeps, -1 reverses the right vector) and its margin in [0, 1].
struct Sign {
  double sign = 1;
  double margin = 0;
};

// Holding and Calling: a device axis known to point roughly forward.
Sign forward_axis_sign(const Eigen::Vector3d& right, const EarthAxes& axes, const Eigen::Vector3d& forward_axis) {
  const Eigen::Vector3d forward = axes.up.cross(right);
  const double d = forward.dot(forward_axis);
  return {d < 0 ? -1.0 : 1.0, std::min(1.0, std::abs(d))};
}

Sign arm_swing_sign(std::span<const ImuFrame> frames, const Eigen::Vector3d& right, const EarthAxes& axes) {
  // The paper's cue (which hand, from the sign of the mean x acceleration) assumes a grip
  // with x along the arm; on tyrex-attitude the phone mostly hangs along y, and there
  // that cue is a coin toss. This one does not depend on the grip: the angular rate about
  // the right vector (positive while the hand swings forward) against the vertical
  // acceleration a quarter step (an eighth of the stride) earlier is positive on most of
  // the strides of every tyrex-attitude Swinging recording. Weak per stride: the pose-level
  // vote (RightVectorVote) turns it into one decision per grip.
  const std::size_t lag = frames.size() / 8;
  double mean_vertical = 0;
  for (const auto& f : frames) mean_vertical += f.acc.dot(axes.up);
  mean_vertical /= static_cast<double>(frames.size());
  double c = 0, ww = 0, vv = 0;
  for (std::size_t i = lag; i < frames.size(); ++i) {
    if (!frames[i].has_gyro || !frames[i].gyro.allFinite()) continue;
    const double w = frames[i].gyro.dot(right);
    const double v = frames[i - lag].acc.dot(axes.up) - mean_vertical;
    c += w * v;
    ww += w * w;
    vv += v * v;
  }
  if (!(ww > 0 && vv > 0)) return {};
  return {c < 0 ? -1.0 : 1.0, std::min(1.0, std::abs(c) / std::sqrt(ww * vv))};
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

// The right vector's sign by the cue and the heading of the forward vector up x right.
std::optional<PcaGaResult> signed_right_heading(const Eigen::Vector3d& raw, const Eigen::Vector3d& eigenvalues,
                                                AmbiguityCue cue, std::span<const ImuFrame> frames,
                                                const EarthAxes& axes) {
  PcaGaResult r;
  r.eigenvalues = eigenvalues;
  r.cue = cue;
  Sign s;
  switch (cue) {
    case AmbiguityCue::ScreenForward: s = forward_axis_sign(raw, axes, Eigen::Vector3d::UnitY()); break;
    case AmbiguityCue::MouthForward: s = forward_axis_sign(raw, axes, -Eigen::Vector3d::UnitY()); break;
    case AmbiguityCue::ArmSwing: s = arm_swing_sign(frames, raw, axes); break;
    case AmbiguityCue::ThighFlexion: {
      s = thigh_flexion_sign(frames, raw);
      const Sign arm = arm_swing_sign(frames, raw, axes);
      r.arm_swing_agrees = arm.sign == s.sign;
      r.arm_swing_margin = arm.margin;
      break;
    }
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

}  // namespace

std::optional<double> pca_heading(std::span<const Eigen::Vector2d> horizontal_acc_en, double reference_heading_rad) {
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
  return std::abs(wrap_angle(heading - reference_heading_rad)) <= std::abs(wrap_angle(opposite - reference_heading_rad))
             ? heading
             : opposite;
}

AmbiguityCue ambiguity_cue(Pose pose) {
  switch (pose) {
    case Pose::Holding: return AmbiguityCue::ScreenForward;
    case Pose::Calling: return AmbiguityCue::MouthForward;
    case Pose::Swinging: return AmbiguityCue::ArmSwing;
    case Pose::Pocket: return AmbiguityCue::ThighFlexion;
  }
  return AmbiguityCue::ScreenForward;
}

std::optional<PcaGaResult> pca_ga_heading(std::span<const ImuFrame> frames, const EarthAxes& axes, Pose pose) {
  if (!usable(frames)) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : frames) mean += f.acc;
  mean /= static_cast<double>(frames.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& f : frames) cov += (f.acc - mean) * (f.acc - mean).transpose();
  cov /= static_cast<double>(frames.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return std::nullopt;

  // The smallest eigenvalue's eigenvector comes first.
  return signed_right_heading(eig.eigenvectors().col(0), eig.eigenvalues().reverse(), ambiguity_cue(pose), frames,
                              axes);
}

std::optional<PcaGaResult> swing_axis_heading(std::span<const ImuFrame> frames, const EarthAxes& axes) {
  if (!usable(frames)) return std::nullopt;
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
  int n = 0;
  for (const auto& f : frames) {
    if (!f.has_gyro || !f.gyro.allFinite()) continue;
    moment += f.gyro * f.gyro.transpose();
    ++n;
  }
  if (n < 3) return std::nullopt;
  moment /= n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(moment);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(2) > 0)) return std::nullopt;
  // The largest eigenvalue's eigenvector comes last; its vertical part is the turn and the tilt
  // of the swing plane, not the walker's right.
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);
  const Eigen::Vector3d horizontal = axis - axis.dot(axes.up) * axes.up;
  if (horizontal.norm() < 0.1) return std::nullopt;
  return signed_right_heading(horizontal.normalized(), eig.eigenvalues().reverse(), AmbiguityCue::ArmSwing, frames,
                              axes);
}

}  // namespace pdr
