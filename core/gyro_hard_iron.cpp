#include "core/gyro_hard_iron.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angle.hpp"

namespace pdr {

namespace {

// Holds a pair partner at up to 200 Hz frames.
constexpr double kMaxFrameRate_hz = 200;
// Solving every frame would follow the same sums; a quarter second at 100 Hz.
constexpr std::size_t kSolveInterval = 25;
// A pair's noise floor, microtesla per component: a phone magnetometer's resolution and noise
// after the conditioner's low-pass.
constexpr double kMinPairNoise_ut = 0.5;
// And the most a pair's noise is taken to be once the estimate stands: the RMS residual grows
// with every disturbed pair let in, and the gate must not widen with it.
constexpr double kMaxPairNoise_ut = 2.0;

double pair_noise_ut(double residual_ut) {
  return std::clamp(residual_ut / std::sqrt(3.0), kMinPairNoise_ut, kMaxPairNoise_ut);
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

GyroHardIron::GyroHardIron(const GyroHardIronSettings& settings)
    : settings_(settings), history_(static_cast<std::size_t>(std::ceil(settings.lag_s * kMaxFrameRate_hz)) + 2) {
  if (!finite_positive(settings.lag_s) || !finite_positive(settings.min_pair_rotation_rad) ||
      !finite_positive(settings.memory_s) || !finite_positive(settings.max_gap_s) ||
      !finite_positive(settings.prior_sigma_ut) || !finite_positive(settings.converged_sigma_ut) ||
      !finite_positive(settings.max_pair_residual_ut) || settings.lag_s > 5) {
    throw std::invalid_argument("gyro hard iron settings must be positive and finite (lag at most 5 s)");
  }
}

void GyroHardIron::reset() { *this = GyroHardIron(settings_); }

bool GyroHardIron::update(const ImuFrame& frame) {
  if (!frame.has_gyro || !frame.has_mag || !frame.gyro.allFinite() || !frame.mag.allFinite() ||
      !std::isfinite(frame.t_s)) {
    running_ = false;
    return false;
  }
  const double dt = frame.t_s - last_t_s_;
  if (!running_ || !(dt > 0) || dt > settings_.max_gap_s) {
    history_.clear();
    attitude_ = Eigen::Quaterniond::Identity();
    running_ = true;
  } else {
    // The body-frame rotation over the frame: the attitude of the device in a fixed frame.
    const Eigen::Vector3d turn = frame.gyro * dt;
    const double angle = turn.norm();
    state_.rotation_seen_deg += rad_to_deg(angle);
    if (angle > 0) attitude_ = (attitude_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, turn / angle))).normalized();
  }
  last_t_s_ = frame.t_s;
  // Each frame's weight shrinks by `fade` per newer frame: a time constant of memory_s.
  const double frame_s = std::clamp(dt, 1.0 / kMaxFrameRate_hz, settings_.max_gap_s);
  const double fade = 1.0 - frame_s / settings_.memory_s;
  {
    const Eigen::Vector3d& h = frame.mag;
    const double q = h.squaredNorm();
    m_weight_ = fade * m_weight_ + 1;
    m_h_ = fade * m_h_ + h;
    m_hh_ = fade * m_hh_ + h * h.transpose();
    m_qh_ = fade * m_qh_ + q * h;
    m_q_ = fade * m_q_ + q;
    m_qq_ = fade * m_qq_ + q * q;
  }
  // The partner: the newest reading at least lag_s old.
  while (history_.size() >= 2 && history_[1].t_s <= frame.t_s - settings_.lag_s) history_.pop_front();
  bool used = false;
  if (!history_.empty() && history_.front().t_s <= frame.t_s - settings_.lag_s) {
    const Reading& i = history_.front();
    const Eigen::Matrix3d a = (attitude_.conjugate() * i.attitude).toRotationMatrix();
    const double rotation = Eigen::AngleAxisd(a).angle();
    if (rotation >= settings_.min_pair_rotation_rad) {
      const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - a;
      const Eigen::Vector3d y = frame.mag - a * i.raw_ut;
      bool disturbed = false;
      if (gating_) {
        // The residual a pair may have: the noise, and what b's own uncertainty leaves open.
        const Eigen::Vector3d residual = m * state_.offset_ut - y;
        const double noise2 = std::pow(pair_noise_ut(state_.residual_ut), 2);
        const Eigen::Matrix3d covariance =
            noise2 * frames_per_independent_pair() * (normal_ + prior_information(noise2)).inverse();
        const double expected2 = 3 * noise2 + (m * covariance * m.transpose()).trace();
        disturbed = residual.squaredNorm() > std::max(std::pow(settings_.max_pair_residual_ut, 2), 16 * expected2);
      }
      if (disturbed) {
        ++state_.pairs_left_out;
      } else {
        normal_ = fade * normal_ + m.transpose() * m;
        rhs_ = fade * rhs_ + m.transpose() * y;
        y_squares_ = fade * y_squares_ + y.squaredNorm();
        weight_ = fade * weight_ + 1;
        ++state_.pairs;
        if (++since_solve_ >= kSolveInterval) {
          since_solve_ = 0;
          solve();
          used = true;
        }
      }
    }
  }
  if (lag_frames_ == 0 && dt > 0 && history_.size() >= 1) {
    lag_frames_ = static_cast<std::size_t>(std::max(1.0, std::round(settings_.lag_s / dt)));
  }
  history_.push_back({frame.t_s, attitude_, frame.mag});
  return used;
}

double GyroHardIron::squared_strength_variance(const Eigen::Vector3d& b) const {
  if (!(m_weight_ > 0)) return 0;
  // |h - b|^2 = q - 2 h.b + |b|^2; the constant drops out of the variance.
  const double n = m_weight_;
  const double mean = (m_q_ - 2 * b.dot(m_h_)) / n;
  const double mean_square = (m_qq_ - 4 * b.dot(m_qh_) + 4 * b.dot(m_hh_ * b)) / n;
  return std::max(0.0, mean_square - mean * mean);
}

void GyroHardIron::seed(const Eigen::Vector3d& offset_ut) {
  if (!offset_ut.allFinite()) return;
  // As much as a minute of turning in a walk gives: a standard error well under
  // converged_sigma_ut in every direction, which fades with the memory like any pair.
  constexpr double kSeedInformation = 1000;
  normal_ = kSeedInformation * Eigen::Matrix3d::Identity();
  rhs_ = normal_ * offset_ut;
  y_squares_ = offset_ut.dot(rhs_);
  weight_ = 1;
  gating_ = true;
  solve();
}

// Consecutive pairs share most of their rotation: about one pair in lag_frames_ is independent.
double GyroHardIron::frames_per_independent_pair() const {
  return static_cast<double>(std::max<std::size_t>(lag_frames_, 1));
}

// The prior in the units of the sums: a pair's noise, over the independent pairs, against the
// prior's variance.
Eigen::Matrix3d GyroHardIron::prior_information(double noise2) const {
  return noise2 * frames_per_independent_pair() / (settings_.prior_sigma_ut * settings_.prior_sigma_ut) *
         Eigen::Matrix3d::Identity();
}

void GyroHardIron::solve() {
  const double noise = pair_noise_ut(state_.residual_ut);
  const Eigen::Matrix3d a = normal_ + prior_information(noise * noise);
  const Eigen::LDLT<Eigen::Matrix3d> solver(a);
  if (solver.info() != Eigen::Success) return;
  const Eigen::Vector3d b = solver.solve(rhs_);
  if (!b.allFinite()) return;
  state_.offset_ut = b;
  const double squares = y_squares_ - 2 * b.dot(rhs_) + b.dot(normal_ * b);
  state_.residual_ut = weight_ > 0 ? std::sqrt(std::max(0.0, squares) / weight_) : 0;
  // Standard error along each eigen-direction.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a, Eigen::EigenvaluesOnly);
  int pinned = 0;
  for (int k = 0; k < 3; ++k) {
    const double sigma = noise * std::sqrt(frames_per_independent_pair() / eig.eigenvalues()[k]);
    if (sigma < settings_.converged_sigma_ut) ++pinned;
  }
  state_.pinned_directions = pinned;
  const double raw_variance = squared_strength_variance(Eigen::Vector3d::Zero());
  state_.variance_ratio = raw_variance > 0 ? squared_strength_variance(b) / raw_variance : 1;
  state_.steadier = state_.variance_ratio < settings_.max_variance_ratio;
  state_.converged = state_.pinned_directions >= 2 && state_.steadier;
  gating_ = gating_ || pinned >= 2;
}

}  // namespace pdr
