#include "core/right_vector_vote.hpp"

#include <algorithm>
#include <cmath>

#include "core/angle.hpp"

namespace pdr {

RightVectorVote::RightVectorVote(const RightVectorVoteSettings& settings) : settings_(settings) {
  settings_.window_strides = std::max(1, settings_.window_strides);
}

void RightVectorVote::reset() {
  pose_.reset();
  vote_.setZero();
  strides_ = 0;
  disagreement_ = 0;
}

void RightVectorVote::apply(Pose pose, PcaGaResult& result) {
  if (!result.right.allFinite() || !std::isfinite(result.cue_margin) || !std::isfinite(result.heading_rad)) return;
  if (pose_ != pose) {
    reset();
    pose_ = pose;
  }
  strides_ = std::min(strides_ + 1, settings_.window_strides);
  Eigen::Vector3d ballot = std::clamp(result.cue_margin, 0.0, 1.0) * result.right;
  if (result.cue == AmbiguityCue::ThighFlexion) {
    disagreement_ += ((result.arm_swing_agrees ? 0.0 : 1.0) - disagreement_) / strides_;
    if (back_pocket()) {
      // The arm cue reversed: against the thigh cue's sign where they agreed, with it where not.
      ballot = std::clamp(result.arm_swing_margin, 0.0, 1.0) * (result.arm_swing_agrees ? -1.0 : 1.0) * result.right;
    }
  }
  const double keep = 1.0 - 1.0 / settings_.window_strides;
  vote_ = keep * vote_ + ballot;
  if (result.right.dot(vote_) >= 0) return;
  result.right = -result.right;
  result.heading_rad = wrap_angle(result.heading_rad + std::numbers::pi);
  result.flipped = !result.flipped;
}

bool RightVectorVote::back_pocket() const {
  return pose_ == Pose::Pocket && strides_ >= kMinPocketStrides && disagreement_ > settings_.back_pocket_disagreement;
}

}  // namespace pdr
