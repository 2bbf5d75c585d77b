#pragma once
// Streaming motion-mode recognition: conditioned frames in (100 Hz grid), one decision per
// 256-frame window every 128 frames (50% overlap), smoothed by a majority vote over the
// last few windows so that one odd window does not flip the mode (core/mode_vote).

#include <array>
#include <cstddef>
#include <memory>
#include <optional>

#include "core/imu_frame.hpp"
#include "core/mode_features.hpp"
#include "core/mode_model.hpp"
#include "core/mode_vote.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

struct ModeDecision {
  double t_s = 0;         // time of the window's last frame (when the decision is available)
  MotionMode raw;         // this window's own classification
  MotionMode smoothed;    // majority of the last vote_windows raw decisions (ModeVote)
  double state_prob = 0;  // of the raw state, 0..1
  double pose_prob = 0;   // of the raw pose, 0..1
  bool used_gyro = false;
};

struct ModeRecognizerSettings {
  int vote_windows = 3;  // raw decisions in the majority vote (1: no smoothing): a new mode
                         // shows at the second window that sees it, a hop (1.28 s) after the first
  // A window whose pose comes from a tree leaf less pure than this votes for the pose in force
  // (ModeVote): on tyrex-attitude a pocket walk's misreads as Holding come in runs from one
  // impure leaf, and each run turned the heading (a Holding prior for a pocket phone).
  // In pdr eval modes (leave-one-subject-out, after the vote) a threshold does no worse than
  // none, and in pdr eval track it shortens the tyrex walks' error, little more above 0.7.
  // 0.7: clear of that leaf without needing a pure leaf for every change.
  double min_pose_prob = 0.7;
  double max_gap_s = 0.015;  // a larger step between frames restarts the window (1.5 grid periods)
};
inline constexpr ModeRecognizerSettings kDefaultModeRecognizerSettings{};

/// Diagnostics, by value.
struct ModeRecognizerCounters {
  std::size_t frames = 0;
  std::size_t windows = 0;
  std::size_t restarts = 0;         // gaps, time going backwards, non-finite frames
  std::size_t rejected_frames = 0;  // non-finite values

  template <class A>
  void visit_state(A& a) {
    a(frames, windows, restarts, rejected_frames);
  }
};

class ModeRecognizer {
 public:
  /// Throws std::invalid_argument for a null model or vote_windows outside 1..ModeVote::kMaxWindows.
  explicit ModeRecognizer(std::shared_ptr<const ModeModel> model,
                          const ModeRecognizerSettings& settings = kDefaultModeRecognizerSettings);

  /// Feeds one frame; returns a decision when a window completes. Never throws on bad data:
  /// a non-finite frame, a gap or time going backwards restarts the window (the vote too).
  std::optional<ModeDecision> update(const ImuFrame& frame);

  void reset();
  ModeRecognizerCounters counters() const { return counters_; }

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(ring_, next_, filled_, since_decision_, last_t_s_, vote_, counters_);
  }

 private:
  void restart();

  std::shared_ptr<const ModeModel> model_;
  ModeRecognizerSettings settings_;
  std::array<ImuFrame, kModeWindowFrames> ring_{};    // frames, oldest at next_
  std::array<ImuFrame, kModeWindowFrames> window_{};  // the ring unrolled for feature extraction
  std::size_t next_ = 0;
  std::size_t filled_ = 0;          // frames in the ring, up to kModeWindowFrames
  std::size_t since_decision_ = 0;  // frames since the last window
  std::optional<double> last_t_s_;
  ModeVote vote_;
  ModeRecognizerCounters counters_;
};

}  // namespace pdr
