#include "core/mode_recognizer.hpp"

#include <gtest/gtest.h>

#include "tests/support/mode_test_data.hpp"

using namespace pdr;

namespace {

std::shared_ptr<const ModeModel> model() {
  static const auto m =
      std::make_shared<const ModeModel>(train_mode_model(test::synthetic_windows(16, 1), test::quick_settings()));
  return m;
}

std::vector<ModeDecision> run(ModeRecognizer& r, const std::vector<ImuFrame>& frames) {
  std::vector<ModeDecision> out;
  for (const auto& f : frames) {
    if (auto d = r.update(f)) out.push_back(*d);
  }
  return out;
}

}  // namespace

TEST(ModeRecognizerTest, OneDecisionPerHopAfterTheFirstWindow) {
  std::mt19937 rng(5);
  const MotionMode walking{MovementState::Walking, Pose::Pocket};
  const auto frames = test::mode_frames(walking, 256 + 128 * 5 + 100, 0.0, rng);
  ModeRecognizer r(model());
  const auto d = run(r, frames);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_DOUBLE_EQ(d[0].t_s, frames[255].t_s);
  EXPECT_DOUBLE_EQ(d[1].t_s, frames[383].t_s);
  for (const auto& x : d) {
    EXPECT_EQ(x.raw, walking);
    EXPECT_EQ(x.smoothed, walking);
    EXPECT_TRUE(x.used_gyro);
  }
  EXPECT_EQ(r.counters().windows, 6u);
}

TEST(ModeRecognizerTest, SmoothingIgnoresOneOddWindowButFollowsARealChange) {
  std::mt19937 rng(6);
  const MotionMode walking{MovementState::Walking, Pose::Holding}, still{MovementState::Still, Pose::Holding};
  // 6 windows' worth of walking, then still long enough for several windows.
  auto frames = test::mode_frames(walking, 256 + 128 * 5, 0, rng);
  const auto rest = test::mode_frames(still, 128 * 6, frames.back().t_s + 0.01, rng);
  frames.insert(frames.end(), rest.begin(), rest.end());
  ModeRecognizer r(model(), {.vote_windows = 3});
  const auto d = run(r, frames);
  ASSERT_EQ(d.size(), 12u);
  // Window 7 straddles the change (half walking, half still); window 8 onwards is still.
  std::size_t first_raw_still = 0, first_smoothed_still = 0;
  for (std::size_t i = d.size(); i-- > 0;) {
    if (d[i].raw == still) first_raw_still = i;
    if (d[i].smoothed == still) first_smoothed_still = i;
  }
  EXPECT_GE(first_raw_still, 6u);
  EXPECT_EQ(first_smoothed_still, first_raw_still + 1);  // two of three votes needed
  EXPECT_EQ(d.back().smoothed, still);
  ModeRecognizer unsmoothed(model(), {.vote_windows = 1});
  for (const auto& x : run(unsmoothed, frames)) EXPECT_EQ(x.raw, x.smoothed);
}

TEST(ModeRecognizerTest, GapsNanAndBackwardTimeRestartTheWindow) {
  std::mt19937 rng(7);
  const MotionMode walking{MovementState::Walking, Pose::Pocket};
  auto frames = test::mode_frames(walking, 300, 0, rng);
  ModeRecognizer r(model());
  EXPECT_EQ(run(r, frames).size(), 1u);
  ImuFrame nan_frame = frames.back();
  nan_frame.t_s += 0.01;
  nan_frame.acc.x() = std::nan("");
  EXPECT_FALSE(r.update(nan_frame).has_value());
  const auto later = test::mode_frames(walking, 255, 100.0, rng);  // after a gap: one frame short of a window
  EXPECT_TRUE(run(r, later).empty());
  EXPECT_EQ(r.counters().rejected_frames, 1u);
  EXPECT_EQ(r.counters().restarts, 1u);  // the NaN; the gap after it needs no second restart
  EXPECT_THROW(ModeRecognizer(nullptr), std::invalid_argument);
  EXPECT_THROW(ModeRecognizer(model(), {.vote_windows = 0}), std::invalid_argument);
}

TEST(ModeRecognizerTest, FramesWithoutGyroUseTheAccelerometerModel) {
  std::mt19937 rng(8);
  const MotionMode walking{MovementState::Walking, Pose::Pocket};
  ModeRecognizer r(model());
  const auto d = run(r, test::mode_frames(walking, 256 + 128, 0, rng, false));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_FALSE(d[0].used_gyro);
  EXPECT_EQ(d[0].raw, walking);
}
