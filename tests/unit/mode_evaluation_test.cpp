#include "core/offline/mode_evaluation.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/mode_test_data.hpp"

using namespace pdr;

TEST(ModeEvaluationTest, ConfusionCountsAndPerClassAccuracy) {
  const MotionMode wh{MovementState::Walking, Pose::Holding}, wp{MovementState::Walking, Pose::Pocket},
      rp{MovementState::Running, Pose::Pocket};
  const std::vector<MotionMode> truth{wh, wh, wp, wp, rp}, predicted{wh, wp, wp, wp, wp};
  const auto c = confusion(truth, predicted);
  ASSERT_EQ(c.combined.labels, (std::vector<std::string>{"Walking/Holding", "Walking/Pocket", "Running/Pocket"}));
  EXPECT_EQ(c.combined.counts[0], (std::vector<int>{1, 1, 0}));
  EXPECT_NEAR(c.combined.accuracy(), 3.0 / 5, 1e-12);
  EXPECT_NEAR(c.combined.class_accuracy(0), 0.5, 1e-12);
  EXPECT_EQ(c.combined.class_accuracy(2), 0.0);
  EXPECT_NEAR(c.state.accuracy(), 4.0 / 5, 1e-12);  // only the running window has the wrong state
  EXPECT_NEAR(c.pose.accuracy(), 4.0 / 5, 1e-12);
  EXPECT_THROW(confusion(truth, std::vector<MotionMode>{wh}), std::invalid_argument);
}

TEST(ModeEvaluationTest, ScoresEachRecordingsWalkingAndRunningWindowsAndWhatTheyAreTakenFor) {
  const MotionMode wp{MovementState::Walking, Pose::Pocket}, wc{MovementState::Walking, Pose::Calling},
      wh{MovementState::Walking, Pose::Holding}, rs{MovementState::Running, Pose::Swinging},
      ws{MovementState::Walking, Pose::Swinging}, still{MovementState::Still, Pose::Pocket};
  // "pocket": 5 walking windows, 2 read as Calling and 1 as Holding, and one Still window
  // (read wrongly, but not a walking window); "swing": 2 running windows, both right.
  const std::vector<MotionMode> truth{wp, still, wp, rs, wp, wp, wp, rs};
  const std::vector<MotionMode> predicted{wc, wh, wp, rs, wh, wc, wp, rs};
  const std::vector<std::string> recordings{"pocket", "pocket", "pocket", "swing",
                                            "pocket", "pocket", "pocket", "swing"};
  const auto scores = walking_running_scores_by_recording(truth, predicted, recordings);
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_EQ(scores[0].recording, "pocket");
  EXPECT_EQ(scores[0].windows, 5);
  EXPECT_EQ(scores[0].correct, 2);
  ASSERT_TRUE(scores[0].most_confused_with);
  EXPECT_EQ(*scores[0].most_confused_with, wc);
  EXPECT_EQ(scores[0].most_confused_windows, 2);
  EXPECT_EQ(scores[1].recording, "swing");
  EXPECT_EQ(scores[1].windows, 2);
  EXPECT_EQ(scores[1].correct, 2);
  EXPECT_FALSE(scores[1].most_confused_with);
  EXPECT_EQ(scores[1].most_confused_windows, 0);

  // A tie goes to the first mode in (state, pose) order: Walking/Holding before Walking/Swinging.
  const std::vector<MotionMode> tie_truth{wp, wp}, tie_predicted{ws, wh};
  const auto tie = walking_running_scores_by_recording(tie_truth, tie_predicted, std::vector<std::string>{"a", "a"});
  ASSERT_EQ(tie.size(), 1u);
  EXPECT_EQ(*tie[0].most_confused_with, wh);
  EXPECT_EQ(tie[0].most_confused_windows, 1);

  EXPECT_THROW(walking_running_scores_by_recording(truth, predicted, std::vector<std::string>{"pocket"}),
               std::invalid_argument);
}

TEST(ModeEvaluationTest, EveryMethodLearnsTheSyntheticModes) {
  const auto train = test::synthetic_windows(16, 1), held_out = test::synthetic_windows(8, 2);
  ModeMethodSettings settings;
  settings.proposed = test::quick_settings();
  std::vector<MotionMode> truth;
  for (const auto& w : held_out) truth.push_back({w.state, *w.pose});
  for (ModeMethod m : kAllModeMethods) {
    const auto predicted = train_and_predict(m, train, held_out, settings);
    EXPECT_GT(confusion(truth, predicted).combined.accuracy(), 0.95) << to_string(m);
  }
}

// Walking/Holding and a "Walking/Swinging" whose only difference is a rotation rate 20 times
// larger: the accelerometer alone cannot tell them apart, the gyroscope can.
std::vector<LabelledWindow> gyro_only_modes(int per_mode, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<LabelledWindow> out;
  for (const MotionMode mode :
       {MotionMode{MovementState::Still, Pose::Holding}, MotionMode{MovementState::Walking, Pose::Holding},
        MotionMode{MovementState::Walking, Pose::Swinging}}) {
    for (int i = 0; i < per_mode; ++i) {
      auto frames = test::mode_frames({mode.state, Pose::Holding}, kModeWindowFrames, 10.0 * i / per_mode, rng);
      if (mode.pose == Pose::Swinging) {
        for (auto& f : frames) f.gyro *= 20;
      }
      out.push_back(test::labelled_window(frames, mode, true, "a"));
    }
  }
  return out;
}

// The recogniser takes the gyroscope's features for every window that has one. So must the
// evaluation: one training window whose gyroscope had not started yet (tyrex recordings begin
// so) once sent every held-out window to the accelerometer-only classifiers.
TEST(ModeEvaluationTest, OneWindowWithoutGyroscopeDoesNotTakeItFromTheOthers) {
  auto train = gyro_only_modes(16, 3);
  std::mt19937 rng(4);
  const MotionMode walking_holding{MovementState::Walking, Pose::Holding};
  train.push_back(test::labelled_window(test::mode_frames(walking_holding, kModeWindowFrames, 0, rng, false),
                                        walking_holding, false, "a"));
  const auto held_out = gyro_only_modes(8, 5);
  std::vector<MotionMode> truth;
  for (const auto& w : held_out) truth.push_back({w.state, *w.pose});
  ModeMethodSettings settings;
  settings.proposed = test::quick_settings();
  for (ModeMethod m : kAllModeMethods) {
    const auto predicted = train_and_predict(m, train, held_out, settings);
    EXPECT_GT(confusion(truth, predicted).pose.accuracy(), 0.95) << to_string(m);
  }
}

TEST(ModeEvaluationTest, SmoothsEachRecordingInTimeOrderAndStartsAgainAfterAGap) {
  const MotionMode h{MovementState::Walking, Pose::Holding}, p{MovementState::Walking, Pose::Pocket};
  // Recording "a" given out of time order, one odd Pocket among Holding; recording "b" a
  // Pocket walk whose first window comes after a's Holding ones but must not be voted with
  // them; "a" again after a 13 s gap starts a new vote (voted with the Holding before it, both
  // of its windows would be Holding).
  const std::vector<MotionMode> predicted{h, p, h, h, p, p, p, h};
  const std::vector<std::string> recordings{"a", "a", "a", "a", "b", "b", "a", "a"};
  const std::vector<double> t_s{2.56, 3.84, 5.12, 6.40, 3.84, 5.12, 20.0, 21.28};
  const ModeSmoothing vote3{.vote_windows = 3, .max_gap_s = 1.92};
  const auto smoothed = smoothed_by_recording(predicted, {}, recordings, t_s, vote3);
  EXPECT_EQ(smoothed, (std::vector<MotionMode>{h, h, h, h, p, p, p, p}));
  // The same decisions unsmoothed, and mismatches of lengths.
  EXPECT_EQ(smoothed_by_recording(predicted, {}, recordings, t_s, {.vote_windows = 1, .max_gap_s = 1.92}), predicted);
  EXPECT_THROW(smoothed_by_recording(predicted, {}, recordings, std::vector<double>{1.0}, vote3),
               std::invalid_argument);
  EXPECT_THROW(smoothed_by_recording(predicted, std::vector<double>{1.0}, recordings, t_s, vote3),
               std::invalid_argument);
}

TEST(ModeEvaluationTest, SmoothingLetsOnlySurePosesChangeThePoseLikeTheRecogniser) {
  const MotionMode h{MovementState::Walking, Pose::Holding}, p{MovementState::Walking, Pose::Pocket};
  const std::vector<MotionMode> predicted{h, p, p, p};
  const std::vector<double> pose_probabilities{1.0, 0.6, 0.6, 1.0};
  const std::vector<std::string> recordings(4, "a");
  const std::vector<double> t_s{2.56, 3.84, 5.12, 6.40};
  // Votes as they are: Pocket from the third window. With the gate, the two unsure Pockets
  // vote for Holding and the sure one is outvoted.
  EXPECT_EQ(
      smoothed_by_recording(predicted, pose_probabilities, recordings, t_s, {.vote_windows = 3, .max_gap_s = 1.92}),
      (std::vector<MotionMode>{h, h, p, p}));
  EXPECT_EQ(smoothed_by_recording(predicted, pose_probabilities, recordings, t_s,
                                  {.vote_windows = 3, .min_pose_prob = 0.7, .max_gap_s = 1.92}),
            (std::vector<MotionMode>{h, h, h, h}));
}
