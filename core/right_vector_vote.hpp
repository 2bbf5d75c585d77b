#pragma once
// PCA-GA's 180-degree ambiguity, decided once per grip rather than once per stride. While the
// pose is stable the phone sits still in the hand or pocket, so the walker's right vector is
// nearly fixed in device axes; each stride's cue (PcaGaResult::cue_margin says how sure it
// was) is one weighted vote on which way that fixed vector points, and every stride takes
// the sign of the recent majority. A cue right on most strides but not all (tyrex-attitude
// Swinging and Pocket) then almost never flips a stride. A new pose starts a new vote. In a
// pocket the vote also tells a back pocket from a front one (see back_pocket_disagreement).

#include <Eigen/Core>
#include <optional>

#include "core/motion_mode.hpp"
#include "core/pca_heading.hpp"

namespace pdr {

struct RightVectorVoteSettings {
  int window_strides = 30;  // strides: the vote forgets with this time constant, so a
                            // changed grip within the same pose wins back within a minute
  // Pocket: above this share of strides on which the ThighFlexion and ArmSwing cues disagree
  // (the same time constant), the phone is in a back pocket and votes with the ArmSwing cue
  // reversed. On tyrex-attitude the share is well below this in the front pockets and well above
  // in the back ones, where the reversed arm cue resolves more of the strides after the vote
  // than the thigh cue alone (why the arm cue turns round there, this data does not show).
  // 1: never.
  double back_pocket_disagreement = 0.35;
};
inline constexpr RightVectorVoteSettings kDefaultRightVectorVoteSettings{};

class RightVectorVote {
 public:
  explicit RightVectorVote(const RightVectorVoteSettings& settings = kDefaultRightVectorVoteSettings);

  void reset();

  /// Adds this stride's cue-signed right vector to the pose's vote and turns `result` (right
  /// vector, heading, flipped) to the majority's sign. Non-finite input is ignored.
  void apply(Pose pose, PcaGaResult& result);

  /// Pocket: the latest strides say back pocket (and vote with the ArmSwing cue reversed).
  bool back_pocket() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(pose_, vote_, strides_, disagreement_);
  }

 private:
  static constexpr int kMinPocketStrides = 3;  // before a share means anything

  RightVectorVoteSettings settings_;
  std::optional<Pose> pose_;
  Eigen::Vector3d vote_{0, 0, 0};  // decayed sum of margin-weighted right vectors, device axes
  int strides_ = 0;                // in the pose, up to window_strides
  double disagreement_ = 0;        // share of them whose two pocket cues disagreed
};

}  // namespace pdr
