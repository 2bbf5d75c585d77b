// Unit tests for core/offline/mode_trainer.cpp: grouped cross-validation and the one-standard-error rule.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/mode_features.hpp"
#include "core/offline/mode_trainer.hpp"
#include "tests/support/mode_test_data.hpp"

namespace pdr {
namespace {

ModeTrainingSettings candidate(double c, double gamma, int depth) {
  ModeTrainingSettings s;
  s.state_svm.c = c;
  s.state_svm.gamma = gamma;
  s.pose_tree.max_depth = depth;
  return s;
}

TEST(ModeTrainerTest, StandardErrorIsBinomial) {
  const ModeCvScore score{.correct = 900, .windows = 1000};
  EXPECT_DOUBLE_EQ(score.accuracy(), 0.9);
  EXPECT_NEAR(score.standard_error(), std::sqrt(0.9 * 0.1 / 1000), 1e-15);
  EXPECT_EQ(ModeCvScore{}.accuracy(), 0.0);
  EXPECT_EQ(ModeCvScore{}.standard_error(), 0.0);
}

TEST(ModeTrainerTest, OneStandardErrorRulePrefersTheMostRegularisedCandidateWithinTheNoise) {
  // Best: C = 10 at 90.0 % of 1000 windows, standard error 0.95 points.
  const std::vector<ModeTrainingSettings> grid = {candidate(10, 0.01, 3), candidate(1, 0.04, 3), candidate(1, 0.01, 8),
                                                  candidate(1, 0.01, 3)};
  const std::vector<ModeCvScore> within = {{900, 1000}, {895, 1000}, {893, 1000}, {892, 1000}};
  EXPECT_EQ(one_standard_error_choice(grid, within), 3u);  // C = 1, gamma 0.01, depth 3: 89.2 >= 89.05
  const std::vector<ModeCvScore> outside = {{900, 1000}, {895, 1000}, {893, 1000}, {880, 1000}};
  EXPECT_EQ(one_standard_error_choice(grid, outside), 2u);  // the shallow tree is 2 points worse: next simplest
  const std::vector<ModeCvScore> clear = {{950, 1000}, {900, 1000}, {900, 1000}, {900, 1000}};
  EXPECT_EQ(one_standard_error_choice(grid, clear), 0u);  // the best stands out of the noise
}

TEST(ModeTrainerTest, OneStandardErrorRuleRejectsMismatchedScores) {
  const std::vector<ModeTrainingSettings> grid = {candidate(1, 0.01, 3)};
  EXPECT_THROW(one_standard_error_choice(grid, std::vector<ModeCvScore>{}), std::invalid_argument);
  EXPECT_THROW(one_standard_error_choice(std::vector<ModeTrainingSettings>{}, std::vector<ModeCvScore>{}),
               std::invalid_argument);
}

// The shared-stage cross-validation gives what training each candidate's whole model and
// classifying the held-out windows gives.
TEST(ModeTrainerTest, CrossValidationMatchesTrainingEachCandidateAlone) {
  const auto windows = test::synthetic_windows(24, 7);
  std::vector<std::string> groups;
  for (const auto& w : windows) groups.push_back(w.subject);
  std::vector<ModeTrainingSettings> grid;
  for (double c : {0.1, 10.0}) {
    for (int depth : {0, 2}) {
      ModeTrainingSettings s = test::quick_settings();
      s.state_svm.c = c;
      s.state_svm.probability = false;
      s.pose_tree.max_depth = depth;
      grid.push_back(s);
    }
  }
  const auto scores = cross_validate_mode_settings(windows, groups, grid);
  ASSERT_EQ(scores.size(), grid.size());
  for (std::size_t c = 0; c < grid.size(); ++c) {
    ModeCvScore expected;
    for (const std::string held_out : {"a", "b"}) {
      std::vector<LabelledWindow> train;
      for (const auto& w : windows) {
        if (w.subject != held_out) train.push_back(w);
      }
      const ModeModel model = train_mode_model(train, grid[c]);
      for (const auto& w : windows) {
        if (w.subject != held_out) continue;
        expected.correct += classify_mode_window(model, w.features, w.has_gyro).mode == MotionMode{w.state, *w.pose};
        ++expected.windows;
      }
    }
    EXPECT_EQ(scores[c].correct, expected.correct) << "candidate " << c;
    EXPECT_EQ(scores[c].windows, expected.windows) << "candidate " << c;
  }
  // Depth 0 cannot tell Holding from Pocket while walking: the deeper trees must score higher.
  EXPECT_GT(scores[1].accuracy(), scores[0].accuracy());
}

TEST(ModeTrainerTest, GeometryPoseFeaturesDoNotDependOnWhichDeviceAxisTheLegTurnsThePhoneAbout) {
  // A pocket walk (phone upright: gravity on y, the leg turning it about x), and the same walk
  // with the phone turned a quarter about its long axis in the pocket, so the leg turns it about
  // z. The pose set must see the same pose: one walker's pocket is another's turned phone.
  std::mt19937 rng(5);
  const std::vector<ImuFrame> frames =
      test::mode_frames({MovementState::Walking, Pose::Pocket}, kModeWindowFrames, 0.3, rng);
  const Eigen::Matrix3d quarter_turn =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::vector<ImuFrame> turned = frames;
  for (auto& f : turned) {
    f.acc = quarter_turn * f.acc;
    f.gyro = quarter_turn * f.gyro;
  }
  const ModeFeatureVector a = compute_mode_features(frames), b = compute_mode_features(turned);
  const auto table = mode_feature_table();
  const auto features = pose_feature_indices(PoseFeatureSet::GeometryAndCadence, true);
  ASSERT_FALSE(features.empty());
  for (const std::size_t i : features) {
    EXPECT_NEAR(a[i], b[i], 0.02 * std::max(1.0, std::abs(a[i]))) << table[i].name;
  }
  // What the turn does change: the share of the rotation about x goes to z.
  const std::size_t x_share = *mode_feature_index("gyro_x_share"), z_share = *mode_feature_index("gyro_z_share");
  EXPECT_GT(a[x_share], 0.9);
  EXPECT_GT(b[z_share], 0.9);
}

TEST(ModeTrainerTest, GeometryPoseFeaturesHoldTheTiltRateAndNoImpactBand) {
  const auto table = mode_feature_table();
  std::vector<std::string_view> names;
  for (const std::size_t i : pose_feature_indices(PoseFeatureSet::GeometryAndCadence, true))
    names.push_back(table[i].name);
  auto has = [&](std::string_view name) { return std::find(names.begin(), names.end(), name) != names.end(); };
  EXPECT_TRUE(has("gyro_tilt_log_power"));
  EXPECT_TRUE(has("gyro_total_log_band_0.3_1.5"));
  EXPECT_TRUE(has("acc_norm_log_band_2.5_4"));
  EXPECT_FALSE(has("gyro_total_log_band_4_10"));
  EXPECT_FALSE(has("acc_norm_log_band_4_10"));
  // Without the gyroscope the tilt rate is meaningless and left out.
  for (const std::size_t i : pose_feature_indices(PoseFeatureSet::GeometryAndCadence, false)) {
    EXPECT_NE(table[i].name, "gyro_tilt_log_power");
  }
}

TEST(ModeTrainerTest, StateFeaturesTellHowFastTheLimbCarryingThePhoneTurns) {
  // The same steps and the same gyro amplitude (so the same gyro variance), the phone turning
  // at an arm swing's walking rate (2 cycles per window, 0.78 Hz) or its running rate (4
  // cycles, 1.56 Hz): only the spectrum of the gyro total tells them apart, and both stage-1
  // sets must carry it, since variances scale with how vigorously one walks.
  auto window = [](double cycles) {
    std::vector<ImuFrame> frames(kModeWindowFrames);
    for (std::size_t n = 0; n < frames.size(); ++n) {
      const double t = double(n) / kModeSampleRateHz;
      const double turn = 2 * std::numbers::pi * cycles * double(n) / double(kModeWindowFrames);
      frames[n].t_s = t;
      frames[n].acc = Eigen::Vector3d(0, 0, 9.81 + 2 * std::sin(2 * std::numbers::pi * 1.9 * t));
      frames[n].gyro = Eigen::Vector3d(3 * std::sin(turn), 0, 0);
      frames[n].has_gyro = true;
    }
    return compute_mode_features(frames);
  };
  const ModeFeatureVector walking = window(2), running = window(4);
  const std::size_t dominant = *mode_feature_index("gyro_total_dominant_hz");
  const auto table = mode_feature_table();
  for (const auto set : {StateFeatureSet::AllTimeAndCadence, StateFeatureSet::OrientationFreeAndCadence}) {
    const auto features = state_feature_indices(set, true);
    EXPECT_NE(std::find(features.begin(), features.end(), dominant), features.end()) << to_string(set);
    for (const std::size_t i : features) {
      if (table[i].time_domain && table[i].name.starts_with("gyro")) {  // its statistics, not the swing fit
        EXPECT_NEAR(walking[i], running[i], 0.01 * std::max(1.0, std::abs(walking[i]))) << table[i].name;
      }
    }
    for (const std::size_t i : state_feature_indices(set, false)) EXPECT_FALSE(table[i].needs_gyro) << table[i].name;
  }
  EXPECT_NEAR(walking[dominant], 2 * kModeSampleRateHz / double(kModeWindowFrames), 0.1);
  EXPECT_NEAR(running[dominant], 4 * kModeSampleRateHz / double(kModeWindowFrames), 0.1);
}

}  // namespace
}  // namespace pdr
