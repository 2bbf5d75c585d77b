#include "core/right_vector_vote.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angle.hpp"

using namespace pdr;

namespace {

// One stride's PCA-GA result whose cue either got the fixed right vector or its reverse.
PcaGaResult stride(const Eigen::Vector3d& right, double heading_rad, bool cue_right, double margin) {
  PcaGaResult r;
  r.right = cue_right ? right : Eigen::Vector3d(-right);
  r.heading_rad = cue_right ? heading_rad : wrap_angle(heading_rad + std::numbers::pi);
  r.flipped = !cue_right;
  r.cue_margin = margin;
  return r;
}

}  // namespace

TEST(RightVectorVoteTest, AWeakCueDecidesOncePerGrip) {
  // The phone's right vector is fixed in device axes; the cue gets it right on 7 strides in 10.
  const Eigen::Vector3d right = Eigen::Vector3d(0.6, 0, 0.8);
  const double heading = deg_to_rad(40);
  RightVectorVote vote;
  for (int i = 0; i < 100; ++i) {
    PcaGaResult r = stride(right, heading, i % 10 < 7, 0.3);
    vote.apply(Pose::Swinging, r);
    EXPECT_GT(r.right.dot(right), 0) << i;
    EXPECT_NEAR(wrap_angle(r.heading_rad - heading), 0, 1e-9) << i;
  }
}

TEST(RightVectorVoteTest, ANewGripWinsWithinTheWindowAndANewPoseAtOnce) {
  const Eigen::Vector3d right = Eigen::Vector3d::UnitZ();
  RightVectorVote vote;
  for (int i = 0; i < 100; ++i) {
    PcaGaResult r = stride(right, 0, true, 0.5);
    vote.apply(Pose::Pocket, r);
  }
  // The phone is put back the other way round: every cue now says -z.
  int followed_at = -1;
  for (int i = 0; i < kDefaultRightVectorVoteSettings.window_strides && followed_at < 0; ++i) {
    PcaGaResult r = stride(-right, 0, true, 0.5);
    vote.apply(Pose::Pocket, r);
    if (r.right.z() < 0) followed_at = i;
  }
  ASSERT_GE(followed_at, 0) << "the new grip never won";
  EXPECT_GT(followed_at, 5);  // single strides do not flip a settled vote
  // A new pose starts a new vote: its first cue is taken as it is.
  PcaGaResult r = stride(right, 0, true, 0.1);
  vote.apply(Pose::Swinging, r);
  EXPECT_GT(r.right.z(), 0);
  EXPECT_FALSE(r.flipped);
}

TEST(RightVectorVoteTest, NonFiniteResultsAreIgnored) {
  RightVectorVote vote;
  PcaGaResult bad = stride(Eigen::Vector3d::UnitX(), 0, true, std::nan(""));
  vote.apply(Pose::Holding, bad);
  PcaGaResult r = stride(Eigen::Vector3d::UnitX(), 0, false, 0.2);
  vote.apply(Pose::Holding, r);
  EXPECT_LT(r.right.x(), 0);  // the NaN stride cast no vote: the first real cue decides
  EXPECT_NEAR(std::abs(r.heading_rad), std::numbers::pi, 1e-9);
}

TEST(RightVectorVoteTest, ABackPocketVotesWithTheArmCueReversed) {
  // A back pocket as tyrex-attitude shows it: the thigh cue gets the right vector on only 4
  // strides in 10, the arm-swing cue reversed on every one, so the two cues disagree on the 4.
  const Eigen::Vector3d right = Eigen::Vector3d(0, 0.6, 0.8);
  const auto back_pocket_stride = [&](int i) {
    const bool thigh_right = i % 10 < 4;
    PcaGaResult r = stride(right, 0, thigh_right, 0.3);
    r.cue = AmbiguityCue::ThighFlexion;
    r.arm_swing_agrees = !thigh_right;
    r.arm_swing_margin = 0.3;
    return r;
  };
  RightVectorVote vote;
  for (int i = 0; i < 100; ++i) {
    PcaGaResult r = back_pocket_stride(i);
    vote.apply(Pose::Pocket, r);
    if (i >= 10) {
      EXPECT_GT(r.right.dot(right), 0) << i;
    }
  }
  EXPECT_TRUE(vote.back_pocket());
  // Voting with the thigh cue alone, the walk would be headed backwards most of the time.
  RightVectorVote thigh_only({.back_pocket_disagreement = 1});
  int backwards = 0;
  for (int i = 0; i < 100; ++i) {
    PcaGaResult r = back_pocket_stride(i);
    thigh_only.apply(Pose::Pocket, r);
    backwards += r.right.dot(right) < 0;
  }
  EXPECT_GT(backwards, 50);

  // A front pocket: the thigh cue right on 9 strides in 10, the arm cue agreeing where it is.
  RightVectorVote front;
  for (int i = 0; i < 100; ++i) {
    const bool thigh_right = i % 10 < 9;
    PcaGaResult r = stride(right, 0, thigh_right, 0.3);
    r.cue = AmbiguityCue::ThighFlexion;
    r.arm_swing_agrees = thigh_right;
    r.arm_swing_margin = 0.3;
    front.apply(Pose::Pocket, r);
    EXPECT_GT(r.right.dot(right), 0) << i;
  }
  EXPECT_FALSE(front.back_pocket());
}
