#pragma once
// Online smoothing of the motion-mode decisions: the most frequent of the last few raw window
// decisions, so that one odd window does not flip the mode. The recogniser runs it on every
// window; `pdr eval modes` runs the same vote over each recording's held-out windows, so the
// accuracy it reports for smoothed decisions is that of the mode pdrd uses.

#include <array>

#include "core/motion_mode.hpp"

namespace pdr {

class ModeVote {
 public:
  static constexpr int kMaxWindows = 15;

  /// Throws std::invalid_argument for `windows` outside 1..kMaxWindows (1: no smoothing).
  /// `min_pose_prob`: a decision whose pose probability is below it cannot change the pose:
  /// it votes with its own state and the pose in force (0: every decision votes as it is).
  explicit ModeVote(int windows, double min_pose_prob = 0);

  /// Adds one raw decision with the probability of its pose (the tree leaf's purity; 0 when
  /// its state has no pose tree); returns the smoothed mode: the most frequent among the last
  /// `windows` decisions. A tie keeps the previous smoothed mode if it is among the tied, else
  /// goes to the newest of them.
  MotionMode add(MotionMode raw, double pose_prob = 1);

  /// Forgets the decisions (after a gap: the next one starts a new vote).
  void reset();

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(recent_, count_, next_, smoothed_);
  }

 private:
  int windows_;
  double min_pose_prob_;
  std::array<MotionMode, kMaxWindows> recent_{};
  int count_ = 0;
  int next_ = 0;
  MotionMode smoothed_{};
};

}  // namespace pdr
