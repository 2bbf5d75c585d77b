#pragma once
// Synthetic motion-mode data for the model, trainer and recognizer tests: frames of a phone
// standing still, walked in the hand (gravity on z, 2 Hz steps) or in a pocket (gravity on y,
// stronger 2 Hz steps, leg rotation at the 1 Hz stride), or run with it in the pocket (3 Hz).
// Amplitudes and cadence jitter from a fixed generator.

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/offline/mode_trainer.hpp"

namespace pdr::test {

inline std::vector<ImuFrame> mode_frames(MotionMode mode, std::size_t count, double t0_s, std::mt19937& rng,
                                         bool gyro = true) {
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * double(rng()) / double(std::mt19937::max()); };
  const bool still = mode.state == MovementState::Still;
  const double cadence_hz = (mode.state == MovementState::Running ? 3.0 : 1.9) * uniform(0.93, 1.07);
  const double amplitude = still ? 0
                                 : (mode.pose == Pose::Pocket ? 3.0 : 1.2) * uniform(0.8, 1.2) *
                                       (mode.state == MovementState::Running ? 3 : 1);
  const Eigen::Vector3d gravity = mode.pose == Pose::Pocket ? Eigen::Vector3d(0, 9.81, 0) : Eigen::Vector3d(0, 0, 9.81);
  std::vector<ImuFrame> frames(count);
  for (std::size_t n = 0; n < count; ++n) {
    const double t = t0_s + double(n) / kModeSampleRateHz;
    const double phase = 2 * std::numbers::pi * cadence_hz * t;
    ImuFrame& f = frames[n];
    f.t_s = t;
    f.acc = gravity + amplitude * Eigen::Vector3d(0.2 * std::sin(phase / 2), 0.3 * std::cos(phase), std::sin(phase)) +
            Eigen::Vector3d(uniform(-0.02, 0.02), uniform(-0.02, 0.02), uniform(-0.02, 0.02));
    const double leg = mode.pose == Pose::Pocket && !still ? 2.0 : 0.2 * !still;
    f.gyro = Eigen::Vector3d(leg * std::sin(phase / 2), 0.1 * std::cos(phase), 0.05 * std::sin(phase)) +
             Eigen::Vector3d(uniform(-0.01, 0.01), uniform(-0.01, 0.01), uniform(-0.01, 0.01));
    f.has_gyro = gyro;
  }
  return frames;
}

inline constexpr MotionMode kSyntheticModes[] = {{MovementState::Still, Pose::Holding},
                                                 {MovementState::Walking, Pose::Holding},
                                                 {MovementState::Walking, Pose::Pocket},
                                                 {MovementState::Running, Pose::Pocket}};

/// The labelled window of `frames` (kModeWindowFrames of them) in `mode`, from `subject`.
inline LabelledWindow labelled_window(const std::vector<ImuFrame>& frames, MotionMode mode, bool gyro,
                                      std::string subject) {
  LabelledWindow w;
  w.features = compute_mode_features(frames);
  w.has_gyro = gyro;
  w.state = mode.state;
  w.pose = mode.pose;
  w.subject = std::move(subject);
  w.source = "synthetic";
  return w;
}

/// `per_mode` windows of every synthetic mode, half of them from subject "a", half from "b".
inline std::vector<LabelledWindow> synthetic_windows(int per_mode, unsigned seed, bool gyro = true) {
  std::mt19937 rng(seed);
  std::vector<LabelledWindow> out;
  for (const auto& mode : kSyntheticModes) {
    for (int i = 0; i < per_mode; ++i) {
      const double t0_s = 10.0 * double(rng()) / double(std::mt19937::max());  // every phase of the stride
      out.push_back(
          labelled_window(mode_frames(mode, kModeWindowFrames, t0_s, rng, gyro), mode, gyro, i % 2 ? "a" : "b"));
    }
  }
  return out;
}

inline ModeTrainingSettings quick_settings() {
  ModeTrainingSettings s;
  s.pose_tree.min_samples_leaf = 2;
  s.pose_tree.min_samples_split = 4;
  return s;
}

}  // namespace pdr::test
