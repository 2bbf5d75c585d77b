#include "core/mode_evaluation.hpp"

#include <gtest/gtest.h>

#include "tests/mode_test_data.hpp"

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
