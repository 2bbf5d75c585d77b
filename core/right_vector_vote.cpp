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
}

void RightVectorVote::apply(Pose pose, PcaGaResult& result) {
  if (!result.right.allFinite() || !std::isfinite(result.cue_margin) || !std::isfinite(result.heading_rad)) return;
  if (pose_ != pose) {
    reset();
    pose_ = pose;
  }
  const double keep = 1.0 - 1.0 / settings_.window_strides;
  vote_ = keep * vote_ + std::clamp(result.cue_margin, 0.0, 1.0) * result.right;
  if (result.right.dot(vote_) >= 0) return;
  result.right = -result.right;
  result.heading_rad = wrap_angle(result.heading_rad + std::numbers::pi);
  result.flipped = !result.flipped;
}

}  // namespace pdr
