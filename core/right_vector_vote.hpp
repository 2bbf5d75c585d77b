#pragma once
// PCA-GA's 180-degree ambiguity, decided once per grip rather than once per stride. While the
// pose is stable the phone sits still in the hand or pocket, so the walker's right vector is
// nearly fixed in device axes; each stride's cue (PcaGaResult::cue_margin says how sure it
// was) is one weighted vote on which way that fixed vector points, and every stride takes
// the sign of the recent majority. A cue right on 60-90% of strides (tyrex-attitude Swinging
// and Pocket) then almost never flips a stride. A new pose starts a new vote.

#include <Eigen/Core>
#include <optional>

#include "core/motion_mode.hpp"
#include "core/pca_heading.hpp"

namespace pdr {

struct RightVectorVoteSettings {
  int window_strides = 30;  // strides: the vote forgets with this time constant, so a
                            // changed grip within the same pose wins back within a minute
};
inline constexpr RightVectorVoteSettings kDefaultRightVectorVoteSettings{};

class RightVectorVote {
 public:
  explicit RightVectorVote(const RightVectorVoteSettings& settings = kDefaultRightVectorVoteSettings);

  void reset();

  /// Adds this stride's cue-signed right vector to the pose's vote and turns `result` (right
  /// vector, heading, flipped) to the majority's sign. Non-finite input is ignored.
  void apply(Pose pose, PcaGaResult& result);

 private:
  RightVectorVoteSettings settings_;
  std::optional<Pose> pose_;
  Eigen::Vector3d vote_{0, 0, 0};  // decayed sum of margin-weighted right vectors, device axes
};

}  // namespace pdr
