#include "core/mode_vote.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace pdr;

namespace {
const MotionMode kHolding{MovementState::Walking, Pose::Holding};
const MotionMode kPocket{MovementState::Walking, Pose::Pocket};
const MotionMode kCalling{MovementState::Walking, Pose::Calling};
}  // namespace

TEST(ModeVoteTest, OneOddDecisionDoesNotFlipTheModeTwoDo) {
  ModeVote vote(3);
  EXPECT_EQ(vote.add(kHolding), kHolding);
  EXPECT_EQ(vote.add(kHolding), kHolding);
  EXPECT_EQ(vote.add(kPocket), kHolding);   // H H P
  EXPECT_EQ(vote.add(kHolding), kHolding);  // H P H
  EXPECT_EQ(vote.add(kPocket), kPocket);    // P H P: two of the last three
}

TEST(ModeVoteTest, ATieKeepsTheCurrentModeElseTakesTheNewest) {
  ModeVote vote(3);
  vote.add(kHolding);
  EXPECT_EQ(vote.add(kPocket), kHolding);   // H P: tie, Holding is current
  EXPECT_EQ(vote.add(kCalling), kHolding);  // H P C: three-way tie, Holding still among them
  EXPECT_EQ(vote.add(kCalling), kCalling);  // P C C
  ModeVote fresh(2);
  fresh.add(kHolding);
  fresh.add(kHolding);
  fresh.reset();  // a gap: a new vote, whose first decision is taken as it is
  EXPECT_EQ(fresh.add(kPocket), kPocket);
}

TEST(ModeVoteTest, OneWindowIsNoSmoothingAndTheRangeIsChecked) {
  ModeVote none(1);
  EXPECT_EQ(none.add(kHolding), kHolding);
  EXPECT_EQ(none.add(kPocket), kPocket);
  EXPECT_THROW(ModeVote(0), std::invalid_argument);
  EXPECT_THROW(ModeVote(ModeVote::kMaxWindows + 1), std::invalid_argument);
}

TEST(ModeVoteTest, AnUnsureWindowCannotChangeThePoseOnlyTheState) {
  ModeVote vote(3, 0.7);
  EXPECT_EQ(vote.add(kPocket, 0.64), kPocket);  // the first decision of a vote is taken as it is
  // A run of Holding decisions from a 64 %-pure leaf (Pocket read as Holding on tyrex-attitude)
  // votes for the pocket: the pose stays.
  for (int i = 0; i < 5; ++i) EXPECT_EQ(vote.add(kHolding, 0.64), kPocket) << i;
  // Its state still counts: two unsure Still windows make it Still, in the pocket.
  const MotionMode still_holding{MovementState::Still, Pose::Holding};
  vote.add(still_holding, 0.5);
  EXPECT_EQ(vote.add(still_holding, 0.5), (MotionMode{MovementState::Still, Pose::Pocket}));
  // Sure decisions change the pose as before: two of the last three.
  vote.reset();
  vote.add(kPocket, 1.0);
  EXPECT_EQ(vote.add(kHolding, 0.9), kPocket);
  EXPECT_EQ(vote.add(kHolding, 0.9), kHolding);
  // NaN says nothing about the pose.
  EXPECT_EQ(vote.add(kCalling, std::nan("")), kHolding);
  EXPECT_EQ(vote.add(kCalling, std::nan("")), kHolding);
}
